"""URDF arms in and out, checked against pinocchio and yourdfpy: the forward kinematics of every shipped
URDF arm and of every shipped scenario's exported URDF, the collision geometry read from `<collision>`
elements, the round trip export -> import, random chains with arbitrary joint axes, and bad input."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import trimesh
import yaml
import yourdfpy
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from spacearm_cli.cli import app
from spacearm_cli.core.types import Chain
from spacearm_cli.report.urdf import TIP_LINK, srdf_text, urdf_name, write_urdf
from spacearm_cli.scenario import load_scenario
from spacearm_cli.scenario.urdf import load_urdf_arm

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))
URDF_SCENARIOS = [p for p in SCENARIOS if "urdf" in yaml.safe_load(p.read_text())["arm"]]
SSRMS = ROOT / "scenarios" / "arms" / "ssrms.urdf"
runner = CliRunner()
FK_CONFIGURATIONS = 10_000


def random_configurations(chain: Chain, k: int, seed: int) -> np.ndarray:
    """(k, N) uniform within the joint limits (within ±π where a joint has none)."""
    lo = np.where(np.isfinite(chain.limits[:, 0]), chain.limits[:, 0], -np.pi)
    hi = np.where(np.isfinite(chain.limits[:, 1]), chain.limits[:, 1], np.pi)
    return np.random.default_rng(seed).uniform(lo, hi, (k, chain.n_joints))


def pinocchio_points(urdf: Path, chain: Chain, Q: np.ndarray, tip: str) -> np.ndarray:
    """pinocchio's joint origins (named as the chain's joints, as a URDF writes them) and tip frame
    origin: (K, N+1, 3) [m]."""
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    ids = [model.getJointId(urdf_name(name)) for name in chain.joint_names]
    frame = model.getFrameId(tip)
    out = np.empty((Q.shape[0], chain.n_joints + 1, 3))
    for k, q in enumerate(Q):
        parts = []
        for j in range(1, model.njoints):  # pinocchio's q: continuous joints as (cos, sin)
            value = q[ids.index(j)]
            parts += [np.cos(value), np.sin(value)] if model.joints[j].nq == 2 else [value]
        pin.framesForwardKinematics(model, data, np.array(parts))
        out[k, :-1] = [data.oMi[i].translation for i in ids]
        out[k, -1] = data.oMf[frame].translation
    return out


@pytest.mark.parametrize("path", URDF_SCENARIOS, ids=[p.stem for p in URDF_SCENARIOS])
def test_shipped_urdf_arms_have_pinocchios_kinematics(path: Path) -> None:
    spec = yaml.safe_load(path.read_text())["arm"]
    chain = load_scenario(path).to_problem().chain
    Q = random_configurations(chain, FK_CONFIGURATIONS, 0)
    ours = np.array([chain.joint_positions(q) for q in Q])
    theirs = pinocchio_points(path.parent / spec["urdf"], chain, Q, spec["tip_link"])
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-12)


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_every_exported_arm_loads_with_the_same_kinematics(path: Path, tmp_path: Path) -> None:
    """The exported URDF: pinocchio's FK equals spacearm's to 1e-12 m on 10^4 configurations, yourdfpy's
    on 100; the mass properties are there exactly when the base floats; the SRDF lists the pairs that
    spacearm does not check."""
    loaded = load_scenario(path)
    problem = loaded.to_problem()
    chain = problem.chain
    urdf, srdf = write_urdf(problem, tmp_path / "arm.urdf", loaded.scenario.name)
    Q = random_configurations(chain, FK_CONFIGURATIONS, 1)
    ours = np.array([chain.joint_positions(q) for q in Q])
    np.testing.assert_allclose(pinocchio_points(urdf, chain, Q, TIP_LINK), ours, rtol=0, atol=1e-12)
    robot = yourdfpy.URDF.load(str(urdf), load_meshes=False, load_collision_meshes=False)
    for q, points in zip(Q[:100], ours[:100], strict=True):
        robot.update_cfg(q)
        np.testing.assert_allclose(robot.get_transform(TIP_LINK, "base")[:3, 3], points[-1], atol=1e-12)
    model = pin.buildModelFromUrdf(str(urdf))
    masses = [model.inertias[model.getJointId(name)].mass for name in robot.actuated_joint_names]
    if problem.mass is None:
        assert masses == [0.0] * chain.n_joints
    else:
        np.testing.assert_allclose(masses, problem.mass.link_masses, rtol=1e-12)
        assert robot.link_map["base"].inertial.mass == pytest.approx(problem.mass.base_mass)
    assert len(robot.link_map["base"].collisions) >= len(problem.body)
    text = srdf.read_text()
    assert text == srdf_text(problem, loaded.scenario.name)
    unchecked = chain.n_joints * (chain.n_joints - 1) // 2 - problem.link_pairs.shape[0]
    assert text.count("<disable_collisions") == unchecked + len(problem.mounted_links)


@pytest.mark.parametrize("path", [p for p in SCENARIOS if p.stem in ("spacecraft_bus", "ssrms_berthing")])
def test_export_then_import_gives_the_same_arm(path: Path, tmp_path: Path) -> None:
    """A scenario's arm exported and read back: the same joint positions and the same capsules (each
    cylinder with its two end spheres reads back as one capsule), and the body on the base link."""
    problem = load_scenario(path).to_problem()
    urdf, srdf = write_urdf(problem, tmp_path / "arm.urdf", "round-trip")
    back = load_urdf_arm(urdf, "base", TIP_LINK, srdf=srdf)
    chain, again = problem.chain, back.chain
    np.testing.assert_array_equal(again.capsule_links, chain.capsule_links)
    np.testing.assert_allclose(again.link_radii, chain.link_radii, rtol=0, atol=1e-15)
    for q in random_configurations(chain, 50, 2):
        np.testing.assert_allclose(again.joint_positions(q), chain.joint_positions(q), atol=1e-12)
        theirs, ours = again.link_segments(q), chain.link_segments(q)
        same_way = np.abs(theirs - ours).max(axis=(1, 2))
        flipped = np.abs(theirs[:, ::-1] - ours).max(axis=(1, 2))
        assert np.all(np.minimum(same_way, flipped) < 1e-12)
    checked = {(int(i), int(j)) for i, j in problem.link_pairs}
    n = chain.n_joints
    assert set(back.disabled) == {(i, j) for i in range(n) for j in range(i + 1, n)} - checked
    assert back.mounted == ()  # the SRDF's base-link pairs are not used (its mounted links are the file's)
    assert back.base_capsules.shape[0] == len(problem.body)  # each body shape, a capsule


GEOMETRY_URDF = """<?xml version="1.0"?>
<robot name="kinds">
  <link name="base"/>
  <link name="l1">
    <collision>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.4"/></geometry>
    </collision>
  </link>
  <link name="l2">
    <collision>
      <origin xyz="0.1 0.2 0.3" rpy="0.3 0.2 0.1"/>
      <geometry><box size="0.1 0.6 0.2"/></geometry>
    </collision>
    <collision><origin xyz="0 0 0.5"/><geometry><sphere radius="0.07"/></geometry></collision>
  </link>
  <link name="mount"/>
  <link name="l3">
    <collision>
      <origin xyz="0 0 0.1" rpy="0 1.5707963 0"/>
      <geometry><mesh filename="part.stl" scale="2 1 1"/></geometry>
    </collision>
  </link>
  <link name="l4">
    <collision>
      <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.03" length="0.3"/></geometry>
    </collision>
  </link>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="continuous">
    <parent link="l1"/><child link="l2"/><origin xyz="0 0 0.4" rpy="0.5 0 0"/><axis xyz="0 1 0"/>
  </joint>
  <joint name="fixed" type="fixed">
    <parent link="l2"/><child link="mount"/><origin xyz="0.3 0 0" rpy="0 0 0.7"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="mount"/><child link="l3"/><origin xyz="0 0.2 0"/><axis xyz="-1 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="l3"/><child link="l4"/><origin xyz="0.4 0 0" rpy="0 0 -0.4"/><axis xyz="0 0 -1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="tipj" type="fixed">
    <parent link="l4"/><child link="tip"/><origin xyz="0.5 0 0" rpy="0.1 0.2 0.3"/>
  </joint>
