"""docs/api.md names the attributes of the API's result types (`Plan`, `PlanResult`, `FoundPath`,
`Verification`, `IKResult`): each name it gives must be one the class has, and every field of each class
must be named, so that renaming a field without the page fails here."""

from __future__ import annotations

import dataclasses
import inspect
import re
from pathlib import Path

import pytest

import spacearm_cli as sa

API_DOC = Path(__file__).resolve().parent.parent / "docs" / "api.md"
IDENTIFIER = re.compile(r"[a-z_][a-z0-9_]*")


def _code_names(text: str) -> set[str]:
    """The inline code spans of `text` that are lower-case identifiers (attribute names, not types,
    shapes or file names)."""
    return {span for span in re.findall(r"`([^`]*)`", text) if IDENTIFIER.fullmatch(span)}


def _list_items(text: str, heading: str) -> list[str]:
    """The items of the bullet list that follows the paragraph starting with `heading`, each with its
    continuation lines."""
    start = text.index(heading)
    lines = text[start:].split("\n\n", 2)[1].splitlines()
    items: list[str] = []
    for line in lines:
        if line.startswith("- "):
            items.append(line[2:])
        elif line.startswith("  ") and items:
            items[-1] += " " + line.strip()
        else:
            break
    return items


def _attributes(cls: type) -> set[str]:
    """The dataclass fields of `cls` and its properties."""
    properties = {name for name, _ in inspect.getmembers(cls, lambda v: isinstance(v, property))}
    return {f.name for f in dataclasses.fields(cls)} | properties


def _plan_names() -> set[str]:
    """The names the list "A `Plan` holds ..." gives for `Plan`: those before each item's first colon."""
    items = _list_items(API_DOC.read_text(encoding="utf-8"), "A `Plan` holds")
    assert items, "docs/api.md has no list after 'A `Plan` holds'"
    return set().union(*(_code_names(item.split(":", 1)[0]) for item in items))


def _type_names(type_name: str) -> set[str]:
    """The names the `Plan` list's item on "the `type_name`" gives, after that mention."""
    items = _list_items(API_DOC.read_text(encoding="utf-8"), "A `Plan` holds")
    mention = f"`{type_name}`"
    found = [item.split(mention, 1)[1] for item in items if mention in item]
    assert len(found) == 1, f"docs/api.md's Plan list should describe {type_name} in one item"
    return _code_names(found[0])


def _ik_result_names() -> set[str]:
    """The names in the parentheses after "an `IKResult`" in docs/api.md's table."""
    match = re.search(r"`IKResult` \(([^)]*)\)", API_DOC.read_text(encoding="utf-8"))
    assert match is not None, "docs/api.md lists no IKResult fields"
    return _code_names(match.group(1))


def _documented(type_name: str) -> set[str]:
    """The attribute names docs/api.md gives for the API type `type_name`."""
    if type_name == "Plan":
        return _plan_names()
    if type_name == "IKResult":
        return _ik_result_names()
    return _type_names(type_name)


@pytest.mark.parametrize("type_name", ["Plan", "PlanResult", "FoundPath", "Verification", "IKResult"])
def test_docs_name_the_fields_the_code_has(type_name: str) -> None:
    cls = getattr(sa, type_name)
    documented = _documented(type_name)
    attributes = _attributes(cls)
    unknown = documented - attributes
    missing = {f.name for f in dataclasses.fields(cls)} - documented
    assert not unknown, f"docs/api.md names {sorted(unknown)} for {type_name}, which has no such attribute"
    assert not missing, f"docs/api.md does not name {type_name}'s fields {sorted(missing)}"
