"""Shared test settings: the hypothesis profile CI uses, and the check that every path.json a test writes
matches docs/schemas/path.schema.json. Kernels compile lazily, on a test's first call."""

from __future__ import annotations

import functools
import json
import os
from collections.abc import Generator, Iterator
from pathlib import Path

import pytest
from hypothesis import settings
from jsonschema import Draft202012Validator
from jsonschema.exceptions import best_match

# The terminal size comes from each test (CliRunner's env, or a console of a given width): pytest-xdist's
# workers inherit COLUMNS=80 and LINES=24, which rich would fix at import time otherwise.
for _name in ("COLUMNS", "LINES"):
    os.environ.pop(_name, None)

# CI runs a fixed set of hypothesis examples (derandomize), so a submission's result does not depend on
# the draw; locally every run explores new examples (and keeps failures in .hypothesis/).
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")

PATH_SCHEMA = Path(__file__).resolve().parent.parent / "docs" / "schemas" / "path.schema.json"
UNCHECKED = "path_json_unchecked"
# The path.json files validated so far, with the (mtime, size) they had: a file is checked again only
# when it changed (a session's temporary folders are walked after every test that may write in them).
_checked: dict[Path, tuple[int, int]] = {}


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers", f"{UNCHECKED}: the test writes path.json files that need not match the path schema"
    )


@functools.cache
def path_validator() -> Draft202012Validator:
    """The validator of the shipped path schema (read once per session)."""
    return Draft202012Validator(json.loads(PATH_SCHEMA.read_text()))


def _path_documents(root: Path) -> Iterator[Path]:
    """Every path.json under `root` (symbolic links not followed)."""
    for folder, _, files in os.walk(root):
        if "path.json" in files:
            yield Path(folder) / "path.json"


def check_path_documents(root: Path, validate: bool = True) -> None:
    """Fail the running test if a path.json under `root` does not match the path schema, naming the
    file, where in it and why (the validator's most relevant error). Every file looked at is remembered,
    so that a later test walking the same folders is not blamed for it (`validate` False: only that)."""
    for file in _path_documents(root):
        try:
            stat = file.stat()
            key = (stat.st_mtime_ns, stat.st_size)
            if _checked.get(file) == key:
                continue
            _checked[file] = key
            if not validate:
                continue
            doc = json.loads(file.read_text())
        except FileNotFoundError:
            continue  # removed meanwhile
        except json.JSONDecodeError as exc:
            pytest.fail(f"{file}: not JSON: {exc}", pytrace=False)
        errors = list(path_validator().iter_errors(doc))
        if errors:
            error = best_match(errors)
            pytest.fail(
                f"{file} does not match {PATH_SCHEMA.name} ({len(errors)} error(s)); at {error.json_path}: "
                f"{error.message}\n(if path.json changed on purpose, update spacearm_cli/report/schemas.py "
                "and regenerate docs/schemas: spacearm schema path > docs/schemas/path.schema.json)",
                pytrace=False,
            )


def written_roots(item: pytest.Item) -> list[Path]:
    """The temporary folders `item` may have written into: its `tmp_path`, and the session's base folder
    when it (or a fixture other than `tmp_path`) uses `tmp_path_factory`."""
    funcargs = getattr(item, "funcargs", {})
    roots = []
    if isinstance(funcargs.get("tmp_path"), Path):
        roots.append(funcargs["tmp_path"])
    factory = funcargs.get("tmp_path_factory")
    if isinstance(factory, pytest.TempPathFactory):
        info = getattr(item, "_fixtureinfo", None)
        direct = info is None or "tmp_path_factory" in info.argnames
        through_fixture = info is not None and any(
            "tmp_path_factory" in defs[-1].argnames
            for name, defs in info.name2fixturedefs.items()
            if name != "tmp_path" and defs
        )
        if direct or through_fixture:
            roots.append(factory.getbasetemp())
    return roots


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item: pytest.Item) -> Generator[None, object, object]:
    """After a test passes, check the path.json files it wrote; those of a failing test (which keeps its
    own error) or of one marked `path_json_unchecked` are only remembered."""
    roots = written_roots(item)
    validate = item.get_closest_marker(UNCHECKED) is None
    try:
        outcome = yield
    except BaseException:
        for root in roots:
            check_path_documents(root, validate=False)
        raise
    for root in roots:
        check_path_documents(root, validate)
    return outcome


TALLY = "tally"  # a test's `record_property` key for counts it reports in the terminal summary


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    """The counts tests recorded (`record_property(TALLY, line)`), from every xdist worker too: how many
    plans the property tests ran and how many paths were verified."""
    lines = [
        value
        for reports in terminalreporter.stats.values()
        for report in reports
        if isinstance(report, pytest.TestReport) and report.when == "call"
        for key, value in report.user_properties
        if key == TALLY
    ]
    if lines:
        terminalreporter.section("tallies")
        for line in sorted(lines):
            terminalreporter.line(line)
