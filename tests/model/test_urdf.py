"""URDF import: the built-in UR5 and Panda against an independent URDF reference (and Pinocchio
when installed), the robot-file ``urdf`` convention, export round trips and bad input."""
import textwrap
import xml.etree.ElementTree as ET
from importlib.resources import files

import numpy as np
import pytest

import kinegen
from kinegen.errors import ModelError
from kinegen.kind import parse_robot
from kinegen.model import numeric_chain
from kinegen.model.export import to_urdf
from kinegen.model.urdf import load_urdf
from kinegen import reference
from kinegen.reference import dynamics as ref_dyn
from kinegen.reference.urdf import UrdfChain

from helpers import relative_error

CHAINS = {"ur5": ("base_link", "tool0"), "panda": ("panda_link0", "panda_hand_tcp")}


def urdf_text(name: str) -> str:
    return (files("kinegen.robots") / f"{name}.urdf").read_text(encoding="utf-8")


@pytest.fixture(scope="module", params=["ur5", "panda"])
def arm(request):
    name = request.param
    return name, kinegen.load(name), UrdfChain(urdf_text(name), *CHAINS[name])


def test_builtin_arms_are_imported_as_documented():
    ur5, panda = kinegen.robot("ur5"), kinegen.robot("panda")
    assert ur5.dof == 6 and panda.dof == 7 and ur5.convention == panda.convention == "paul-schaffa"
    assert [j.name for j in panda.joints] == [f"panda_joint{i}" for i in range(1, 8)]
    assert any("shoulder_lift_joint rpy[1]: 1.57079632679 -> pi/2" in n for n in ur5.notes)
    assert any("panda_finger_joint1" in n and "off the chain" in n for n in panda.notes)
    assert float(panda.joints[6].inertia.mass) == pytest.approx(0.735522 + 0.73)  # the hand is merged into link 7
    assert panda.joints[1].placement.rotation == (1, 0, 0, 0, 0, 1, 0, -1, 0)  # exact: zeros fold away
    assert kinegen.count("panda", "fk").mul < 150


def test_kernels_match_the_urdf_reference(arm, rng):
    name, k, ref = arm
    for _ in range(5):
        q, qd, qdd = rng.uniform(-2.5, 2.5, (3, k.dof))
        assert relative_error(k.fk(q), ref.fk(q)) < 1e-9
        assert relative_error(k.jacobian(q), ref.jacobian(q)) < 1e-9
        assert relative_error(k.rnea(q, qd, qdd), ref.rnea(q, qd, qdd)) < 1e-9
        assert relative_error(k.mass_matrix(q), ref.mass_matrix(q)) < 1e-9


def test_without_snapping_the_kernels_are_those_of_the_literal_file(rng):
    robot = load_urdf(urdf_text("ur5"), *CHAINS["ur5"], snap_tol=0)
    assert not any("snapped" in n for n in robot.notes)
    from kinegen.pipeline import derive
    (fk,) = derive(robot, "fk", numeric=True).inlined()
    ref = UrdfChain(urdf_text("ur5"), *CHAINS["ur5"])
    q = rng.uniform(-2, 2, 6)
    got = np.array(fk.xreplace(dict(zip(robot.q, q))).evalf().tolist(), dtype=float).reshape(4, 4)
    assert np.abs(got - ref.fk(q)).max() < 1e-13


def _pinocchio_model(pin, name):
    root = ET.fromstring(urdf_text(name))  # Pinocchio keeps the fingers; kinegen's chain leaves them out
    for el in list(root):
        if "finger" in el.get("name", ""):
            root.remove(el)
    model = pin.buildModelFromXML(ET.tostring(root, encoding="unicode"))
    return model, model.createData()