</robot>
"""


def _geometry_arm(tmp_path: Path) -> Path:
    trimesh.creation.box(extents=[0.1, 0.2, 0.3]).export(tmp_path / "part.stl")
    path = tmp_path / "kinds.urdf"
    path.write_text(GEOMETRY_URDF)
    return path


def _inside(points: np.ndarray, a: np.ndarray, b: np.ndarray, r: float) -> bool:
    """Every point (K, 3) lies within r [m] of the segment a-b."""
    ab = b - a
    t = np.clip((points - a) @ ab / max(float(ab @ ab), 1e-300), 0.0, 1.0)
    return bool(np.all(np.linalg.norm(points - (a + t[:, None] * ab), axis=1) <= r + 1e-12))


def test_each_kind_of_collision_geometry_becomes_capsules(tmp_path: Path) -> None:
    """Cylinders and capsule elements exactly, spheres as zero-length capsules, boxes and meshes as
    capsules containing them; fixed joints fold; every axis (not only z) turns as pinocchio's does."""
    urdf = _geometry_arm(tmp_path)
    arm = load_urdf_arm(urdf, "base", "tip")
    chain = arm.chain
    assert chain.joint_names == ("j1", "j2", "j3", "j4")
    assert chain.link_names == ("l1", "l2", "l3", "l4")
    np.testing.assert_array_equal(chain.capsule_links, [0, 1, 1, 2, 3])
    assert np.isinf(chain.limits[1]).all() and chain.limits[0].tolist() == [-2.0, 2.0]
    notes = " ".join(arm.notes)
    assert "box 0.1 x 0.6 x 0.2 m as its bounding capsule" in notes and "mesh part.stl" in notes
    # pinocchio and yourdfpy know no <capsule>: they read a copy with a cylinder in its place.
    standard = tmp_path / "standard.urdf"
    standard.write_text(urdf.read_text().replace("<capsule ", "<cylinder "))
    Q = random_configurations(chain, 200, 3)
    np.testing.assert_allclose(
        np.array([chain.joint_positions(q) for q in Q]),
        pinocchio_points(standard, chain, Q, "tip"),
        atol=1e-12,
    )
    robot = yourdfpy.URDF.load(str(standard), load_meshes=False, load_collision_meshes=False)
    for q in Q[:20]:
        robot.update_cfg(q)
        seg = chain.link_segments(q)

        def placed(link: str, local: np.ndarray) -> np.ndarray:
            T = robot.get_transform(link, "base")
            return local @ T[:3, :3].T + T[:3, 3]

        # The cylinder: its axis from z = 0 to 0.4 in l1, radius 0.05.
        np.testing.assert_allclose(seg[0], placed("l1", np.array([[0, 0, 0.0], [0, 0, 0.4]])), atol=1e-12)
        # The box's 8 corners lie in its capsule; the sphere is a capsule of no length.
        corners = np.array([[x, y, z] for x in (-0.05, 0.05) for y in (-0.3, 0.3) for z in (-0.1, 0.1)])
        R = yourdfpy.urdf.tra.euler_matrix(0.3, 0.2, 0.1)[:3, :3]
        box = placed("l2", corners @ R.T + [0.1, 0.2, 0.3])
        assert _inside(box, seg[1, 0], seg[1, 1], float(chain.link_radii[1]))
        assert chain.link_radii[1] == pytest.approx(0.5 * np.hypot(0.1, 0.2))
        np.testing.assert_allclose(seg[2, 0], seg[2, 1], atol=1e-15)
        np.testing.assert_allclose(seg[2, 0], placed("l2", np.array([[0, 0, 0.5]]))[0], atol=1e-12)
        # The mesh's vertices (scaled, placed) lie in its capsule.
        v = trimesh.load(tmp_path / "part.stl").vertices * [2, 1, 1]
        Rm = yourdfpy.urdf.tra.euler_matrix(0, 1.5707963, 0)[:3, :3]
        assert _inside(placed("l3", v @ Rm.T + [0, 0, 0.1]), seg[3, 0], seg[3, 1], float(chain.link_radii[3]))
        # The capsule element: along its z, 0.3 long.
        ends = placed("l4", np.array([[0.2 - 0.15, 0, 0], [0.2 + 0.15, 0, 0]]))
        assert min(np.abs(seg[4] - ends).max(), np.abs(seg[4][::-1] - ends).max()) < 1e-9
    assert chain.link_radii[4] == pytest.approx(0.03)


