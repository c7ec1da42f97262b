"""A corpus of bad input, files and flags, fed to every command that reads them.

Each case is one command line (`validate`, `plan`, `batch`, `compare`, `bench-ik` or `view`) and the
files it needs, written into a fresh temporary folder when the case runs. Every case must:

- print no traceback (stdout and stderr);
- print no escape character (nothing the user wrote may style or garble the terminal);
- exit with code 2 (bad input), or, for input that is legitimately accepted (bounded work that
  completes), with one of the codes the case names;
- finish within the bound the case states (`seconds`): refused at once, not after unbounded work;
- on exit 2, say so in one line: stderr has exactly one non-empty line, starting with "error" (one per
  bad file where a case gives several, as a folder of two bad files for `batch`), apart from the note
  "compiled kernels in N s (cached for later runs)" that a command prints when loading its kernels took
  more than a second (a cache note, not part of the error). stdout is empty, except for `batch`: a
  batch records a bad scenario as an error entry of its suite, writes its reports into --out and prints
  its table on stdout (docs/batch-and-ci.md); the error itself is still one line on stderr;
- write nothing outside `out/` of its working folder: each case runs with cwd = a fresh folder
  (`<tmp>/a/b/cwd`, deep enough that `../../x` stays inside `<tmp>`), its inputs in `<tmp>/in`, its
  `--out` under `cwd/out`; after the run no new path may exist in `<tmp>` outside `cwd/out`, and the
  absolute paths a case names (`/abs/path`) must not have appeared.

Most cases run in this process through Typer's CliRunner (fast: the numba kernels load once). Those that
need a real process, because the program could block or allocate without bound on them (a FIFO,
/dev/zero, a silent Dask server, a 10 001-joint arm), run as subprocesses in a new session with a tight
timeout and a 4 GiB address-space limit, two at a time in background threads while the in-process cases
run; a subprocess that passes its timeout is killed (its whole process group) and the case fails.
Before any case, every kernel is compiled or loaded from numba's cache (the `background` fixture), so
that no bound pays for a compilation after someone changed the kernels.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner

from spacearm_cli.cli import app

# One pytest-xdist worker runs the whole file (`make test` uses --dist loadgroup): the subprocess cases
# start once, in its `background` fixture, rather than once per worker.
pytestmark = pytest.mark.xdist_group("input-corpus")

ROOT = Path(__file__).resolve().parent.parent
CASE2 = ROOT / "scenarios" / "xie2020_case2.yaml"
BASE = CASE2.read_text()

# (input folder, working folder): writes what a case reads.
Maker = Callable[[Path, Path], None]

KERNEL_NOTE = "compiled kernels in "  # the one-time cache note a command may print (see above)
ADDRESS_SPACE = 4 * 1024**3  # RLIMIT_AS of a subprocess: what /dev/zero read to the end cannot exceed
AT_ONCE_S = 20.0  # "refused at once" for a subprocess: its start-up (~1.5 s, numba's import) and margin


@dataclass(frozen=True)
class Case:
    """One command line of the corpus and what it must do."""

    argv: tuple[str, ...]  # placeholders: {in} inputs, {cwd} working folder, {out} cwd/out/run, {dask}
    make: Maker | None = None  # writes the inputs
    codes: tuple[int, ...] = (2,)  # accepted exit codes
    says: str = ""  # a substring of the error line (exit 2) or of the output
    errors: int = 1  # error lines on exit 2: one per bad input (a folder of two bad files: two)
    seconds: float = 30.0  # bound on wall time; for a subprocess also its timeout
    process: bool = False  # run as a subprocess (see the module docstring)
    absent: tuple[str, ...] = ()  # absolute paths that must not appear
    key: str = ""  # the case's id


@dataclass(frozen=True)
class Outcome:
    """What one case did."""

    code: int | None  # None: killed at its timeout
    stdout: str
    stderr: str
    seconds: float
    escaped: list[Path]  # new paths outside cwd/out
    appeared: list[str]  # `absent` paths that appeared
    crash_logs: list[str]  # the last line of each crash log written (exit 3): the exception
    error: str = ""  # an exception the in-process run raised (not SystemExit)


# ---------------------------------------------------------------------------------------------
# Inputs.


def edited(*pairs: tuple[str, str], base: str = BASE) -> str:
    """`base` (the shipped Case 2) with each `old` replaced once by `new`; `old` must be there."""
    text = base
    for old, new in pairs:
        assert old in text, old
        text = text.replace(old, new, 1)
    return text


def write(content: str | bytes | Callable[[], str | bytes], name: str = "s.yaml") -> Maker:
    """A maker writing `content` (or what a callable returns, built only when the case runs) to `name`."""

    def make(inp: Path, cwd: Path) -> None:
        body = content() if callable(content) else content
        target = inp / name
        target.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(body, bytes):
            target.write_bytes(body)
        else:
            target.write_text(body)

    return make


def edit(*pairs: tuple[str, str], name: str = "s.yaml") -> Maker:
    return write(edited(*pairs), name)


def data(change: Callable[[dict[str, Any]], object], name: str = "s.yaml") -> Maker:
    """Case 2 read as YAML, changed by `change` (in place) and written back (when the case runs)."""

    def text() -> str:
        doc = yaml.safe_load(BASE)
        change(doc)
        return yaml.safe_dump(doc, sort_keys=False)

    return write(text, name)


def named(scenario_name: str) -> Maker:
    """Case 2 with another `name:` (written as a JSON string, which YAML reads as written)."""
    return edit(("name: xie2020-case2", f"name: {json.dumps(scenario_name)}"))


def both(*makers: Maker) -> Maker:
    def make(inp: Path, cwd: Path) -> None:
        for m in makers:
            m(inp, cwd)

    return make


def fifo(name: str = "s.yaml") -> Maker:
    def make(inp: Path, cwd: Path) -> None:
        (inp / name).parent.mkdir(parents=True, exist_ok=True)
        os.mkfifo(inp / name)

    return make


def folder(name: str = "s.yaml") -> Maker:
    return lambda inp, cwd: (inp / name).mkdir(parents=True)


def sparse(size: int, name: str = "s.yaml") -> Maker:
    """A file of `size` NUL bytes that takes no disk."""

    def make(inp: Path, cwd: Path) -> None:
        with (inp / name).open("wb") as fh:
            fh.truncate(size)

    return make


def in_cwd(relative: str, kind: str = "file") -> Maker:
    """A regular file (or, `kind` "dir", a folder) at `relative` under the working folder, made before the
    run: a file holding `kind`, or a line saying it exists when `kind` is "file"."""

    def make(inp: Path, cwd: Path) -> None:
        path = cwd / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        if kind == "dir":
            path.mkdir()
        else:
            path.write_text("an existing file\n" if kind == "file" else kind)

    return make


def alias_bomb() -> str:
    """Billion laughs: nine levels of nine aliases, 9^9 strings when expanded, 342 bytes."""
    levels = ["a: &a [" + ",".join(['"lol"'] * 9) + "]"]
    for k, name in enumerate("bcdefghi"):
        prev = levels[-1].split(":")[0] if k else "a"
        levels.append(f"{name}: &{name} [" + ",".join([f"*{prev}"] * 9) + "]")
    text = "\n".join(levels) + "\n"
    assert len(text.encode()) == 342
    return text


OBSTACLES_KEY = "obstacles:                   # paper: r_oj = 0.1 m\n"


def more_obstacles(count: int) -> str:
    """Case 2 with `count` more spheres (small, far from the arm and the target) after its three."""
    return edited((OBSTACLES_KEY, OBSTACLES_KEY + "  - {center: [5, 5, 5], radius: 0.01}\n" * count))


def far_spheres(count: int) -> list[dict[str, Any]]:
    return [{"center": [5.0, 5.0, 5.0 + 0.1 * k], "radius": 0.01} for k in range(count)]


def flat_list(size: int) -> str:
    """One key holding a flat list of zeros, `size` bytes in all: 8 MiB is about 4.2 million values."""
    count = (size - len("x: [0]\n")) // 2
    return "x: [" + "0," * count + "0]\n"


def chain_urdf(joints: int) -> str:
    """A URDF chain of `joints` revolute joints, 1 cm apart along z."""
    links = "".join(f'<link name="l{k}"/>' for k in range(joints + 1))
    rows = "".join(
        f'<joint name="j{k}" type="revolute"><parent link="l{k}"/><child link="l{k + 1}"/>'
        '<origin xyz="0 0 0.01"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/>'
        "</joint>\n"
        for k in range(joints)
    )
    return f'<?xml version="1.0"?>\n<robot name="long">{links}\n{rows}</robot>\n'


def chain_scenario(joints: int) -> str:
    start = ", ".join(["0"] * joints)
    return (
        "schema_version: 1\nname: long-urdf\n"
        f"arm: {{urdf: long.urdf, base_link: l0, tip_link: l{joints}, link_radius: 0.001}}\n"
        f"start: {{joints: [{start}]}}\ngoal: {{position: [0.0, 0.5, 1.0], tolerance: 0.02}}\n"
    )


def dh_arm(rows: int, row: str, extra: str = "") -> str:
    """A DH arm of `rows` identical joints, all at 0, reaching for a point 0.5 m above joint 1 (with a
    1 mm link radius: rows 1 cm long and in line do not touch)."""
    joints = "".join(f"    - {row}\n" for _ in range(rows))
    start = ", ".join(["0"] * rows)
    return (
        "schema_version: 1\nname: many-joints\narm:\n  joints:\n"
        f"{joints}  link_radius: 0.001\nstart: {{joints: [{start}]}}\n"
        f"goal: {{position: [0.0, 0.5, 1.0], tolerance: 0.02}}\n{extra}"
    )


MINI_URDF = """<?xml version="1.0"?>
<robot name="mini">
  <link name="base"/>
  <link name="l1">{collision}</link>
  <link name="l2"/>
  <link name="tool0"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="{xyz}"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.5"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="tip" type="fixed"><parent link="l2"/><child link="tool0"/><origin xyz="0 0 0.5"/></joint>