def test_against_pinocchio_on_the_same_urdf(arm, rng):
    """Pinocchio reads the literal file: it equals the URDF reference to rounding, and kinegen's
    kernels (angles snapped to k·π/2, 5e-12 off for the UR5's 1.57079632679) to 1e-9."""
    pin = pytest.importorskip("pinocchio")
    name, k, ref = arm
    model, data = _pinocchio_model(pin, name)
    fid = model.getFrameId(CHAINS[name][1])
    for _ in range(3):
        q, qd, qdd = rng.uniform(-2, 2, (3, model.nq))
        pin.framesForwardKinematics(model, data, q)
        J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
        M = pin.crba(model, data, q)
        theirs = {"fk": data.oMf[fid].homogeneous, "jacobian": J,
                  "rnea": pin.rnea(model, data, q, qd, qdd), "mass_matrix": np.triu(M) + np.triu(M, 1).T}
        ours = {"fk": k.fk(q), "jacobian": k.jacobian(q), "rnea": k.rnea(q, qd, qdd), "mass_matrix": k.mass_matrix(q)}
        oracle = {"fk": ref.fk(q), "jacobian": ref.jacobian(q), "rnea": ref.rnea(q, qd, qdd),
                  "mass_matrix": ref.mass_matrix(q)}
        for key in theirs:
            assert relative_error(ours[key], theirs[key]) < 1e-9, key
            assert relative_error(oracle[key], theirs[key]) < (1e-10 if key == "jacobian" else 1e-12), key


GENERAL_TOML = textwrap.dedent("""
    name = "skew3"
    convention = "urdf"
    [[joints]]
    type = "R"
    xyz = [0, 0, 0.3]
    axis = [0, 1, 0]
    mass = 2.0
    com = [0.1, 0, 0.05]
    inertia = [0.02, 0.025, 0.01, 0.001, 0, 0]
    [[joints]]
    type = "R"
    xyz = [0.4, 0, 0]
    rpy = ["pi/2", 0, 0.3]
    axis = [1, 0, 0]
    mass = 1.5
    com = [0.2, 0.01, 0]
    inertia = [0.01, 0.02, 0.02, 0, 0.002, 0]
    [[joints]]
    type = "P"
    xyz = [0.3, 0.1, 0]
    axis = [0, 0, -1]
    mass = 0.5
    com = [0, 0, 0.1]
    inertia = [0.001, 0.001, 0.0005, 0, 0, 0]
    [tool]
    xyz = [0, 0, 0.05]
""")
GENERAL_URDF = textwrap.dedent("""
    <robot name="skew3">
      <link name="b"/>
      <joint name="j1" type="continuous"><parent link="b"/><child link="l1"/>
        <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/></joint>
      <link name="l1"><inertial><origin xyz="0.1 0 0.05"/><mass value="2.0"/>
        <inertia ixx="0.02" iyy="0.025" izz="0.01" ixy="0.001" ixz="0" iyz="0"/></inertial></link>
      <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/>
        <origin xyz="0.4 0 0" rpy="1.5707963267948966 0 0.3"/><axis xyz="1 0 0"/></joint>
      <link name="l2"><inertial><origin xyz="0.2 0.01 0"/><mass value="1.5"/>
        <inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0.002" iyz="0"/></inertial></link>
      <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/>
        <origin xyz="0.3 0.1 0"/><axis xyz="0 0 -1"/><limit lower="-1" upper="1"/></joint>
      <link name="l3"><inertial><origin xyz="0 0 0.1"/><mass value="0.5"/>
        <inertia ixx="0.001" iyy="0.001" izz="0.0005" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <joint name="t" type="fixed"><parent link="l3"/><child link="tool"/><origin xyz="0 0 0.05"/></joint>
      <link name="tool"/>
    </robot>
""")


def test_robot_file_urdf_convention_is_the_urdf_semantics(rng):
    robot = parse_robot(GENERAL_TOML)
    k = kinegen.load(robot, backend="numpy")
    ref = UrdfChain(GENERAL_URDF, "b", "tool")
    for _ in range(4):
        q, qd, qdd = rng.uniform(-1.5, 1.5, (3, 3))
        assert relative_error(k.fk(q), ref.fk(q)) < 1e-12
        assert relative_error(k.jacobian(q), ref.jacobian(q)) < 1e-9
        assert relative_error(k.rnea(q, qd, qdd), ref.rnea(q, qd, qdd)) < 1e-12
    imported = kinegen.robot(GENERAL_URDF, tip="tool")
    for a, b in zip(imported.joints, robot.joints):
        assert np.allclose(np.array(a.placement.matrix().evalf().tolist(), dtype=float),
                           np.array(b.placement.matrix().evalf().tolist(), dtype=float), atol=1e-15)