finite = {"allow_nan": False, "allow_infinity": False}


@st.composite
def random_urdfs(draw: st.DrawFn) -> tuple[str, int]:
    """A random serial URDF: 1-6 revolute joints with random origins (xyz, rpy) and unit axes in any
    direction, some fixed joints between them, and a tip frame."""
    n = draw(st.integers(1, 6))
    links = ["<link name='base'/>"]
    joints = []
    parent = "base"
    value = st.floats(-1.0, 1.0, **finite)
    for k in range(n):
        xyz = " ".join(f"{draw(value):.17g}" for _ in range(3))
        rpy = " ".join(f"{3 * draw(value):.17g}" for _ in range(3))
        axis = np.array([draw(value) for _ in range(3)])
        if np.linalg.norm(axis) < 0.1:
            axis = np.array([0.0, 0.0, -1.0])
        if draw(st.booleans()):
            links.append(f"<link name='f{k}'/>")
            joints.append(
                f"<joint name='fix{k}' type='fixed'><parent link='{parent}'/><child link='f{k}'/>"
                f"<origin xyz='{xyz}' rpy='{rpy}'/></joint>"
            )
            parent = f"f{k}"
        links.append(
            f"<link name='l{k}'><collision><geometry><sphere radius='0.01'/></geometry></collision></link>"
        )
        joints.append(
            f"<joint name='j{k}' type='revolute'><parent link='{parent}'/><child link='l{k}'/>"
            f"<origin xyz='{xyz}' rpy='{rpy}'/><axis xyz='{' '.join(f'{a:.17g}' for a in axis)}'/>"
            "<limit lower='-3' upper='3' effort='1' velocity='1'/></joint>"
        )
        parent = f"l{k}"
    links.append("<link name='tip'/>")
    joints.append(
        f"<joint name='tipj' type='fixed'><parent link='{parent}'/><child link='tip'/>"
        "<origin xyz='0.1 0.2 0.3' rpy='0.3 -0.2 0.1'/></joint>"
    )
    return f"<?xml version='1.0'?><robot name='r'>{''.join(links)}{''.join(joints)}</robot>", n