</robot>
"""
CYLINDER = '<collision><geometry><cylinder radius="0.02" length="0.4"/></geometry></collision>'


def mini_urdf(collision: str = CYLINDER, xyz: str = "0 0 0.1") -> str:
    return MINI_URDF.format(collision=collision, xyz=xyz)


def urdf_scenario(urdf: str = "mini.urdf", extra: str = "") -> str:
    """A two-joint URDF arm (reach 1.1 m) reaching for a point within reach, planned with RRT-Connect."""
    return (
        "schema_version: 1\nname: mini-urdf\n"
        f"arm: {{urdf: {json.dumps(urdf)}, base_link: base, tip_link: tool0{extra}}}\n"
        "start: {joints: [0, 0]}\n"
        "goal: {position: [0.5, 0.0, 0.6], tolerance: 0.02}\n"
        "planner: {algorithm: rrt-connect, seed: 1}\n"
    )


def with_urdf(urdf: Maker, scenario: str | None = None) -> Maker:
    return both(urdf, write(scenario if scenario is not None else urdf_scenario()))


XML_BOMB = (
    '<?xml version="1.0"?>\n<!DOCTYPE robot [\n<!ENTITY a "lollollollollollollollollollol">\n'
    + "".join(
        f'<!ENTITY {n} "{("&" + p + ";") * 10}">\n' for p, n in zip("abcdefgh", "bcdefghi", strict=True)
    )
    + ']>\n<robot name="&i;"><link name="base"/></robot>\n'
)


def floating_base(mass: float) -> dict[str, Any]:
    """A free-floating base block: a cube-like spacecraft of `mass` [kg], slender links."""
    inertia = [[666.667, 0, 0], [0, 666.667, 0], [0, 0, 666.667]]
    return {
        "type": "free_floating",
        "spacecraft": {"mass": mass, "com": [0, 0, 0], "inertia": inertia},
        "links": {"model": "slender"},
    }


FLOATING_NAN_MASS = floating_base(float("nan"))
FLOATING = floating_base(1000.0)
PATH_DOC = json.dumps({"scenario": {"name": "mine"}})  # a path.json of a scenario that is not shipped

# ---------------------------------------------------------------------------------------------
# The corpus.

S = "{in}/s.yaml"
OUT = ("--out", "{out}")
ONE_RUN = ("--seeds", "1", "--workers", "1")


def on(command: str, path: str = S, default_out: bool = False) -> tuple[str, ...]:
    """The command line running `command` on one scenario file, with small budgets where it has them."""
    out = () if default_out else OUT
    extra: dict[str, tuple[str, ...]] = {
        "validate": (),
        "plan": ("--no-plots", *out),
        "batch": (*ONE_RUN, *out),
        "compare": (*ONE_RUN, *out),
        "bench-ik": ("--targets", "1", *out),
    }
    return (command, path, *extra[command])


COMMANDS = ("validate", "plan", "batch", "compare", "bench-ik")

# Files every command that reads a scenario refuses: (id, maker, a substring of the error line).
HOSTILE: list[tuple[str, Maker, str]] = [
    ("alias-bomb", write(alias_bomb), "expands to more than"),
    ("deep-flow-10000", write("a: " + "[" * 10_000 + "]" * 10_000 + "\n"), "nest deeper than"),
    ("9MB", sparse(9 * 1024 * 1024), "more than the 8388608"),
    ("folder", folder(), "folder"),
    ("non-utf8", write(b"schema_version: 1\nname: caf\xe9\xff\xfe\n"), "UTF-8"),
    ("empty", write(""), ""),
    ("yaml-list", write("- schema_version: 1\n- name: x\n"), "mapping"),
    ("typo-nmae", edit(("name: xie2020-case2", "nmae: xie2020-case2")), "did you mean name?"),
    ("dh-nan", edit(("d: 0.70}", "d: .nan}")), "finite"),
    ("target-out-of-reach", edit(("position: [-0.26, 0.28, 0.72]", "position: [30.0, 0.0, 0.0]")), "reach"),
    (
        "start-in-collision",
        edit((OBSTACLES_KEY, OBSTACLES_KEY + "  - {center: [-0.86, 1.81, 0.83], radius: 0.05}\n")),
        "collides",
    ),
]

# Files `validate` refuses (the same checks serve every command; the hostile ones above run through all).
FILE_CASES: list[tuple[str, Maker, str]] = [
    (
        "deep-block-300",
        write("".join(" " * (2 * k) + f"k{k}:\n" for k in range(300)) + " " * 600 + "x: 1\n"),
        "",
    ),
    ("recursive-alias", write("name: x\nloop: &a [1, *a]\n"), "contains it"),
    ("nul-bytes", write(b"schema_version: 1\nname: x\x00y\n"), ""),
    ("only-comments", write("# nothing here\n# at all\n"), ""),
    ("yaml-scalar", write("just a string\n"), "mapping"),
    ("two-documents", write(BASE + "\n---\n" + BASE), ""),
    ("yaml-syntax-error", write("schema_version: 1\nname: [unclosed\n"), "YAML"),
    ("tab-indent", write("schema_version: 1\narm:\n\tjoints: []\n"), ""),
    ("duplicate-key", edit(("seed: 1", "seed: 1\n  seed: 2")), "duplicate"),
    ("schema-version-2", edit(("schema_version: 1", "schema_version: 2")), "schema_version"),
    ("dh-length-1e300", edit(("d: 0.70}", "d: 1.0e+300}")), "less than or equal to 1000000"),
    ("dh-length-just-over-10km", edit(("d: 0.70}", "d: 10001.0}")), "the arm's reach is"),
    ("dh-offset-a-over-10km", edit(("a: 0.38,", "a: -20000.0,")), "the arm's reach is"),
    ("dh-alpha-inf", edit(("alpha: -90, d: 0.70}", "alpha: .inf, d: 0.70}")), "finite"),
    ("dh-theta-nan", edit(("theta: 0}", "theta: .nan}")), "finite"),
    ("joint-limits-inf", edit(("limits: [-180, 180]", "limits: [-.inf, .inf]")), "finite"),
    ("joint-limits-reversed", edit(("limits: [-180, 180]", "limits: [180, -180]")), "min < max"),
    ("start-joint-nan", edit(("joints: [0, -90, 180", "joints: [.nan, -90, 180")), "finite"),
    (
        "start-joint-count",
        edit(("joints: [0, -90, 180, -90, 0, 90, 90]", "joints: [0, -90, 180]")),
        "7 angles",
    ),
    ("start-outside-limits", edit(("0, 90, 90]", "0, 90, 270]")), "outside its limits"),
    ("goal-position-inf", edit(("position: [-0.26", "position: [.inf")), "finite"),
    ("goal-position-2d", edit(("position: [-0.26, 0.28, 0.72]", "position: [-0.26, 0.28]")), "3 items"),
    ("goal-tolerance-nan", edit(("tolerance: 0.02", "tolerance: .nan")), "finite"),
    ("goal-tolerance-zero", edit(("tolerance: 0.02", "tolerance: 0")), ""),
    ("goal-inside-obstacle", edit(("position: [-0.26, 0.28, 0.72]", "position: [-0.2, 0.6, 0.0]")), ""),
    ("obstacle-radius-negative", edit(("radius: 0.1}", "radius: -0.1}")), ""),
    ("obstacle-radius-zero", edit(("radius: 0.1}", "radius: 0}")), ""),
    ("obstacle-radius-ninf", edit(("radius: 0.1}", "radius: -.inf}")), ""),
    ("obstacle-center-nan", edit(("center: [-0.2, 0.6, 0.0]", "center: [.nan, 0.6, 0.0]")), "finite"),
    ("obstacle-unknown-shape", edit(("- {center: [-0.2", "- {shape: cone, center: [-0.2")), "unknown shape"),
    (
        "obstacle-box-size-2",
        edit(
            ("- {center: [-0.2, 0.6, 0.0], radius: 0.1}", "- {shape: box, center: [0, 3, 0], size: [1, 1]}")
        ),
        "",
    ),
    (
        "obstacle-capsule-degenerate",
        edit(
            (
                "- {center: [-0.2, 0.6, 0.0], radius: 0.1}",
                "- {shape: capsule, from: [0, 3, 0], to: [0, 3, 0], radius: 0.1}",
            )
        ),
        "",
    ),
    # The documented counts (docs/scenario-format.md, "Limits"), each just past.
    ("obstacles-10001", write(lambda: more_obstacles(10_001 - 3)), "10000"),
    ("joints-201", write(lambda: dh_arm(201, "{a: 0.0, alpha: 0, d: 0.01}")), "200"),
    ("body-shapes-1001", data(lambda d: d["base"].update(body=far_spheres(1001))), "1000"),
    ("urdf-chain-201-joints", both(write(chain_urdf(201), "long.urdf"), write(chain_scenario(201))), "200"),
    ("no-joints", data(lambda d: d["arm"].update(joints=[])), "no joints"),
    ("link-radius-negative", edit(("link_radius: 0.01", "link_radius: -0.01")), ""),
    ("link-radius-inf", edit(("link_radius: 0.01", "link_radius: .inf")), ""),
    ("link-radius-count", edit(("link_radius: 0.01", "link_radius: [0.01, 0.01]")), "radii"),
    ("step-zero", edit(("step: 0.2", "step: 0")), ""),
    ("step-inf", edit(("step: 0.2", "step: .inf")), ""),
    ("step-as-string", edit(("step: 0.2", 'step: "0.2"')), "valid number"),
    ("goal-bias-1.5", edit(("goal_bias: 0.01", "goal_bias: 1.5")), "less than or equal to 1"),
    ("goal-bias-nan", edit(("goal_bias: 0.01", "goal_bias: .nan")), ""),
    ("max-iterations-0", edit(("max_iterations: 20000", "max_iterations: 0")), "max_iterations"),
    ("max-iterations-negative", edit(("max_iterations: 20000", "max_iterations: -5")), "max_iterations"),
    ("max-iterations-1e12-string", edit(("max_iterations: 20000", "max_iterations: 1e12")), "max_iterations"),
    (
        "max-iterations-1e12-float",
        edit(("max_iterations: 20000", "max_iterations: 1.0e+12")),
        "max_iterations",
    ),
    ("max-iterations-quoted", edit(("max_iterations: 20000", 'max_iterations: "20000"')), "max_iterations"),
    ("seed-negative", edit(("seed: 1", "seed: -1")), "seed"),
    ("time-limit-negative", edit(("seed: 1", "seed: 1\n  time_limit: -1")), "time_limit"),
    ("time-limit-inf", edit(("seed: 1", "seed: 1\n  time_limit: .inf")), "time_limit"),
    ("time-limit-nan", edit(("seed: 1", "seed: 1\n  time_limit: .nan")), "time_limit"),
    ("time-limit-string", edit(("seed: 1", 'seed: 1\n  time_limit: "10"')), "time_limit"),
    ("sample-dt-zero", edit(("seed: 1", "seed: 1\ntrajectory: {sample_dt: 0}")), "sample_dt"),
    ("sample-dt-over-1", edit(("seed: 1", "seed: 1\ntrajectory: {sample_dt: 2.0}")), "sample_dt"),
    ("max-velocity-negative", edit(("seed: 1", "seed: 1\ntrajectory: {max_velocity: -30}")), "max_velocity"),
    ("max-velocity-nan", edit(("seed: 1", "seed: 1\ntrajectory: {max_velocity: .nan}")), "max_velocity"),
    ("max-acceleration-inf", edit(("seed: 1", "seed: 1\ntrajectory: {max_acceleration: .inf}")), ""),
    ("expect-success-rate-nan", edit(("success_rate: 0.9", "success_rate: .nan")), "success_rate"),
    (
        "unknown-nested-key",
        edit(("- {a: 0.38, alpha: 0,   d: 0.0}", "- {a: 0.38, alpha: 0,   d: 0.0, b: 1}")),
        "unknown field",
    ),
    ("unknown-planner-section-key", edit(("seed: 1", "seed: 1\n  rrt-star: {bogus: 1}")), "unknown field"),
    (
        "planner-key-of-another-planner",
        edit(("seed: 1", "seed: 1\n  joint_step: 0.5")),
        "does not use joint_step",
    ),
    ("unknown-algorithm", edit(("algorithm: rrt ", "algorithm: rrt-magic ")), "algorithm"),
    ("base-unknown-type", edit(("type: fixed ", "type: wobbly ")), ""),
    ("free-floating-mass-nan", data(lambda d: d.update(base=FLOATING_NAN_MASS)), "finite"),
    ("name-abs-path", named("/abs/path"), "name"),
    ("name-dotdot", named("../../x"), "name"),
    ("name-markup", named("[red]x[/]"), "name"),
    ("name-esc", named("esc\x1b[31mred"), "name"),
    ("name-newline", named("two\nlines"), "name"),
    ("name-empty", named(""), "name"),
    ("name-101-chars", named("n" * 101), ""),
    ("description-not-text", data(lambda d: d.update(description=[1, 2])), "description"),
    (
        "arm-scalar",
        write("schema_version: 1\nname: x\narm: 3\nstart: {joints: [0]}\ngoal: {position: [0, 0, 1]}\n"),
        "",
    ),
    ("missing-goal", data(lambda d: d.pop("goal")), "missing required field"),
    ("urdf-missing", write(urdf_scenario("missing.urdf")), "missing.urdf"),
    (
        "urdf-malformed-xml",
        with_urdf(write("<robot name='m'><link name='base'>", "mini.urdf")),
        "does not parse",
    ),
    ("urdf-not-a-robot", with_urdf(write("<?xml version='1.0'?><html><body/></html>", "mini.urdf")), ""),
    ("urdf-xml-entity-bomb", with_urdf(write(XML_BOMB, "mini.urdf")), ""),
    ("urdf-non-utf8", with_urdf(write(b"\xff\xfe<\x00r\x00o\x00\xff\xff", "mini.urdf")), ""),
    ("urdf-folder", with_urdf(folder("mini.urdf")), ""),
    ("urdf-9MB-sparse", with_urdf(sparse(9 * 1024 * 1024, "mini.urdf")), ""),
    ("urdf-origin-nan", with_urdf(write(mini_urdf(xyz="nan 0 0"), "mini.urdf")), ""),
    (
        "urdf-origin-1e300",
        with_urdf(write(mini_urdf(xyz="0 0 1e300"), "mini.urdf")),
        "must be finite, at most 10000",
    ),
    (
        "urdf-unknown-tip-link",
        with_urdf(
            write(mini_urdf(), "mini.urdf"), urdf_scenario().replace("tip_link: tool0", "tip_link: nope")
        ),
        "nope",
    ),
    (
        "urdf-mesh-missing",
        with_urdf(
            write(
                mini_urdf('<collision><geometry><mesh filename="gone.stl"/></geometry></collision>'),
                "mini.urdf",
            )
        ),
        "gone.stl",
    ),
    (
        "urdf-mesh-garbage",
        both(
            write(b"\x00\x01 not a mesh at all", "junk.stl"),
            with_urdf(
                write(
                    mini_urdf('<collision><geometry><mesh filename="junk.stl"/></geometry></collision>'),
                    "mini.urdf",
                )
            ),
        ),
        "",
    ),
    (
        "srdf-malformed",
        both(
            write("<robot name='m'><disable", "mini.srdf"),
            with_urdf(write(mini_urdf(), "mini.urdf"), urdf_scenario(extra=", srdf: mini.srdf")),
        ),
        "does not parse",
    ),
    # Planner options, orientation, sampling, links: each just outside its bounds or of the wrong type.
    ("clearance-margin-zero", data(lambda d: d["planner"].update(clearance_margin=0)), "clearance_margin"),
    ("shortcut-rounds-negative", data(lambda d: d["planner"].update(shortcut_rounds=-1)), "shortcut_rounds"),
    ("shortcut-as-string", data(lambda d: d["planner"].update(shortcut="yes")), "shortcut"),
    ("ik-operations-zero", data(lambda d: d["planner"].update(ik_operations=0)), "ik_operations"),
    ("connect-radius-negative", data(lambda d: d["planner"].update(connect_radius=-1.0)), "connect_radius"),
    (
        "goal-configurations-65",
        data(lambda d: d["planner"].update({"rrt-connect": {"goal_configurations": 65}})),
        "goal_configurations",
    ),
    ("seed-float", data(lambda d: d["planner"].update(seed=1.5)), "seed"),
    (
        "sampling-min-over-max",
        data(lambda d: d["planner"].update(sampling={"min": [1, -1, -1], "max": [-1, 1, 1]})),
        "",
    ),
    (
        "reaction-null-space-fixed-base",
        data(lambda d: d["planner"].update(reaction_null_space=True)),
        "reaction_null_space",
    ),
    ("self-collision-as-int", data(lambda d: d["arm"].update(self_collision=1)), "self_collision"),
    ("allowed-collisions-no-link-99", data(lambda d: d["arm"].update(allowed_collisions=[[1, 99]])), "99"),
    ("mounted-links-zero", data(lambda d: d["base"].update(mounted_links=[0])), "mounted_links"),
    ("rk4-steps-1001", data(lambda d: d.update(base={**FLOATING, "rk4_steps": 1001})), "rk4_steps"),
    *(
        (
            f"attitude-limit-{value}",
            data(lambda d, v=value: d.update(base={**FLOATING, "max_attitude_change_deg": v})),
            "max_attitude_change_deg",
        )
        for value in (0, -5, 180, 360, float("nan"), "ten")
    ),
    (
        "body-inside-an-obstacle",
        data(
            lambda d: d.update(
                base={**FLOATING, "body": [{"shape": "box", "center": [0, -1, 0], "size": [0.4, 0.4, 0.4]}]},
                obstacles=[*d["obstacles"], {"center": [0.0, -1.0, 0.25], "radius": 0.1}],
            )
        ),
        "overlaps the spacecraft's body shape 1 at the start",
    ),
    (
        "body-within-the-margin-of-an-obstacle",
        data(
            lambda d: d.update(
                base={
                    "type": "fixed",
                    "body": [{"shape": "box", "center": [0, -1, 0], "size": [0.4, 0.4, 0.4]}],
                },
                obstacles=[*d["obstacles"], {"center": [0.0, -1.0, 0.30005], "radius": 0.1}],
            )
        ),
        "within planner.clearance_margin",
    ),
    (
        "start-by-unknown-joint-name",
        data(lambda d: d["start"].update(joints={"elbow": 0})),
        "unknown joints elbow",
    ),
    ("quaternion-not-unit", data(lambda d: d["goal"].update(orientation={"quaternion": [2, 0, 0, 0]})), ""),
    (
        "orientation-both-forms",
        data(lambda d: d["goal"].update(orientation={"rpy": [0, 0, 0], "quaternion": [1, 0, 0, 0]})),
        "",
    ),
    (
        "angular-tolerance-180",
        data(lambda d: d["goal"].update(orientation={"rpy": [0, 0, 0]}, angular_tolerance=180)),
        "angular_tolerance",
    ),
    ("expect-unknown-key", data(lambda d: d["expect"].update(max_median_iterationz=5)), "did you mean"),
    ("trajectory-mode-unknown", data(lambda d: d.update(trajectory={"mode": "zigzag"})), "mode"),
]


def _cases() -> Iterator[tuple[str, Case]]:
    # Hostile files through every command.
    for kind, make, says in HOSTILE:
        for command in COMMANDS:
            yield f"{command}-{kind}", Case(on(command), make, says=says)
    for kind, make, says in FILE_CASES:
        yield f"validate-{kind}", Case(on("validate"), make, says=says)

    # Names that would write outside out/, through every command that names a folder after the scenario
    # (default --out, so that the name decides where the files go).
    for scenario_name, absent in (
        ("../../x", ()),
        ("/abs/path", ("/abs/path", "/abs")),
        ("../../../../../../../../../../tmp/spacearm-corpus-escape", ("/tmp/spacearm-corpus-escape",)),
    ):
        for command in ("plan", "compare", "bench-ik", "batch"):
            tag = scenario_name.strip("./").replace("/", "-")[:20]
            yield (
                f"{command}-name-{tag}",
                Case(on(command, default_out=True), named(scenario_name), says="name", absent=absent),
            )

    # A scenario with an absolute name inside the temporary folder: exact detection of an escape.
    def absolute_name(inp: Path, cwd: Path) -> None:
        named(str(inp.parent / "escaped"))(inp, cwd)

    yield "plan-name-absolute-tmp", Case(on("plan", default_out=True), absolute_name, says="name")

    # File names with markup, an ESC or a newline: reported as written, in one line.
    typo = edited(("name: xie2020-case2", "nmae: xie2020-case2"))
    yield (
        "validate-file-named-markup-bad",
        Case(("validate", "{in}/[red]bad.yaml"), write(typo, "[red]bad.yaml"), says="[red]bad.yaml"),
    )
    yield (
        "validate-file-named-markup-good",
        Case(  # in the working folder, so that the table's title does not wrap the name
            ("validate", "[red]bad.yaml"), in_cwd("[red]bad.yaml", BASE), codes=(0,), says="[red]bad.yaml"
        ),
    )
    yield "validate-file-named-esc", Case(("validate", "{in}/e\x1b[31m.yaml"), write(typo, "e\x1b[31m.yaml"))
    yield (
        "validate-file-named-newline",
        Case(("validate", "{in}/two\nlines.yaml"), write(typo, "two\nlines.yaml")),
    )
    yield "plan-file-named-markup-bad", Case(on("plan", "{in}/[red]bad.yaml"), write(typo, "[red]bad.yaml"))
    yield (
        "validate-description-esc-accepted",
        Case(
            on("validate"), data(lambda d: d.update(description="\x1b[31mred\x1b[0m and\nmore")), codes=(0,)
        ),
    )
    yield (
        "validate-urdf-accepted",
        Case(on("validate"), with_urdf(write(mini_urdf(), "mini.urdf")), codes=(0,)),
    )
    yield "plan-urdf-malformed", Case(on("plan"), with_urdf(write("<robot name='m'><link", "mini.urdf")))
    yield "plan-urdf-missing", Case(on("plan"), write(urdf_scenario("missing.urdf")))
    yield "batch-urdf-malformed", Case(on("batch"), with_urdf(write("<robot name='m'><link", "mini.urdf")))

    # Values accepted as written: bounded work that completes.
    yield (
        "plan-max-iterations-1e12-int",
        Case(
            on("plan"),
            edit(("max_iterations: 20000", "max_iterations: 1000000000000")),
            codes=(0, 1),
            seconds=60,
        ),
    )
    yield (
        "plan-max-iterations-1e30-int",
        Case(
            on("plan"),
            edit(("max_iterations: 20000", "max_iterations: 1000000000000000000000000000000")),
            codes=(0, 1, 2),
            seconds=60,
        ),
    )
    yield (
        "plan-max-iterations-1e30-flag",
        Case(("plan", "--max-iterations", "1" + "0" * 30, "--no-plots", *OUT), codes=(0, 1, 2), seconds=60),
    )
    yield (
        "plan-seed-1e30-in-file",
        Case(on("plan"), data(lambda d: d["planner"].update(seed=10**30)), codes=(0, 1, 2), seconds=60),
    )
    yield (
        "plan-seed-1e30-flag",
        Case(("plan", "--seed", "1" + "0" * 30, "--no-plots", *OUT), codes=(0, 1, 2), seconds=60),
    )
    yield (
        "plan-time-limit-0-in-file",
        Case(on("plan"), edit(("seed: 1", "seed: 1\n  time_limit: 0")), codes=(0, 1), seconds=60),
    )
    # ... and values refused only after the plan: one line, nothing written.
    yield (
        "plan-max-velocity-1e-9",
        Case(
            on("plan"),
            edit(("seed: 1", "seed: 1\ntrajectory: {max_velocity: 1.0e-9}")),
            says="the trajectory would take",
        ),
    )
    yield (
        "plan-sample-dt-1e-7",
        Case(
            on("plan"),
            edit(("seed: 1", "seed: 1\ntrajectory: {sample_dt: 1.0e-7}")),
            says="samples at trajectory.sample_dt",
        ),
    )
    yield "plan-time-limit-nan-in-file", Case(on("plan"), edit(("seed: 1", "seed: 1\n  time_limit: .nan")))
    yield (
        "plan-max-iterations-0-in-file",
        Case(on("plan"), edit(("max_iterations: 20000", "max_iterations: 0"))),
    )
    yield (
        "batch-max-iterations-string",
        Case(on("batch"), edit(("max_iterations: 20000", 'max_iterations: "x"'))),
    )

    # Flags.
    finite = "must be a positive, finite number"
    flags: list[tuple[str, tuple[str, ...], str]] = [
        ("plan-time-limit-0", ("plan", "--time-limit", "0", *OUT), finite),
        ("plan-time-limit-inf", ("plan", "--time-limit", "inf", *OUT), finite),
        ("plan-time-limit-nan", ("plan", "--time-limit", "nan", *OUT), finite),
        ("plan-time-limit-negative", ("plan", "--time-limit", "-1", *OUT), finite),
        ("plan-time-limit-word", ("plan", "--time-limit", "soon", *OUT), ""),
        ("batch-time-limit-0", ("batch", str(CASE2), "--time-limit", "0", *ONE_RUN, *OUT), finite),
        ("batch-time-limit-negative", ("batch", str(CASE2), "--time-limit", "-1", *ONE_RUN, *OUT), finite),
        ("batch-time-limit-inf", ("batch", str(CASE2), "--time-limit", "inf", *ONE_RUN, *OUT), finite),
        ("batch-seeds-0", ("batch", str(CASE2), "--seeds", "0", *OUT), ""),
        ("batch-seeds-1e8", ("batch", str(CASE2), "--seeds", "100000000", *OUT), "less than or equal to"),
        ("batch-seeds-negative", ("batch", str(CASE2), "--seeds", "-3", *OUT), ""),
        ("compare-seeds-0", ("compare", "--seeds", "0", *OUT), ""),
        ("compare-seeds-1e8", ("compare", "--seeds", "100000000", *OUT), "less than or equal to"),
        ("compare-first-seed-negative", ("compare", "--first-seed", "-1", *OUT), ""),
        ("bench-ik-targets-1e9", ("bench-ik", "--targets", "1000000000", *OUT), "less than or equal to"),
        ("bench-ik-targets-0", ("bench-ik", "--targets", "0", *OUT), ""),
        ("bench-ik-targets-1000001", ("bench-ik", "--targets", "1000001", *OUT), "less than or equal to"),
        ("batch-seeds-100001", ("batch", str(CASE2), "--seeds", "100001", *OUT), "less than or equal to"),
        ("compare-seeds-100001", ("compare", "--seeds", "100001", *OUT), "less than or equal to"),
        ("bench-ik-tolerance-0", ("bench-ik", "--tolerance", "0", *OUT), finite),
        ("bench-ik-tolerance-inf", ("bench-ik", "--tolerance", "inf", *OUT), finite),
        ("bench-ik-tolerance-nan", ("bench-ik", "--tolerance", "nan", *OUT), finite),
        ("bench-ik-max-iterations-0", ("bench-ik", "--max-iterations", "0", *OUT), ""),
        ("bench-ik-solvers-unknown", ("bench-ik", "--solvers", "magic", *OUT), ""),
        ("bench-ik-angular-tolerance-0", ("bench-ik", "--pose", "--angular-tolerance", "0", *OUT), finite),
        ("compare-tolerance-0", ("compare", "--tolerance", "0", *OUT), finite),
        ("compare-tolerance-negative", ("compare", "--tolerance", "-0.1", *OUT), finite),
        ("compare-goal-bias-word", ("compare", "--goal-bias", "x", *OUT), ""),
        ("compare-goal-bias-2", ("compare", "--goal-bias", "0,2", *OUT), ""),
        ("compare-bases-unknown", ("compare", "--bases", "wobbly", *OUT), ""),
        ("compare-algorithms-unknown", ("compare", "--algorithms", "magic", *OUT), ""),
        ("compare-workers-0", ("compare", "--workers", "0", *OUT), ""),
        ("batch-workers-0", ("batch", str(CASE2), "--workers", "0", "--seeds", "1", *OUT), ""),
        (
            "batch-address-not-a-url",
            ("batch", str(CASE2), "--executor", "dask", "--address", "not a url", "--seeds", "1", *OUT),
            "is not a Dask scheduler address",
        ),
        (
            "batch-address-without-dask",
            ("batch", str(CASE2), "--address", "tcp://127.0.0.1:1", "--seeds", "1", *OUT),
            "",
        ),
        ("batch-executor-nonsense", ("batch", str(CASE2), "--executor", "nonsense", *OUT), ""),
        ("batch-algorithms-unknown", ("batch", str(CASE2), "--algorithms", "magic", *ONE_RUN, *OUT), ""),
        ("plan-algorithm-unknown", ("plan", "--algorithm", "magic", *OUT), ""),
        ("plan-algorithm-two", ("plan", "--algorithm", "rrt,rrt-star", *OUT), ""),
        (
            "plan-option-of-another-planner",
            ("plan", "--algorithm", "rrt-connect", "--goal-bias", "0.1", *OUT),
            "not an option of rrt-connect",
        ),
        ("plan-goal-bias-2", ("plan", "--goal-bias", "2", *OUT), ""),
        ("plan-seed-negative", ("plan", "--seed", "-1", *OUT), ""),
        ("plan-seed-word", ("plan", "--seed", "abc", *OUT), ""),
        ("plan-max-iterations-0", ("plan", "--max-iterations", "0", *OUT), ""),
        ("plan-trajectory-unknown", ("plan", "--trajectory", "zigzag", *OUT), ""),
        ("plan-unknown-flag", ("plan", "--bogus", *OUT), ""),
        ("validate-unknown-flag", ("validate", "--bogus", str(CASE2)), ""),
        ("batch-unknown-flag", ("batch", str(CASE2), "--bogus", *OUT), ""),
        ("compare-unknown-flag", ("compare", "--bogus", *OUT), ""),
        ("bench-ik-unknown-flag", ("bench-ik", "--bogus", *OUT), ""),
        ("view-unknown-flag", ("view", "--bogus", "{in}/p.json"), ""),
        ("unknown-command", ("plna", str(CASE2)), ""),
        ("validate-missing-argument", ("validate",), ""),
        ("batch-missing-argument", ("batch", *OUT), ""),
        ("view-missing-argument", ("view",), ""),
        ("plan-seed-missing-value", ("plan", str(CASE2), *OUT, "--seed"), ""),
        ("validate-no-such-scenario", ("validate", "no_such_scenario"), "no_such_scenario"),
        ("plan-no-such-scenario", ("plan", "no_such_scenario", *OUT), "no_such_scenario"),
        ("plan-close-to-shipped", ("plan", "xie2020_case3", *OUT), "did you mean"),
        ("batch-no-such-scenario", ("batch", "no_such_scenario", *ONE_RUN, *OUT), "no_such_scenario"),
        ("compare-no-such-scenario", ("compare", "no_such_scenario", *ONE_RUN, *OUT), "no_such_scenario"),
        ("bench-ik-no-such-scenario", ("bench-ik", "no_such_scenario", *OUT), "no_such_scenario"),
        ("plan-no-such-absolute-file", ("plan", "{in}/nope/none.yaml", *OUT), "no such file"),
        ("plan-out-empty", ("plan", str(CASE2), "--no-plots", "--out", ""), ""),
        ("batch-out-empty", ("batch", str(CASE2), *ONE_RUN, "--out", ""), ""),
        ("compare-out-empty", ("compare", *ONE_RUN, "--out", ""), ""),
        ("bench-ik-out-empty", ("bench-ik", "--targets", "1", "--out", ""), ""),
    ]
    for key, argv, says in flags:
        yield key, Case(argv, write(PATH_DOC, "p.json") if "{in}/p.json" in argv else None, says=says)

    existing = in_cwd("out/afile")
    for command, argv in (
        ("plan", ("plan", str(CASE2), "--no-plots")),
        ("batch", ("batch", str(CASE2), *ONE_RUN)),
        ("compare", ("compare", *ONE_RUN)),
        ("bench-ik", ("bench-ik", "--targets", "1")),
    ):
        yield f"{command}-out-is-a-file", Case((*argv, "--out", "{cwd}/out/afile"), existing)
        yield f"{command}-out-under-a-file", Case((*argv, "--out", "{cwd}/out/afile/sub"), existing)
    yield (
        "batch-ompl-log-under-a-file",
        Case(
            ("batch", str(CASE2), *ONE_RUN, *OUT, "--ompl-log", "{cwd}/out/afile/bench.log"),
            existing,
            says="is a file, not a folder",
        ),
    )
    yield (
        "batch-junit-is-a-folder",
        Case(("batch", str(CASE2), *ONE_RUN, *OUT, "--junit", "{cwd}/out/jdir"), in_cwd("out/jdir", "dir")),
    )
    yield (
        "batch-junit-under-a-file",
        Case(("batch", str(CASE2), *ONE_RUN, *OUT, "--junit", "{cwd}/out/afile/j.xml"), existing),
    )
    yield (
        "batch-folder-of-bad-files",
        Case(
            ("batch", "{in}/suite", *ONE_RUN, *OUT),
            both(write(alias_bomb(), "suite/bomb.yaml"), write(typo, "suite/typo.yaml")),
            errors=2,
        ),
    )
    yield "batch-empty-folder", Case(("batch", "{in}/suite", *ONE_RUN, *OUT), folder("suite"))

    # view: path.json files that are not one, and scenarios that do not match.
    view_cases: list[tuple[str, tuple[str, ...], Maker | None, str]] = [
        ("view-not-json", ("view", "{in}/p.json"), write("{not json", "p.json"), "not a JSON file"),
        ("view-json-list", ("view", "{in}/p.json"), write("[1, 2]", "p.json"), "no scenario block"),
        ("view-json-deep", ("view", "{in}/p.json"), write("[" * 100_000 + "]" * 100_000, "p.json"), ""),
        ("view-non-utf8", ("view", "{in}/p.json"), write(b"\xff\xfe{}", "p.json"), ""),
        ("view-9MB", ("view", "{in}/p.json"), sparse(9 * 1024 * 1024, "p.json"), ""),
        ("view-empty", ("view", "{in}/p.json"), write("", "p.json"), ""),
        (
            "view-not-shipped-no-scenario",
            ("view", "{in}/p.json"),
            write(PATH_DOC, "p.json"),
            "not a shipped one",
        ),
        (
            "view-scenario-mismatch",
            ("view", "{in}/p.json", "--scenario", str(CASE2)),
            write(PATH_DOC, "p.json"),
            "planned from scenario",
        ),
        (
            "view-scenario-bad-file",
            ("view", "{in}/p.json", "--scenario", S),
            both(write(PATH_DOC, "p.json"), write(typo)),
            "did you mean name?",
        ),
        (
            "view-scenario-alias-bomb",
            ("view", "{in}/p.json", "--scenario", S),
            both(write(PATH_DOC, "p.json"), write(alias_bomb())),
            "expands to more than",
        ),
        (
            "view-scenario-unknown-name",
            ("view", "{in}/p.json", "--scenario", "no_such_scenario"),
            write(PATH_DOC, "p.json"),
            "no_such_scenario",
        ),
        ("view-path-is-a-folder", ("view", "{in}/p.json"), folder("p.json"), ""),
        ("view-path-missing", ("view", "{in}/p.json"), None, ""),
        (
            "view-out-is-a-folder",
            ("view", "{in}/p.json", "--out", "{cwd}/out/vdir"),
            both(write(PATH_DOC, "p.json"), in_cwd("out/vdir", "dir")),
            "",
        ),
    ]
    for key, argv, view_make, says in view_cases:
        yield key, Case(argv, view_make, says=says)

    # Accepted: the harness's controls (default output folders under cwd/out, bounded work).
    yield "plan-accepted-default-out", Case(("plan", "--no-plots"), codes=(0,), seconds=60)
    yield "batch-accepted-default-out", Case(("batch", str(CASE2), *ONE_RUN), codes=(0,), seconds=60)
    yield "compare-accepted-default-out", Case(("compare", *ONE_RUN), codes=(0,), seconds=90)
    yield "bench-ik-accepted-default-out", Case(("bench-ik", "--targets", "1"), codes=(0,), seconds=90)

    # Subprocesses: what could block or allocate without bound, refused at once.
    for command in COMMANDS:
        yield (
            f"{command}-fifo",
            Case(on(command), fifo(), says="not a regular file", seconds=AT_ONCE_S, process=True),
        )
        yield (
            f"{command}-dev-zero",
            Case(on(command, "/dev/zero"), says="not a regular file", seconds=AT_ONCE_S, process=True),
        )
    yield (
        "batch-folder-with-a-fifo",
        Case(("batch", "{in}/suite", *ONE_RUN, *OUT), fifo("suite/f.yaml"), seconds=AT_ONCE_S, process=True),
    )
    yield "view-fifo", Case(("view", "{in}/p.json"), fifo("p.json"), seconds=AT_ONCE_S, process=True)
    yield "view-dev-zero", Case(("view", "/dev/zero"), seconds=AT_ONCE_S, process=True)
    yield (
        "view-scenario-fifo",
        Case(
            ("view", "{in}/p.json", "--scenario", S),
            both(write(PATH_DOC, "p.json"), fifo()),
            says="not a regular file",
            seconds=AT_ONCE_S,
            process=True,
        ),
    )
    yield (
        "validate-urdf-fifo",
        Case(on("validate"), with_urdf(fifo("mini.urdf")), seconds=AT_ONCE_S, process=True),
    )
    yield (
        "validate-urdf-dev-zero",
        Case(on("validate"), write(urdf_scenario("/dev/zero")), seconds=AT_ONCE_S, process=True),
    )
    yield (
        "validate-urdf-mesh-fifo",
        Case(
            on("validate"),
            both(
                fifo("m.stl"),
                with_urdf(
                    write(
                        mini_urdf('<collision><geometry><mesh filename="m.stl"/></geometry></collision>'),
                        "mini.urdf",
                    )
                ),
            ),
            seconds=AT_ONCE_S,
            process=True,
        ),
    )
    yield (
        "validate-srdf-fifo",
        Case(
            on("validate"),
            both(
                fifo("mini.srdf"),
                with_urdf(write(mini_urdf(), "mini.urdf"), urdf_scenario(extra=", srdf: mini.srdf")),
            ),
            seconds=AT_ONCE_S,
            process=True,
        ),
    )
    # 10 001 joints, 10 km of arm: refused before anything costly (it once took > 10 min and 2 GB).
    yield (
        "validate-too-many-joints-10001",
        Case(
            on("validate"),
            write(lambda: dh_arm(10_001, "{a: 0.0, alpha: 0, d: 1.0}")),
            says="200",
            seconds=30,
            process=True,
        ),
    )
    # Within the limits: 200 joints and 10 000 obstacles validate in bounded time.
    yield (
        "validate-joints-200-accepted",
        Case(
            on("validate"),
            write(lambda: dh_arm(200, "{a: 0.0, alpha: 0, d: 0.01}")),
            codes=(0,),
            seconds=30,
            process=True,
        ),
    )
    yield (
        "validate-obstacles-10000-accepted",
        Case(on("validate"), write(lambda: more_obstacles(10_000 - 3)), codes=(0,), seconds=30, process=True),
    )
    # Just past the value limit: 500 000 zeros and a few, in 1 MB.
    yield (
        "validate-500004-values",
        Case(
            on("validate"),
            write(lambda: flat_list(1_000_010)),
            says="more than 500000 values",
            seconds=30,
            process=True,
        ),
    )
    # An 8 MiB file (at the size limit) of about 4.2 million values: past the value limit, refused at
    # once, not after building every value.
    yield (
        "validate-8MiB-of-values",
        Case(
            on("validate"),
            write(lambda: flat_list(8 * 1024 * 1024)),
            says="more than 500000 values",
            seconds=AT_ONCE_S,
            process=True,
        ),
    )
    # A server that accepts and never answers (bound: the 10 s connect timeout and the process start).
    yield (
        "batch-address-silent-server",
        Case(
            ("batch", str(CASE2), "--executor", "dask", "--address", "{dask}", "--seeds", "1", *OUT),
            seconds=30,
            process=True,
        ),
    )


# ---------------------------------------------------------------------------------------------
# Round three: URDFs, meshes, path.json, runs.jsonl, budgets and numbers (docs/scenario-format.md, limits).


def urdf_edit(old: str, new: str) -> Maker:
    """The mini URDF arm with `old` replaced once by `new`, and its scenario."""
    text = mini_urdf()
    assert old in text, old
    return with_urdf(write(text.replace(old, new, 1), "mini.urdf"))


def symlink_loop(name: str) -> Maker:
    def make(inp: Path, cwd: Path) -> None:
        (inp / name).symlink_to(inp / name)

    return make


def runs_jsonl(kind: str) -> Maker:
    """A runs.jsonl in the batch's --out folder ({out}: cwd/out/run) that is `kind`: a link to /dev/zero,
    a FIFO, a sparse gigabyte line, or a line nested past JSON's parser."""

    def make(inp: Path, cwd: Path) -> None:
        write(BASE)(inp, cwd)
        runs = cwd / "out" / "run" / "runs.jsonl"
        runs.parent.mkdir(parents=True)
        if kind == "dev-zero":
            runs.symlink_to("/dev/zero")
        elif kind == "fifo":
            os.mkfifo(runs)
        elif kind == "gigabyte-line":
            with runs.open("wb") as fh:
                fh.truncate(1024**3)
        else:
            runs.write_bytes(b"[" * 200_000 + b"\n")

    return make