# built-in robots whose published inertial data is not that of rigid bodies (read with
# inertia_check = "psd" by the loader): their exports re-import only with the same opt-out
NOT_RIGID = {"puma560", "planar2r"}


@pytest.mark.parametrize("name", ["puma560", "puma560_report", "handbook6r", "planar2r"])
def test_export_round_trip_through_the_urdf_reference(name, rng):
    robot = kinegen.robot(name)
    text = to_urdf(robot)
    chain = numeric_chain(robot)
    ref = UrdfChain(text, "base_link", "tool")
    for _ in range(3):
        q, qd, qdd = rng.uniform(-2, 2, (3, robot.dof))
        assert relative_error(ref.fk(q), reference.fk(chain, q)) < 1e-12
        assert relative_error(ref.rnea(q, qd, qdd, chain.gravity),
                              ref_dyn.rnea(chain, chain.masses, chain.inertias, q, qd, qdd, chain.gravity)) < 1e-12
    check = "psd" if name in NOT_RIGID else "physical"
    back = kinegen.robot(text, tip="tool", inertia_check=check)
    assert back.dof == robot.dof and len(back.notes) >= 1
    if name in NOT_RIGID:
        with pytest.raises(ModelError, match="triangle inequality"):
            kinegen.robot(text, tip="tool")


def test_exported_puma_imports_to_the_same_kernels(rng):
    used = ["fk", "jacobian", "mass_matrix", "rnea"]
    k0 = kinegen.load("puma560", backend="numpy", kernels=used)
    k1 = kinegen.load(kinegen.robot(to_urdf(kinegen.robot("puma560")), tip="tool", name="puma560_urdf",
                                    inertia_check="psd"), backend="numpy", kernels=used)
    q, qd, qdd = rng.uniform(-2, 2, (3, 6))
    for f in ("fk", "jacobian", "mass_matrix"):
        assert relative_error(getattr(k1, f)(q), getattr(k0, f)(q)) < 1e-12
    assert relative_error(k1.rnea(q, qd, qdd), k0.rnea(q, qd, qdd)) < 1e-12
    assert kinegen.count(k1.robot, "fk").mul <= kinegen.count("puma560", "fk").mul + 12


MINI = """<robot name="mini">
  <link name="a"/>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="{axis}"/>
    <limit lower="-1" upper="1"/>{extra}</joint>
  <link name="b">{inertial}</link>
</robot>"""
INERTIAL = '<inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>'


def mini(axis="0 0 1", extra="", inertial=INERTIAL):
    return MINI.format(axis=axis, extra=extra, inertial=inertial)


@pytest.mark.parametrize("text, words", [
    ("<robot><link name='a'>", "malformed XML"),
    ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaa"><!ENTITY b "&a;&a;&a;">]><robot name="x">&b;</robot>',
     "document type declarations are not accepted"),
    ('<!DOCTYPE r SYSTEM "file:///etc/passwd"><robot/>', "document type declarations"),
    ("<robots/>", "not <robot>"),
    (mini(axis="0 0 0"), "<axis> at line 3: zero joint axis"),
    (mini(axis="0 0 x"), "not numeric"),
    (mini(axis="0 0 nan"), "not finite"),
    (mini(extra='<mimic joint="k"/>'), "mimic joints are not supported"),
    (mini(inertial=""), "<link name='b'> at line 5: a link moved by a joint has no <inertial>"),
    (mini(inertial='<inertial><mass value="-1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>'),
     "negative mass"),
    (mini(inertial='<inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="-3" ixy="0" ixz="0" iyz="0"/></inertial>'),
     "not positive semi-definite"),
    (mini().replace('<child link="b"/>', '<child link="c"/>'), "child link 'c' is not defined"),
    (mini().replace('type="revolute"', 'type="floating"'), "floating joint on the chain"),
    (mini().replace('type="revolute"', 'type="screw"'), "unknown joint type"),
    (mini().replace("</robot>", '<joint name="k" type="fixed"><parent link="a"/><child link="b"/></joint></robot>'),
     "already the child of joint"),
])
def test_bad_urdf_is_a_model_error_with_element_and_line(text, words):
    with pytest.raises(ModelError, match=None) as info:
        load_urdf(text)
    assert words in str(info.value), str(info.value)


