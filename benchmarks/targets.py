"""The performance targets, judged from the benchmark scripts' JSON: the table is data
(`benchmarks/targets.toml`), read and evaluated here.

The file is a list of groups (``[[group]]``), each of targets (``[[group.target]]``). A group or a target
may iterate (`each`: an expression giving a list or a mapping; `item` and `key` name its elements and, for
a mapping, their keys; `when` filters them) and bind names (`let`, in order). A target's `measured`,
`met` and `extra` values are Python expressions over the bindings and `res` (every script's JSON, by
script name); its `name` and `goal`, and an extra written ``{text = "..."}``, are templates whose
``{expression}`` parts are evaluated. A missing key reads as None, and an expression that fails on one
(None < 1, say) is None: a target whose measured value or verdict is None is "skipped" (its script did
not run, or its baseline's package is missing here). The table is the repository's own: its
expressions are trusted code, as the scripts are.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

TABLE = Path(__file__).resolve().parent / "targets.toml"
_FAILED = (TypeError, AttributeError, KeyError, IndexError, ZeroDivisionError, ValueError)


class Doc:
    """A JSON value read by attribute or subscript; a missing key or index reads as None."""

    __slots__ = ("value",)

    def __init__(self, value: Any) -> None:
        self.value = value

    def __getattr__(self, key: str) -> Any:
        return self[key]

    def __getitem__(self, key: Any) -> Any:
        v = self.value
        try:
            return wrap(v[key] if isinstance(v, (dict, list)) else None)
        except (KeyError, IndexError, TypeError):
            return None

    def __iter__(self) -> Iterator[Any]:
        return (wrap(x) for x in (self.value.values() if isinstance(self.value, dict) else self.value))

    def __len__(self) -> int:
        return len(self.value)

    def pairs(self) -> Iterator[tuple[Any, Any]]:
        """(key, value) of a mapping, or (index, value) of a list."""
        items = self.value.items() if isinstance(self.value, dict) else enumerate(self.value)
        return ((k, wrap(x)) for k, x in items)


def wrap(value: Any) -> Any:
    """`value` as expressions read it: a `Doc` for a mapping or list, else itself."""
    return Doc(value) if isinstance(value, (dict, list)) else value


def unwrap(value: Any) -> Any:
    """The plain JSON value of what an expression gave."""
    if isinstance(value, Doc):
        return value.value
    return value


def first(values: Any) -> Any:
    """The first of `values`, None if there is none."""
    return next(iter(values), None)


def _eval(expression: str, scope: dict[str, Any]) -> Any:
    try:
        return eval(expression, {"__builtins__": __builtins__, "first": first, "stem": _stem, **scope})
    except _FAILED:
        return None


def _stem(path: str) -> str:
    return Path(path).stem


def _template(text: str, scope: dict[str, Any]) -> str:
    return re.sub(r"\{([^{}]+)\}", lambda m: str(unwrap(_eval(m.group(1), scope))), text)


def _scopes(entry: dict[str, Any], scope: dict[str, Any]) -> Iterator[dict[str, Any]]:
    """The bindings an entry is evaluated under: one per element of its `each` (that `when` keeps), or
    just one, with its `let` names added in order."""
    if "each" in entry:
        over = wrap(_eval(entry["each"], scope))
        elements = over.pairs() if isinstance(over, Doc) else iter(())
        scopes = ({**scope, entry.get("key", "key"): k, entry.get("item", "item"): x} for k, x in elements)
    else:
        scopes = iter([scope])
    for s in scopes:
        s = dict(s)
        for name, expression in entry.get("let", {}).items():
            s[name] = _eval(expression, s)
        if "when" not in entry or _eval(entry["when"], s):
            yield s


def _row(target: dict[str, Any], scope: dict[str, Any]) -> dict[str, Any]:
    measured = unwrap(_eval(target["measured"], scope))
    met = _eval(target["met"], {**scope, "measured": measured}) if measured is not None else None
    row: dict[str, Any] = {
        "name": _template(target["name"], scope),
        "target": _template(target["goal"], scope),
        "measured": measured,
        "unit": target.get("unit", ""),
        "met": "skipped" if met is None else bool(met),
    }
    for key, value in target.get("extra", {}).items():
        if isinstance(value, dict):
            row[key] = _template(value["text"], scope)
        else:
            row[key] = unwrap(_eval(value, {**scope, "measured": measured}))
    return row


def judge(results: dict[str, Any], table: Path = TABLE) -> list[dict[str, Any]]:
    """The target rows (name, target, measured, unit, met and the target's extras) for `results`."""
    groups = tomllib.loads(table.read_text(encoding="utf-8"))["group"]
    rows = []
    for group in groups:
        for scope in _scopes(group, {"res": wrap(results)}):
            for target in group["target"]:
                rows.extend(_row(target, s) for s in _scopes(target, scope))
    return rows