_PLANNED: dict[str, Any] = {}


def path_json(change: Callable[[dict[str, Any]], object]) -> Maker:
    """A path.json of a Case 2 plan (planned once, when the first such case runs), changed by `change`."""

    def make(inp: Path, cwd: Path) -> None:
        if "doc" not in _PLANNED:
            import spacearm_cli as sa

            _PLANNED["doc"] = sa.plan(CASE2, seed=1).document
        doc = json.loads(json.dumps(_PLANNED["doc"]))
        change(doc)
        (inp / "p.json").write_text(json.dumps(doc, allow_nan=True))

    return make


VIEW = ("view", "{in}/p.json", "--scenario", str(CASE2), *OUT[:1], "{out}/view.html")


def _round_three() -> Iterator[tuple[str, Case]]:
    urdf_cases = {
        "axis-of-2": (('<axis xyz="0 0 1"/>', '<axis xyz="0 1"/>'), "has 2 numbers, expected 3"),
        "rpy-nan": (('<origin xyz="0 0 0.5"/>', '<origin xyz="0 0 0.5" rpy="nan 0 0"/>'), "must be finite"),
        "encoding": (('<?xml version="1.0"?>', '<?xml version="1.0" encoding="klingon"?>'), "parse"),
        "duplicate-link": (('<link name="l2"/>', '<link name="l2"/><link name="l1"/>'), "two links"),
        "self-parent": (
            ('<parent link="l1"/><child link="l2"/>', '<parent link="l2"/><child link="l2"/>'),
            "own parent",
        ),
        "cycle": (
            ('<parent link="base"/><child link="l1"/>', '<parent link="l2"/><child link="l1"/>'),
            "cycle",
        ),
        "two-parents": (
            ('<parent link="l2"/><child link="tool0"/>', '<parent link="l2"/><child link="l1"/>'),
            "two parents",
        ),
    }
    for key, ((old, new), says) in urdf_cases.items():  # the self-parent and the cycle once hung or blew up
        yield (
            f"validate-urdf-{key}",
            Case(on("validate"), urdf_edit(old, new), says=says, seconds=AT_ONCE_S, process=True),
        )
    yield (
        "validate-urdf-sparse-5GB",
        Case(
            on("validate"),
            with_urdf(sparse(5 * 1024**3, "mini.urdf")),
            says="may have",
            seconds=AT_ONCE_S,
            process=True,
        ),
    )
    yield (
        "validate-urdf-symlink-loop",
        Case(on("validate"), with_urdf(symlink_loop("mini.urdf")), says="symbolic links"),
    )
    yield (
        "validate-srdf-symlink-loop",
        Case(
            on("validate"),
            with_urdf(
                both(write(mini_urdf(), "mini.urdf"), symlink_loop("mini.srdf")),
                urdf_scenario(extra=", srdf: mini.srdf"),
            ),
            says="symbolic links",
        ),
    )
    mesh = '<collision><geometry><mesh filename="part.stl"/></geometry></collision>'
    yield (
        "validate-mesh-sparse-100MB",
        Case(
            on("validate"),
            both(
                write(mini_urdf(mesh), "mini.urdf"), sparse(100 * 1024**2, "part.stl"), write(urdf_scenario())
            ),
            says="may have",
            seconds=AT_ONCE_S,
            process=True,
        ),
    )
    for kind in ("dev-zero", "fifo"):
        yield (
            f"batch-resume-runs-jsonl-{kind}",
            Case(
                ("batch", S, *ONE_RUN, "--resume", *OUT),
                runs_jsonl(kind),
                says="not a regular file",
                seconds=AT_ONCE_S,
                process=True,
            ),
        )
    for kind in ("gigabyte-line", "deep-nesting"):  # unreadable records: the runs run again
        yield (
            f"batch-resume-runs-jsonl-{kind}",
            Case(
                ("batch", S, *ONE_RUN, "--resume", *OUT),
                runs_jsonl(kind),
                codes=(0,),
                seconds=60,
                process=True,
            ),
        )
    yield (
        "bench-ik-max-iterations-1e12",
        Case(
            ("bench-ik", S, "--targets", "1", "--max-iterations", "1000000000000", *OUT),
            write(BASE),
            says="--max-iterations",
        ),
    )
    budgets = {
        "joint-step-1e-300": {"algorithm": "rrt-connect", "joint_step": 1e-300},
        "shortcut-rounds-1e9": {"shortcut": True, "shortcut_rounds": 1_000_000_000},
        "ik-operations-1e9": {"ik_operations": 1_000_000_000, "time_limit": 10},
    }
    for key, values in budgets.items():
        yield (
            f"plan-{key}",
            Case(
                on("plan"),
                data(lambda d, v=values: d["planner"].update(v)),
                says="planner.",
                seconds=AT_ONCE_S,
                process=True,
            ),
        )
    numbers = {
        "dh-offset-1e300": lambda d: d["arm"]["joints"][3].update(a=1e300),
        "obstacle-centre-1e300": lambda d: d["obstacles"][0].update(center=[1e300, 0.0, 0.0]),
        "goal-1e300": lambda d: d["goal"].update(position=[1e300, 0.0, 0.0]),
        "max-velocity-1e300": lambda d: d.setdefault("trajectory", {}).update(max_velocity=1e300),
    }
    for key, change in numbers.items():  # one line, and no RuntimeWarning beside it
        yield (
            f"plan-{key}",
            Case(
                on("plan"),
                data(change),
                says="less than or equal to 1000000",
                seconds=AT_ONCE_S,
                process=True,
            ),
        )
    yield (
        "plan-goal-the-start-meets",
        Case(
            on("plan"),
            edit(("position: [-0.26, 0.28, 0.72]", "position: [-0.86, 1.81, 0.83]")),
            codes=(0,),
            says="the start already meets the goal",
        ),
    )
    views = {
        "mode-missing": (lambda d: d["trajectory"].pop("requested_mode"), "requested_mode"),
        "mode-int": (lambda d: d["trajectory"].update(requested_mode=3), "requested_mode"),
        "mode-unknown": (lambda d: d["trajectory"].update(requested_mode="wobble"), "requested_mode"),
        "nan-angles": (lambda d: d["path"][1]["joints_deg"].__setitem__(0, float("nan")), "not all finite"),
        "huge-tree": (lambda d: d["tree"]["end_effector"][1].__setitem__(0, 1e300), "not all finite"),
    }
    for key, (change, says) in views.items():
        yield f"view-path-json-{key}", Case(VIEW, path_json(change), says=says)
    yield (
        "view-path-json-sparse-100MB",
        Case(VIEW, sparse(100 * 1024**2, "p.json"), says="may have", seconds=AT_ONCE_S, process=True),
    )