@settings(max_examples=25, deadline=None)
@given(random_urdfs(), st.integers(0, 2**31 - 1))
def test_random_chains_with_any_axes_have_pinocchios_kinematics(drawn: tuple[str, int], seed: int) -> None:
    text, n = drawn
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "r.urdf"
        path.write_text(text)
        chain = load_urdf_arm(path, "base", "tip").chain
        assert chain.n_joints == n
        Q = random_configurations(chain, 50, seed)
        ours = np.array([chain.joint_positions(q) for q in Q])
        np.testing.assert_allclose(ours, pinocchio_points(path, chain, Q, "tip"), atol=1e-12)


SCENARIO = """schema_version: 1
name: bad-urdf
arm: {{urdf: {urdf}, base_link: {base}, tip_link: {tip}{extra}}}
start: {{joints: {start}}}
goal: {{position: [0.3, 0.3, 0.6], tolerance: 0.05}}
"""


@pytest.mark.parametrize(
    ("case", "urdf", "base", "tip", "extra", "start", "field", "fragment"),
    [
        ("missing-file", "nowhere.urdf", "base", "tip", "", "[0, 0, 0, 0]", "arm.urdf", "no such URDF file"),
        ("not-urdf", "broken.urdf", "base", "tip", "", "[0, 0, 0, 0]", "arm.urdf", "does not parse as URDF"),
        ("no-base", "kinds.urdf", "root", "tip", "", "[0, 0, 0, 0]", "arm.base_link", "has no link 'root'"),
        ("no-tip", "kinds.urdf", "base", "hand", "", "[0, 0, 0, 0]", "arm.tip_link", "has no link 'hand'"),
        ("prismatic", "slider.urdf", "base", "tip", "", "[0]", "arm.urdf", "joint 'slide' on the chain"),
        (
            "no-mesh",
            "nomesh.urdf",
            "base",
            "tip",
            "",
            "[0, 0, 0, 0]",
            "arm.urdf",
            "mesh file 'gone.stl' not found",
        ),
        (
            "unknown-joint",
            "kinds.urdf",
            "base",
            "tip",
            "",
            "{j1: 0, j2: 0, j3: 0, j9: 0}",
            "start.joints",
            "unknown joints j9; missing joints j4",
        ),
        (
            "radii",
            "kinds.urdf",
            "base",
            "tip",
            ", link_radius: [0.1, 0.1]",
            "[0, 0, 0, 0]",
            "arm.link_radius",
            "expected 4 radii",
        ),
        (
            "no-srdf",
            "kinds.urdf",
            "base",
            "tip",
            ", srdf: gone.srdf",
            "[0, 0, 0, 0]",
            "arm.srdf",
            "no such SRDF file",
        ),
        ("no-geometry", "bare.urdf", "base", "tip", "", "[0]", "arm.link_radius", "has collision geometry"),
    ],
    ids=lambda v: v if isinstance(v, str) and v.replace("-", "").isalpha() and len(v) < 16 else "",
)
def test_bad_urdf_input_is_one_line_exit_2(
    tmp_path: Path,
    case: str,
    urdf: str,
    base: str,
    tip: str,
    extra: str,
    start: str,
    field: str,
    fragment: str,
) -> None:
    _geometry_arm(tmp_path)
    (tmp_path / "broken.urdf").write_text("<robot name='x'><link name='base'>")
    (tmp_path / "nomesh.urdf").write_text(GEOMETRY_URDF.replace("part.stl", "gone.stl"))
    (tmp_path / "bare.urdf").write_text(
        "<robot name='b'><link name='base'/><link name='tip'/><joint name='j' type='continuous'>"
        "<parent link='base'/><child link='tip'/><axis xyz='0 0 1'/></joint></robot>"
    )
    (tmp_path / "slider.urdf").write_text(
        "<robot name='s'><link name='base'/><link name='tip'/><joint name='slide' type='prismatic'>"
        "<parent link='base'/><child link='tip'/><axis xyz='1 0 0'/>"
        "<limit lower='0' upper='1' effort='1' velocity='1'/></joint></robot>"
    )
    scenario = tmp_path / "s.yaml"
    scenario.write_text(SCENARIO.format(urdf=urdf, base=base, tip=tip, extra=extra, start=start))
    result = runner.invoke(app, ["validate", str(scenario)])
    # (the first command of a process may say how long loading the kernels took)
    lines = [ln for ln in result.stderr.splitlines() if ln.strip() and not ln.startswith("compiled kernels")]
    assert result.exit_code == 2, (case, result.output)
    assert len(lines) == 1 and "Traceback" not in result.output, lines
    assert f"{field}: " in lines[0] and fragment in lines[0], lines[0]


