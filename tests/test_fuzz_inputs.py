"""Random bytes and random mutations of the files spacearm reads besides scenarios: a URDF, an SRDF, a
path.json (for `view`) and a batch's runs.jsonl (for `--resume`). Whatever they hold, reading them gives
a result or one of the project's typed errors (exit 2 on the command line), never another exception.

Each test runs `FUZZ_EXAMPLES` examples (60 by default, so the suite stays fast);
`SPACEARM_FUZZ_EXAMPLES=2000 pytest tests/test_fuzz_inputs.py` runs the thorough count.
"""

from __future__ import annotations

import copy
import json
import os
import random
from pathlib import Path
from typing import Any

import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from spacearm_cli import batch
from spacearm_cli.errors import SpacearmError
from spacearm_cli.scenario import load_scenario
from spacearm_cli.scenario.urdf import UrdfError, load_urdf_arm
from tests.test_urdf import GEOMETRY_URDF

ROOT = Path(__file__).resolve().parent.parent
CASE2 = ROOT / "scenarios" / "xie2020_case2.yaml"
FUZZ_EXAMPLES = int(os.environ.get("SPACEARM_FUZZ_EXAMPLES", "60"))
FUZZ = settings(
    max_examples=FUZZ_EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

# Values a mutation puts in place of an attribute or a JSON value.
ODD_TEXT = [
    "",
    " ",
    "nan",
    "inf",
    "-inf",
    "1e300",
    "-1e308",
    "0",
    "-1",
    "1 2",
    "1 2 3 4",
    "x",
    "\x00",
    "é" * 3,
]
ODD_JSON: list[Any] = [
    None,
    True,
    0,
    -1,
    1.5,
    1e308,
    float("nan"),
    float("inf"),
    "",
    "x",
    [],
    {},
    [1, 2],
    [[]],
]


def _mutated_xml(text: str, rng: random.Random, edits: int) -> str:
    """`text` with `edits` random edits: an attribute's value replaced, an element dropped or doubled,
    a byte range cut or repeated."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(text)
    elements = list(root.iter())
    for _ in range(edits):
        e = rng.choice(elements)
        what = rng.randrange(4)
        if what == 0 and e.attrib:
            e.set(rng.choice(list(e.attrib)), rng.choice(ODD_TEXT))
        elif what == 1:
            for parent in root.iter():
                if e in list(parent):
                    parent.remove(e)
                    break
        elif what == 2:
            for parent in root.iter():
                if e in list(parent):
                    parent.append(e)
                    break
        else:
            e.set(rng.choice(["name", "link", "xyz", "rpy", "size", "scale", "radius"]), rng.choice(ODD_TEXT))
    out = ET.tostring(root, encoding="unicode")
    if rng.random() < 0.2:
        i, j = sorted(rng.randrange(len(out) + 1) for _ in range(2))
        out = out[:i] + (out[i:j] * rng.randrange(3))[:10_000] + out[j:]
    return out


def _try_urdf(path: Path, srdf: Path | None = None) -> None:
    try:
        load_urdf_arm(path, "base", "tip", srdf=srdf)
    except UrdfError as exc:
        assert str(exc).strip()


@pytest.fixture(scope="module")
def urdf_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("urdf")
    trimesh.creation.box(extents=[0.1, 0.2, 0.3]).export(folder / "part.stl")
    return folder


@FUZZ
@given(seed=st.integers(0, 2**32 - 1), edits=st.integers(1, 6))
def test_mutated_urdfs_load_or_raise_a_urdf_error(urdf_folder: Path, seed: int, edits: int) -> None:
    path = urdf_folder / "m.urdf"
    path.write_text(_mutated_xml(GEOMETRY_URDF, random.Random(seed), edits))
    _try_urdf(path)


@FUZZ
@given(data=st.binary(max_size=4000))
def test_random_bytes_as_a_urdf_or_an_srdf_raise_a_urdf_error(urdf_folder: Path, data: bytes) -> None:
    path = urdf_folder / "b.urdf"
    path.write_bytes(data)
    _try_urdf(path)
    good = urdf_folder / "good.urdf"
    good.write_text(GEOMETRY_URDF)
    srdf = urdf_folder / "b.srdf"
    srdf.write_bytes(data)
    _try_urdf(good, srdf)


SRDF = (
    "<robot name='kinds'><disable_collisions link1='l1' link2='l2' reason='Adjacent'/>"
    "<disable_collisions link1='l3' link2='l4' reason='Adjacent'/></robot>"
)


@FUZZ
@given(seed=st.integers(0, 2**32 - 1), edits=st.integers(1, 4))
def test_mutated_srdfs_load_or_raise_a_urdf_error(urdf_folder: Path, seed: int, edits: int) -> None:
    good = urdf_folder / "good.urdf"
    good.write_text(GEOMETRY_URDF)
    srdf = urdf_folder / "m.srdf"
    srdf.write_text(_mutated_xml(SRDF, random.Random(seed), edits))
    _try_urdf(good, srdf)


# --- path.json -------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def planned(tmp_path_factory: pytest.TempPathFactory) -> tuple[Any, dict[str, Any]]:
    import spacearm_cli as sa

    loaded = load_scenario(CASE2)
    return loaded, sa.plan(loaded, seed=1).document


def _places(doc: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every key path into `doc` (lists: their first three items)."""
    out: list[tuple[Any, ...]] = []
    items = doc.items() if isinstance(doc, dict) else enumerate(doc[:3]) if isinstance(doc, list) else []
    for key, value in items:
        out.append((*prefix, key))
        out.extend(_places(value, (*prefix, key)))
    return out


def _mutated_json(doc: dict[str, Any], rng: random.Random, edits: int) -> dict[str, Any]:
    doc = json.loads(json.dumps(doc))
    for _ in range(edits):
        places = _places(doc)
        if not places:
            break
        place = rng.choice(places)
        parent = doc
        for key in place[:-1]:
            parent = parent[key]
        if isinstance(parent, dict) and rng.random() < 0.25:
            parent.pop(place[-1], None)
        else:
            parent[place[-1]] = copy.deepcopy(rng.choice(ODD_JSON))  # never one object in two places
    return doc


@FUZZ
@given(seed=st.integers(0, 2**32 - 1), edits=st.integers(1, 4))
def test_mutated_path_json_views_or_raises_a_typed_error(
    planned: tuple[Any, dict[str, Any]], seed: int, edits: int
) -> None:
    from spacearm_cli.runner import view_of_document

    loaded, doc = planned
    try:
        view_of_document(loaded, _mutated_json(doc, random.Random(seed), edits))
    except SpacearmError as exc:
        assert str(exc).strip()


@FUZZ
@given(data=st.binary(max_size=2000))
def test_random_bytes_as_a_path_json_are_one_line_exit_2(
    tmp_path_factory: pytest.TempPathFactory, data: bytes
) -> None:
    from typer.testing import CliRunner

    from spacearm_cli.cli import app

    path = tmp_path_factory.mktemp("pj") / "p.json"
    path.write_bytes(data)
    result = CliRunner().invoke(app, ["view", str(path), "--scenario", str(CASE2)])
    assert result.exit_code in (0, 2), result.output
    assert "Traceback" not in result.output and len(result.stderr.strip().splitlines()) <= 1


# --- runs.jsonl ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def resumable() -> tuple[list[batch.Job], list[dict[str, Any]]]:
    jobs = batch.jobs_of(batch.prepare([CASE2], 2))
    return jobs, [batch.run_job(job).to_json() for job in jobs]


@FUZZ
@given(seed=st.integers(0, 2**32 - 1), edits=st.integers(1, 4), garbage=st.binary(max_size=300))
def test_mutated_runs_jsonl_resumes_or_raises_a_typed_error(
    resumable: tuple[list[batch.Job], list[dict[str, Any]]],
    tmp_path_factory: pytest.TempPathFactory,
    seed: int,
    edits: int,
    garbage: bytes,
) -> None:
    jobs, records = resumable
    rng = random.Random(seed)
    lines = [json.dumps(_mutated_json(r, rng, edits)).encode() for r in records]
    lines.insert(rng.randrange(len(lines) + 1), garbage)
    path = tmp_path_factory.mktemp("runs") / "runs.jsonl"
    path.write_bytes(b"\n".join(lines) + (b"\n" if rng.random() < 0.7 else b""))
    try:
        resumed = batch.resume(jobs, path)
    except SpacearmError as exc:
        assert str(exc).strip()
    else:
        assert len(resumed.done) + len(resumed.pending) == len(jobs)