def _corpus() -> list[Case]:
    cases = [replace(case, key=key) for key, case in (*_cases(), *_round_three())]
    keys = [c.key for c in cases]
    assert len(keys) == len(set(keys)), sorted(k for k in keys if keys.count(k) > 1)
    return cases


CASES = _corpus()
CORPUS = [pytest.param(case, id=case.key) for case in CASES]


def test_the_corpus_is_large_and_covers_every_command() -> None:
    assert len(CORPUS) >= 70
    commands = {case.argv[0] for case in CASES}
    assert {"validate", "plan", "batch", "compare", "bench-ik", "view"} <= commands
    assert sum(case.process for case in CASES) >= 10


# ---------------------------------------------------------------------------------------------
# Running a case.


def _tree(root: Path) -> set[Path]:
    """Every path under `root` (folders, files, FIFOs; links not followed)."""
    found: set[Path] = set()
    for folder_, dirs, files in os.walk(root):
        base = Path(folder_)
        found.update(base / d for d in dirs)
        found.update(base / f for f in files)
    return found


def _argv(case: Case, inp: Path, cwd: Path, dask: str) -> list[str]:
    values = {"{in}": str(inp), "{cwd}": str(cwd), "{out}": str(cwd / "out" / "run"), "{dask}": dask}
    out = []
    for arg in case.argv:
        for mark, value in values.items():
            arg = arg.replace(mark, value)
        out.append(arg)
    return out


