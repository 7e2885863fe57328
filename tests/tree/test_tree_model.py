"""Tree import (URDF and kind = "tree" files), the choice chain-or-tree, errors, free-flyer arithmetic."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import kinegen
from kinegen.errors import ModelError, ShapeError, UnknownQuantityError
from kinegen.kind import builtin_names, parse_robot
from kinegen.tree import TreeRobot
from trees import ROBOTS, urdf_text

LEG = """<robot name="{name}"><link name="body"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1"
 ixy="0" ixz="0" iyz="0"/></inertial></link>{legs}</robot>"""
ONE = """<joint name="j{i}" type="{type}"><parent link="body"/><child link="l{i}"/><origin xyz="{x} 0 0"/>
<axis xyz="0 1 0"/><limit lower="-1" upper="1"/></joint><link name="l{i}"><inertial><origin xyz="0 0 -0.1"/>
<mass value="0.5"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>"""


def legs(n: int, jtype: str = "revolute", name: str = "biped") -> str:
    return LEG.format(name=name, legs="".join(ONE.format(i=i, x=0.1 * i, type=jtype) for i in range(n)))


def test_builtins_are_trees_and_serial_builtins_stay_serial():
    assert {"solo12", "talos_legs"} <= set(builtin_names("tree"))
    assert not {"solo12", "talos_legs"} & set(builtin_names("serial"))
    for name in ("solo12", "talos_legs"):
        robot = kinegen.robot(name)
        assert isinstance(robot, TreeRobot) and robot.floating and robot.n_joints == 12
        assert any("depth first" in n for n in robot.notes)
    assert kinegen.robot("talos_legs").tip_names == ["left_sole_link", "right_sole_link"]
    assert "locked" in urdf_text("talos_legs")[:2000]


def test_urdf_importer_chooses_chain_or_tree():
    assert isinstance(kinegen.robot(legs(2)), TreeRobot)  # two branches: a tree
    one = kinegen.robot(legs(1))
    assert one.kind == "serial" and one.dof == 1  # one chain, one leaf: serial as before
    assert kinegen.robot(legs(1), floating_base=True).nq == 8  # a free-flyer asked for: a tree
    with pytest.raises(ModelError, match="several leaves"):  # a chain with several leaves still wants tip=
        kinegen.robot(ROBOTS / "ur5.urdf")
    ur5 = kinegen.robot(ROBOTS / "ur5.urdf", floating_base=True)
    assert ur5.n_joints == 6 and ur5.parents == (0, 1, 2, 3, 4, 5)
    assert isinstance(kinegen.robot(ROBOTS / "solo12.urdf", tip=None, base=None), TreeRobot)
    chain = kinegen.robot(ROBOTS / "solo12.urdf", tip="FL_FOOT")
    assert chain.kind == "serial" and chain.dof == 3


@pytest.mark.parametrize("options, field", [
    ({"floating_base": "yes"}, "floating_base"),
    ({"floating_base": True, "tip": "l0"}, "floating_base"),
    ({"frames": "l0"}, "frames"),
    ({"frames": ["nowhere"]}, "frames"),
    ({"frames": [""]}, "frames"),
])
def test_bad_options_are_model_errors_naming_the_field(options, field):
    with pytest.raises(ModelError) as info:
        kinegen.robot(legs(2), **options)
    assert info.value.field == field


def test_bad_tree_urdfs_are_model_errors():
    with pytest.raises(ModelError, match="floating joint"):
        kinegen.robot(legs(2).replace('name="j1" type="revolute"', 'name="j1" type="floating"'))
    with pytest.raises(ModelError, match="no movable joint"):
        kinegen.robot(legs(2, "fixed"), floating_base=True)
    with pytest.raises(ModelError, match="mimic"):
        kinegen.robot(legs(2).replace("</joint>", '<mimic joint="j0"/></joint>', 1))
    with pytest.raises(ModelError, match="negative mass"):
        kinegen.robot(legs(2).replace('mass value="0.5"', 'mass value="-0.5"', 1))


def test_tree_robot_files(tmp_path):
    (tmp_path / "b.urdf").write_text(legs(2), encoding="utf-8")
    robot = parse_robot('kind = "tree"\nurdf = "b.urdf"\nbase = "floating"\nframes = ["body"]\nname = "two"',
                        folder=tmp_path)
    assert robot.name == "two" and robot.floating and robot.tip_names == ["body", "l0", "l1"]
    for text, field in (('kind = "tree"\nurdf = "b.urdf"\nbase = "flying"', "base"),
                        ('kind = "tree"\nurdf = "../b.urdf"', "urdf"),
                        ('kind = "tree"\nurdf = "b.urdf"\ntip = "l0"', "tip"),
                        ('kind = "tree"\nurdf = "b.urdf"\nname = "int"', "name")):
        with pytest.raises(ModelError) as info:
            parse_robot(text, folder=tmp_path)
        assert info.value.field == field, text


def test_integrate_and_difference_are_inverse_and_se3(solo, rng):
    q0 = kinegen.tree.random_configuration(solo, rng, 4)
    v = rng.normal(size=(4, solo.nv))
    q1 = kinegen.integrate(solo, q0, v, 0.3)
    assert np.allclose(np.linalg.norm(q1[:, 3:7], axis=1), 1)
    assert np.abs(kinegen.difference(solo, q0, q1) - 0.3 * v).max() < 1e-12
    assert np.abs(kinegen.difference("solo12", q0[0], q0[0])).max() == 0
    spin = np.zeros(solo.nv)
    spin[0], spin[5] = 1.0, np.pi / 2  # forward at 1 m/s while turning a quarter about z: a quarter circle
    q = kinegen.integrate(solo, kinegen.tree.neutral(solo), spin)
    assert np.allclose(q[:3], [2 / np.pi, 2 / np.pi, 0]) and np.allclose(q[3:7], [0, 0, np.sqrt(0.5), np.sqrt(0.5)])
    assert np.array_equal(kinegen.integrate("puma560", np.zeros(6), np.ones(6), 0.5), np.full(6, 0.5))
    with pytest.raises(ShapeError):
        kinegen.integrate(solo, np.zeros(18), np.zeros(18))


def test_serial_only_features_say_so(solo, capsys):
    from kinegen.cli import main
    with pytest.raises(ModelError, match="takes a serial robot"):
        kinegen.ik.analytic(solo, np.eye(4))
    with pytest.raises(UnknownQuantityError, match="no quantity 'analytic_ik'"):
        kinegen.count(solo, "analytic_ik")
    assert main(["export", "solo12"]) == 2 and "takes serial robots" in capsys.readouterr().err
    assert main(["excite", "solo12", "--out", "unused.csv"]) == 2 and "takes serial robots" in capsys.readouterr().err


def test_cli_show_ops_and_demo(capsys, tmp_path):
    from kinegen.cli import main
    assert main(["show", "solo12"]) == 0
    out = capsys.readouterr().out
    assert "nq: 19   nv: 18" in out and "FL_FOOT (body 3)" in out
    assert main(["demo", "solo12", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "solo12_mass_matrix" in out and "FL_FOOT" in out and "-9.81" in out


def test_a_tree_written_joint_by_joint_is_the_urdf_tree():
    """kind = "tree" with a parent per joint: the same model (bodies, placements, tips) as the URDF."""
    here = Path(__file__).parent
    written = kinegen.robot(here / "biped.toml")
    urdf = kinegen.robot(here / "biped.urdf", floating_base=True)
    assert written.parents == urdf.parents == (0, 1, 0) and written.tip_names == urdf.tip_names == ["foot_l", "foot_r"]
    assert [j.type for j in written.joints] == ["R", "P", "R"]
    for a, b in zip(written.joints, urdf.joints):
        assert np.allclose(np.array(a.placement, dtype=float), np.array(b.placement, dtype=float), atol=1e-15)
        assert np.allclose(np.array(a.body.inertia, dtype=float), np.array(b.body.inertia, dtype=float), atol=1e-15)
        assert np.allclose(np.array(a.body.com, dtype=float), np.array(b.body.com, dtype=float), atol=1e-15)
    for a, b in zip(written.tips, urdf.tips):
        assert a.body == b.body and np.allclose(np.array(a.placement, dtype=float), np.array(b.placement, dtype=float))
    text = (here / "biped.toml").read_text()
    for bad, field in ((text.replace('parent = "hip_l"', 'parent = "nope"'), "parent"),
                       (text.replace('type = "P"', 'type = "X"'), "type"),
                       (text.replace('name = "hip_r"', 'name = "hip_l"'), "name"),
                       (text.replace("mass = 0.5", "mass = -0.5"), "mass"),
                       (text.replace('axis = [0, 0, 1]', 'axis = [0, 0, 0]'), "axis"),
                       (text.replace('joint = "knee_l"', 'joint = "ankle"'), "frames.joint"),
                       (text + '\n[parameters]\nl = 1\n', "parameters")):
        with pytest.raises(ModelError) as info:
            parse_robot(bad)
        assert info.value.field == field, (field, str(info.value))