def test_chain_choice_errors():
    two_leaves = mini().replace("</robot>", '<joint name="k" type="fixed"><parent link="a"/><child link="c"/></joint>'
                                            '<link name="c"/></robot>')
    with pytest.raises(ModelError, match="several leaves"):
        load_urdf(two_leaves)
    assert load_urdf(two_leaves, tip="b").dof == 1
    with pytest.raises(ModelError, match="'c' is not below link 'b'"):
        load_urdf(two_leaves, base="b", tip="c")
    with pytest.raises(ModelError, match="no link named 'zz'"):
        load_urdf(two_leaves, tip="zz")
    with pytest.raises(ModelError, match="no movable joint"):
        load_urdf(two_leaves, tip="c")
    assert load_urdf(mini(inertial=""), missing_inertial="zero").joints[0].inertia.mass == 0
    cycle = ('<robot name="c"><link name="r"/><link name="a"/><link name="b"/>'
             '<joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>'
             '<joint name="j2" type="fixed"><parent link="b"/><child link="a"/></joint></robot>')
    with pytest.raises(ModelError, match="cycle"):
        load_urdf(cycle, base="r", tip="a")


def test_urdf_files_by_path_and_cli_export(tmp_path, capsys):
    from kinegen.cli import main
    path = tmp_path / "arm.urdf"
    path.write_text(urdf_text("ur5"))
    robot = kinegen.robot(path, tip="tool0")
    assert robot.dof == 6 and str(path) in robot.source
    assert main(["show", str(path), "--tip", "tool0"]) == 0
    assert "shoulder_pan_joint" in capsys.readouterr().out
    assert main(["export", "puma560", "--out", str(tmp_path / "puma.urdf")]) == 0
    assert kinegen.robot(tmp_path / "puma.urdf", tip="tool", inertia_check="psd").dof == 6
    assert main(["show", "puma560", "--tip", "x"]) == 2
    assert "apply to .urdf files only" in capsys.readouterr().err