# Runs `python -m spacearm_cli ARGS` with an address-space limit (sys.argv: ["spacearm", *ARGS]).
_LIMITED = (
    "import resource, runpy, sys\n"
    f"resource.setrlimit(resource.RLIMIT_AS, ({ADDRESS_SPACE}, {ADDRESS_SPACE}))\n"
    "sys.argv[0] = 'spacearm'\n"
    "runpy.run_module('spacearm_cli', run_name='__main__')\n"
)


def _subprocess(
    argv: list[str], cwd: Path, env: dict[str, str], timeout: float
) -> tuple[int | None, str, str]:
    proc = subprocess.Popen(
        [sys.executable, "-c", _LIMITED, *argv],
        cwd=cwd,
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    try:
        out, err = proc.communicate(timeout=timeout)
        code: int | None = proc.returncode
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)  # the process and any worker it started, no more
        out, err = proc.communicate()
        code = None
    return code, out.decode(errors="replace"), err.decode(errors="replace")


def _inline(argv: list[str], cwd: Path, env: dict[str, str]) -> tuple[int | None, str, str, str]:
    before = Path.cwd()
    os.chdir(cwd)
    try:
        result = CliRunner().invoke(app, argv, env=env)
    finally:
        os.chdir(before)
    error = ""
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        error = f"{type(result.exception).__name__}: {result.exception}"
    return result.exit_code, result.stdout, result.stderr, error