def test_a_urdf_arm_plans_through_plan_compare_and_export(tmp_path: Path) -> None:
    """The shipped fixed-base URDF scenario plans, verified, from `plan` and `compare`, and exports."""
    path = ROOT / "scenarios" / "ssrms_berthing.yaml"
    out = tmp_path / "plan"
    result = runner.invoke(app, ["plan", str(path), "--no-plots", "--out", str(out)])
    assert result.exit_code == 0, result.output
    doc = yaml.safe_load((out / "path.json").read_text())
    assert doc["success"] and doc["verification"]["passed"]
    result = runner.invoke(app, ["compare", str(path), "--seeds", "2", "--out", str(tmp_path / "cmp")])
    assert result.exit_code == 0, result.output
    result = runner.invoke(app, ["export-urdf", str(path), "--out", str(tmp_path / "arm.urdf")])
    assert result.exit_code == 0 and (tmp_path / "arm.srdf").is_file(), result.output
    result = runner.invoke(app, ["export-urdf", str(path), "--out", str(tmp_path / "arm.txt")])
    assert result.exit_code == 2 and "ending in .urdf" in result.stderr


def test_links_joined_through_a_zero_length_link_are_checked_when_their_capsules_are_offset() -> None:
    """Joints 2 and 3 share an origin (a wrist); links 1 and 3's capsules, offset from the joints,
    overlap at q = 0. The zero-length rule (such links share a point) holds only for joint-to-joint
    capsules, so here the pair is checked and the overlap found."""
    from spacearm_cli.core.collision import configuration_contact
    from spacearm_cli.core.joints import rot_x, transform
    from spacearm_cli.core.types import Problem

    origins = np.stack(
        [
            transform(np.eye(3), [0, 0, 0]),
            transform(rot_x(np.pi / 2), [1, 0, 0]),
            transform(rot_x(-np.pi / 2), [0, 0, 0]),
            transform(np.eye(3), [0, 0, 1]),
        ]
    )
    segments = np.array(
        [[[0.2, 0, 0], [1.5, 0, 0.3]], [[0, 0, 0], [0, 0, 0]], [[0.5, 0, 0.3], [0.5, 0, 1.0]]]
    )
    chain = Chain(origins, [0.05] * 3, np.tile([-np.inf, np.inf], (3, 1)), segments, np.array([0, 1, 2]))
    assert chain.link_lengths[1] == 0.0 and not chain.joint_to_joint
    problem = Problem(chain, np.zeros(3), np.array([5.0, 5, 5]), 0.01, np.zeros((0, 4)))
    assert problem.link_pairs.tolist() == [[0, 2]]
    contact = configuration_contact(problem, np.zeros(3))
    assert contact.what == "link" and contact.clearance < -0.05