def test_vendored_urdfs_are_example_robot_data_s():
    """tools/vendor_urdf.py --check: the built-in files are the package's, meshes removed."""
    import importlib.metadata
    import subprocess
    import sys
    from pathlib import Path
    try:
        importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data not installed (pip install '.[urdf]')")
    tool = Path(__file__).resolve().parents[2] / "tools" / "vendor_urdf.py"
    proc = subprocess.run([sys.executable, str(tool), "--check"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_locked_gripper_joints_are_merged():
    free = kinegen.robot("panda")
    locked = load_urdf(urdf_text("panda"), *CHAINS["panda"], lock={"panda_finger_joint1": 0.02,
                                                                   "panda_finger_joint2": 0.02})
    fingers = 2 * 0.015  # the two finger links of the file
    assert float(locked.joints[6].inertia.mass) == pytest.approx(float(free.joints[6].inertia.mass) + fingers)
    assert sum("locked at 0.02" in n for n in locked.notes) == 2
    with pytest.raises(ModelError, match="cannot lock joint 'panda_joint3'"):
        load_urdf(urdf_text("panda"), *CHAINS["panda"], lock={"panda_joint3": 0.0})
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromXML(urdf_text("panda"))
    q_lock = pin.neutral(model)
    q_lock[7:9] = 0.02
    reduced = pin.buildReducedModel(model, [model.getJointId("panda_finger_joint1"),
                                            model.getJointId("panda_finger_joint2")], q_lock)
    data = reduced.createData()
    from kinegen.pipeline import derive
    (rnea,) = derive(locked, "rnea", numeric=True).inlined()
    q, qd, qdd = np.linspace(0.1, 0.7, 7), np.full(7, 0.3), np.full(7, -0.2)
    from kinegen.model.types import joint_symbols
    values = {**dict(zip(locked.q, q)), **dict(zip(joint_symbols("qd", 7), qd)), **dict(zip(joint_symbols("qdd", 7), qdd))}
    ours = np.array(rnea.xreplace(values).evalf().tolist(), dtype=float).ravel()
    assert relative_error(ours, pin.rnea(reduced, data, q, qd, qdd)) < 1e-9


def _branchy_urdf() -> str:
    """world -(fixed)-> base; the chain base -> a1 -> a2 (snapped rpy on a_j1); a second arm b_j1, b_j2
    and a camera on the base; a joint up_j above the base; fingers f_j1, f_j2 below a2; a joint wcf_j
    below the left-out joint wc_j on a1."""
    body = '<inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>'
    links = ["world", "base", "a1", "a2", "b1", "b2", "cam", "up", "f1", "f2", "wc", "wcf"]

    def joint(name, jtype, parent, child, rpy="0 0 0"):
        limit = '<limit lower="-1" upper="1" effort="1" velocity="1"/>' if jtype != "fixed" else ""
        return (f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>'
                f'<origin xyz="0 0 0.1" rpy="{rpy}"/><axis xyz="0 0 1"/>{limit}</joint>')
    joints = [joint("fix_world", "fixed", "world", "base", "1.57079632679 0 0"),
              joint("up_j", "revolute", "world", "up", "0 1.57079632679 0"),
              joint("a_j1", "revolute", "base", "a1", "1.57079632679 0 0"), joint("a_j2", "revolute", "a1", "a2"),
              joint("b_j1", "revolute", "base", "b1", "0 1.57079632679 0"),
              joint("b_j2", "revolute", "b1", "b2", "0 0 1.57079632679"),
              joint("cam_j", "fixed", "base", "cam", "0 0 3.14159265359"),
              joint("f_j1", "prismatic", "a2", "f1", "0 0 1.57079632679"), joint("f_j2", "revolute", "f1", "f2"),
              joint("wc_j", "revolute", "a1", "wc"), joint("wcf_j", "prismatic", "wc", "wcf")]
    return ('<robot name="branchy">' + "".join(f'<link name="{n}">{body}</link>' for n in links)
            + "".join(joints) + "</robot>")


def test_notes_concern_the_imported_chain_only():
    robot = load_urdf(_branchy_urdf(), "base", "a2")
    notes = "\n".join(robot.notes)
    assert "a_j1 rpy[0]: 1.57079632679 -> pi/2" in notes  # a snapped angle of the chain
    assert "'f_j1' (prismatic) is off the chain" in notes and "'wc_j' (revolute) is off the chain" in notes
    for other in ("b_j1", "b_j2", "cam_j", "up_j", "fix_world", "f_j2", "wcf_j"):  # other branches, or below
        assert other not in notes, other                                       # a joint already listed
    assert sum("snapped" in n for n in robot.notes) == 1
    locked = load_urdf(_branchy_urdf(), "base", "a2", lock={"f_j1": 0.01, "f_j2": 0.2})
    assert [n for n in locked.notes if "locked" in n] == ["joint 'f_j1' locked at 0.01: link 'f1' merged",
                                                           "joint 'f_j2' locked at 0.2: link 'f2' merged"]
    assert "f_j1 rpy[2]: 1.57079632679 -> pi/2" in "\n".join(locked.notes)  # now read: it is merged
    assert float(locked.joints[1].inertia.mass) == 3  # a2 with f1 and f2


@pytest.mark.parametrize("joint, why", [
    ("a_j1", "it is a joint of the chain base -> a2"),
    ("up_j", "it is not in a subtree hanging from the chain base -> a2"),
    ("b_j2", "it is in a subtree hanging from link 'base', which is fixed to the base"),
    ("b_j1", "it is in a subtree hanging from link 'base', which is fixed to the base"),
    ("wcf_j", "it hangs below joint 'wc_j', which is left out"),
    ("cam_j", "a fixed joint, not a movable one"),
    ("nope", "no joint of that name"),
])
def test_lock_refuses_joints_the_chain_does_not_carry(joint, why):
    with pytest.raises(ModelError) as info:
        load_urdf(_branchy_urdf(), "base", "a2", lock={joint: 0.1})
    err = info.value
    assert f"cannot lock joint '{joint}': {why}" in str(err)
    assert err.field == "lock" and err.value == joint and err.source == "<urdf string>"
    assert "hangs from a link it moves" in err.expected
    load_urdf(_branchy_urdf(), "base", "a2", lock={"wc_j": 0.0, "wcf_j": 0.1})  # with its parent locked too