def run_case(case: Case, root: Path, dask: str = "tcp://127.0.0.1:1") -> Outcome:
    """Make the case's folders and inputs under `root`, run it, and see what it wrote where."""
    inp, cwd, logs = root / "in", root / "a" / "b" / "cwd", root / "logs"
    for d in (inp, cwd, logs):
        d.mkdir(parents=True)
    if case.make is not None:
        case.make(inp, cwd)
    absent = [p for p in case.absent if not Path(p).exists()]
    before = _tree(root)
    env = {"SPACEARM_LOG_DIR": str(logs), "NO_COLOR": "1"}
    argv = _argv(case, inp, cwd, dask)
    started = time.perf_counter()
    error = ""
    if case.process:
        full_env = {k: v for k, v in os.environ.items() if k not in ("FORCE_COLOR", "COLUMNS")} | env
        code, out, err = _subprocess(argv, cwd, full_env, case.seconds)
    else:
        code, out, err, error = _inline(argv, cwd, env)
    seconds = time.perf_counter() - started
    allowed = cwd / "out"
    escaped = sorted(
        p for p in _tree(root) - before if not p.is_relative_to(allowed) and not p.is_relative_to(logs)
    )
    crash_logs = [["", *f.read_text().strip().splitlines()][-1] for f in sorted(logs.iterdir())]
    appeared = [p for p in absent if Path(p).exists()]
    return Outcome(code, out, err, seconds, escaped, appeared, crash_logs, error)