SRDF = "<robot name='kinds'>{}</robot>"


@pytest.mark.parametrize(
    ("pairs", "disabled"),
    [
        ([("l1", "l2")], {(0, 1)}),
        ([("l1", "mount")], set()),  # mount has no geometry: l2's own capsules still meet l1's
        ([("base", "l3")], set()),  # pairs with the base link are not used
        ([("l2", "l4"), ("mount", "l4")], {(1, 3)}),
    ],
)
def test_srdf_pairs_disable_chain_links_only_when_every_shaped_pair_is_listed(
    tmp_path: Path, pairs: list[tuple[str, str]], disabled: set[tuple[int, int]]
) -> None:
    urdf = _geometry_arm(tmp_path)
    srdf = tmp_path / "kinds.srdf"
    srdf.write_text(SRDF.format("".join(f"<disable_collisions link1='{a}' link2='{b}'/>" for a, b in pairs)))
    arm = load_urdf_arm(urdf, "base", "tip", srdf=srdf)
    assert set(arm.disabled) == disabled
    assert arm.mounted == ()
    if any("base" in p for p in pairs):
        assert any("base link are not used" in note for note in arm.notes)


def test_export_keeps_names_distinct_from_its_own(tmp_path: Path) -> None:
    """A chain whose last link is named tool0, as the exporter's end-effector link: the URDF still has
    distinct names and loads in pinocchio with the same FK."""
    text = GEOMETRY_URDF.replace('"l4"', '"tool0"')
    urdf = tmp_path / "clash.urdf"
    trimesh.creation.box(extents=[0.1, 0.2, 0.3]).export(tmp_path / "part.stl")
    urdf.write_text(text)
    from spacearm_cli.core.types import Problem

    chain = load_urdf_arm(urdf, "base", "tip").chain
    assert chain.link_names[-1] == "tool0"
    problem = Problem(chain, np.zeros(4), np.array([0.3, 0.3, 0.3]), 0.05, np.zeros((0, 4)))
    out, _ = write_urdf(problem, tmp_path / "out.urdf", "clash")
    Q = random_configurations(chain, 50, 4)
    np.testing.assert_allclose(
        pinocchio_points(out, chain, Q, TIP_LINK), np.array([chain.joint_positions(q) for q in Q]), atol=1e-12
    )


JOINT_URDF = """<robot name='j'><link name='base'/><link name='l1'>
  <collision><geometry><sphere radius='0.05'/></geometry></collision>
  <inertial><origin xyz='0.1 0.2 0.3' rpy='0.2 0.1 0'/><mass value='3'/>
    <inertia ixx='1' ixy='0.1' ixz='0' iyy='2' iyz='0.2' izz='3'/></inertial></link>
  <link name='l2'/><link name='tip'/>
  <joint name='j1' type='revolute'><parent link='base'/><child link='l1'/>
    <axis xyz='0 1 0'/>{limit}</joint>
  <joint name='j2' type='continuous'><parent link='l1'/><child link='l2'/>
    <origin xyz='0 0 0.5'/>{mimic}</joint>
  <joint name='t' type='fixed'><parent link='l2'/><child link='tip'/><origin xyz='0.2 0 0'/></joint>
</robot>"""


@pytest.mark.parametrize(
    ("limit", "mimic", "expected"),
    [
        ("<limit lower='-1' upper='1' effort='1' velocity='1'/>", "", [-1.0, 1.0]),
        ("<limit upper='1' effort='1' velocity='1'/>", "", [0.0, 1.0]),  # the URDF's default lower: 0
        ("", "", "has no <limit"),
        ("<limit lower='1' upper='1' effort='1' velocity='1'/>", "", "lower 1 >= upper 1"),
        ("<limit lower='-1' upper='1' effort='1' velocity='1'/>", "<mimic joint='j1'/>", "mimic joints"),
    ],
)
def test_joint_limits_take_the_urdf_defaults_and_mimic_joints_are_refused(
    tmp_path: Path, limit: str, mimic: str, expected: list[float] | str
) -> None:
    from spacearm_cli.scenario.urdf import UrdfError

    path = tmp_path / "j.urdf"
    path.write_text(JOINT_URDF.format(limit=limit, mimic=mimic))
    if isinstance(expected, str):
        with pytest.raises(UrdfError, match=expected):
            load_urdf_arm(path, "base", "tip")
        return
    assert load_urdf_arm(path, "base", "tip").chain.limits[0].tolist() == expected