def problems_of(case: Case, outcome: Outcome) -> list[str]:
    """Every way `outcome` falls short of the rules in the module docstring."""
    problems = []
    text = outcome.stdout + outcome.stderr
    if outcome.code is None:
        problems.append(f"did not end within {case.seconds:g} s (killed)")
    elif outcome.code not in case.codes:
        problems.append(f"exit code {outcome.code}, expected {' or '.join(map(str, case.codes))}")
    if outcome.seconds > case.seconds:
        problems.append(f"took {outcome.seconds:.1f} s, more than the {case.seconds:g} s bound")
    if "Traceback" in text or outcome.error:
        problems.append(f"a traceback or an uncaught exception: {outcome.error}")
    if "\x1b" in text:
        problems.append("an escape character in the output")
    if outcome.code == 2 and case.codes == (2,):
        lines = [ln for ln in outcome.stderr.splitlines() if ln.strip() and not ln.startswith(KERNEL_NOTE)]
        if len(lines) != case.errors:
            problems.append(f"{len(lines)} lines on stderr, expected {case.errors} error line(s)")
        elif not all(line.lower().startswith("error") for line in lines):
            problems.append(f"a stderr line is not an error line: {lines}")
        elif case.says and not any(case.says in line for line in lines):
            problems.append(f"the error line does not say {case.says!r}")
        if outcome.stdout.strip() and case.argv[0] != "batch":
            problems.append("output on stdout besides the error")
    elif case.says and case.says not in text and outcome.code in case.codes:
        problems.append(f"the output does not say {case.says!r}")
    if outcome.escaped:
        problems.append(f"wrote outside cwd/out: {[str(p) for p in outcome.escaped[:5]]}")
    if outcome.appeared:
        problems.append(f"created {outcome.appeared}")
    if outcome.crash_logs:
        problems.append(f"crash logs written: {outcome.crash_logs}")
    return problems