def test_hand_written_link_masses_of_a_urdf_arm_are_in_its_link_frames(tmp_path: Path) -> None:
    """base.links written in the URDF's link frames (joint 1 turns about y, so its frame is turned in
    the chain) give the mass properties the URDF's own inertials give."""
    small = (
        "<inertial><mass value='1e-6'/><inertia ixx='1e-9' ixy='0' ixz='0' iyy='1e-9' iyz='0' izz='1e-9'/>"
    )
    text = JOINT_URDF.format(limit="<limit lower='-3' upper='3' effort='1' velocity='1'/>", mimic="")
    (tmp_path / "j.urdf").write_text(
        text.replace("<link name='l2'/>", f"<link name='l2'>{small}</inertial></link>")
    )
    arm = load_urdf_arm(tmp_path / "j.urdf", "base", "tip")
    R = yourdfpy.urdf.tra.euler_matrix(0.2, 0.1, 0)[:3, :3]
    inertia = R @ np.array([[1, 0.1, 0], [0.1, 2, 0.2], [0, 0.2, 3]]) @ R.T  # about the CoM, l1's axes
    body = f"{{mass: 3.0, com: [0.1, 0.2, 0.3], inertia: {inertia.tolist()}}}"
    tiny = "{mass: 1.0e-6, com: [0, 0, 0], inertia: [[1.0e-9, 0, 0], [0, 1.0e-9, 0], [0, 0, 1.0e-9]]}"
    scenario = tmp_path / "s.yaml"
    spacecraft = "{mass: 100.0, com: [0, 0, 0], inertia: [[10, 0, 0], [0, 10, 0], [0, 0, 10]]}"
    common = (
        "schema_version: 1\nname: m\narm: {urdf: j.urdf, base_link: base, tip_link: tip}\n"
        "start: {joints: [0, 0]}\ngoal: {position: [0.0, 0.0, 0.7], tolerance: 0.05}\n"
        f"base: {{type: free_floating, spacecraft: {spacecraft}"
    )
    scenario.write_text(common + f", links: [{body}, {tiny}]}}\n")
    mass = load_scenario(scenario).to_problem().mass
    assert mass is not None and arm.link_coms is not None and arm.link_inertias is not None
    np.testing.assert_allclose(mass.link_coms[0], arm.link_coms[0], atol=1e-12)
    np.testing.assert_allclose(mass.link_inertias[0], arm.link_inertias[0], atol=1e-12)


def _mutate(old: str, new: str) -> Callable[[Path], None]:
    def write(folder: Path) -> None:
        assert old in GEOMETRY_URDF, old
        (folder / "kinds.urdf").write_text(GEOMETRY_URDF.replace(old, new, 1))

    return write


def _ascii_stl(corner: str) -> Callable[[Path], None]:
    """An ASCII STL (read in double precision) of one triangle with a corner at `corner`."""

    def write(folder: Path) -> None:
        facet = (
            f"facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex {corner}\nvertex 0 1 0\nendloop\nendfacet"
        )
        (folder / "part.stl").write_text(f"solid t\n{facet}\nendsolid t\n")

    return write


def _sparse_urdf(folder: Path) -> None:
    with open(folder / "kinds.urdf", "wb") as fh:
        fh.truncate(5 * 1024**3)  # 5 GB, no block on disk


def _sparse_mesh(folder: Path) -> None:
    with open(folder / "part.stl", "wb") as fh:
        fh.truncate(100 * 1024**2)  # 2 million triangles' worth of binary STL, no block on disk


def _symlink_loop(folder: Path) -> None:
    (folder / "kinds.urdf").symlink_to(folder / "kinds.urdf")