@pytest.fixture(scope="module")
def background(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[dict[str, Future[Outcome]]]:
    """The selected subprocess cases, started at once two at a time, with a server that accepts
    connections and never answers (for `--address`); every kernel compiled (or loaded) first."""
    from spacearm_cli.core.warmup import warm_up

    warm_up()
    selected = set()
    for item in request.session.items:
        case = getattr(getattr(item, "callspec", None), "params", {}).get("case")
        if isinstance(case, Case):
            selected.add(case.key)
    silent = socket.socket()
    silent.bind(("127.0.0.1", 0))
    silent.listen(64)
    address = f"tcp://127.0.0.1:{silent.getsockname()[1]}"
    pool = ThreadPoolExecutor(max_workers=2, thread_name_prefix="corpus")
    futures = {
        case.key: pool.submit(run_case, case, tmp_path_factory.mktemp(f"proc{k}"), address)
        for k, case in enumerate(c for c in CASES if c.process and c.key in selected)
    }
    try:
        yield futures
    finally:
        pool.shutdown(wait=True)
        silent.close()


@pytest.mark.parametrize("case", CORPUS)
def test_bad_input_is_one_line_exit_2_and_nothing_written_elsewhere(
    case: Case, tmp_path: Path, background: dict[str, Future[Outcome]]
) -> None:
    if case.process:
        outcome = background[case.key].result(timeout=case.seconds + 300)
    else:
        outcome = run_case(case, tmp_path)
    problems = problems_of(case, outcome)
    shown = "\n".join(
        f"{name}: " + "\n  ".join(stream.splitlines()[:6])
        for name, stream in (("stdout", outcome.stdout), ("stderr", outcome.stderr))
    )
    assert not problems, f"{case.key} {list(case.argv)}: " + "; ".join(problems) + "\n" + shown