@pytest.mark.parametrize(
    ("case", "make", "fragment"),
    [
        ("axis-2", _mutate('<axis xyz="0 0 1"/>', '<axis xyz="0 1"/>'), "has 2 numbers, expected 3"),
        ("axis-4", _mutate('<axis xyz="0 0 1"/>', '<axis xyz="0 0 1 0"/>'), "has 4 numbers, expected 3"),
        ("axis-inf", _mutate('<axis xyz="0 0 1"/>', '<axis xyz="0 0 inf"/>'), "must be finite"),
        ("axis-huge", _mutate('<axis xyz="0 0 1"/>', '<axis xyz="0 0 1e300"/>'), "must be finite"),
        ("box-2", _mutate('size="0.1 0.6 0.2"', 'size="0.1 0.6"'), "has 2 numbers, expected 3"),
        ("box-neg", _mutate('size="0.1 0.6 0.2"', 'size="0.1 -0.6 0.2"'), "must be positive"),
        ("scale-2", _mutate('scale="2 1 1"', 'scale="2 1"'), "expected 1 or 3"),
        ("scale-huge", _mutate('scale="2 1 1"', 'scale="1e300 1 1"'), "must be finite"),
        ("rpy-nan", _mutate('rpy="0.5 0 0"', 'rpy="nan 0 0"'), "must be finite"),
        ("origin-huge", _mutate('<origin xyz="0 0 0.4"', '<origin xyz="0 0 1e300"'), "must be finite"),
        (
            "mass-inf",
            _mutate('<link name="tip"/>', '<link name="tip"><inertial><mass value="inf"/></inertial></link>'),
            "must be finite",
        ),
        ("radius-text", _mutate('radius="0.05"', 'radius="wide"'), "is not a list of numbers"),
        ("encoding", _mutate('<?xml version="1.0"?>', '<?xml version="1.0" encoding="klingon"?>'), "parse"),
        ("dup-link", _mutate('<link name="mount"/>', '<link name="mount"/><link name="l1"/>'), "two links"),
        (
            "dup-joint",
            _mutate('<joint name="j2" type="continuous">', '<joint name="j1" type="continuous">'),
            "two joints are named 'j1'",
        ),
        (
            "self-parent",
            _mutate('<parent link="l1"/><child link="l2"/>', '<parent link="l2"/><child link="l2"/>'),
            "its own parent",
        ),
        (
            "two-parents",
            _mutate('<parent link="l2"/><child link="mount"/>', '<parent link="l2"/><child link="l3"/>'),
            "has two parents",
        ),
        (
            "cycle",
            _mutate('<parent link="base"/><child link="l1"/>', '<parent link="l4"/><child link="l1"/>'),
            "form a cycle",
        ),
        ("unknown-link", _mutate('<child link="tip"/>', '<child link="hand"/>'), "which is not a link"),
        ("mesh-huge", _ascii_stl("1e300 0 0"), "not finite or beyond"),
        ("mesh-nan", _ascii_stl("nan 0 0"), "not finite or beyond"),
        ("mesh-100mb", _sparse_mesh, "more than the 67108864 it may have"),
        ("sparse-5gb", _sparse_urdf, "more than the 16777216 it may have"),
        ("symlink-loop", _symlink_loop, "symbolic links"),
    ],
    ids=lambda v: v if isinstance(v, str) and len(v) < 16 else "",
)
def test_hostile_urdfs_are_one_line_exit_2(
    case: str, make: Callable[[Path], None], fragment: str, tmp_path: Path
) -> None:
    _geometry_arm(tmp_path)
    (tmp_path / "kinds.urdf").unlink()
    if case.startswith("mesh"):  # the URDF as it is, its mesh made by `make`
        (tmp_path / "kinds.urdf").write_text(GEOMETRY_URDF)
    make(tmp_path)
    scenario = tmp_path / "s.yaml"
    scenario.write_text(
        SCENARIO.format(urdf="kinds.urdf", base="base", tip="tip", extra="", start="[0, 0, 0, 0]")
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning may reach the user either
        result = runner.invoke(app, ["validate", str(scenario)])
    lines = [ln for ln in result.stderr.splitlines() if ln.strip() and not ln.startswith("compiled kernels")]
    assert result.exit_code == 2, (case, result.output)
    assert len(lines) == 1 and "Traceback" not in result.output, lines
    assert "arm.urdf: " in lines[0] and fragment in lines[0], lines[0]


def test_a_urdf_that_is_a_device_says_what_it_is(tmp_path: Path) -> None:
    scenario = tmp_path / "s.yaml"
    scenario.write_text(SCENARIO.format(urdf="/dev/zero", base="base", tip="tip", extra="", start="[0]"))
    result = runner.invoke(app, ["validate", str(scenario)])
    assert result.exit_code == 2 and "not a regular file" in result.stderr, result.output
