"""Robot files in screw form (convention = "poe"): the same robot as DH and as POE gives the same
kinematics and dynamics; DH/URDF chains convert to POE exactly; bad screws are named ModelErrors."""
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import kinegen
from kinegen.errors import ModelError
from kinegen.kind import parse_robot
from kinegen.model.numeric import numeric_chain
from kinegen.model.poe import poe_toml, screws
from kinegen.reference import kinematics as dense
from kinegen.reference import screws as ref

DATA = Path(__file__).resolve().parents[1] / "data"
KERNELS = ["fk", "jacobian", "points", "mass_matrix", "coriolis", "gravity"]


def _compare(a, b, rng, kernels=KERNELS, tol=1e-12):
    ka = kinegen.load(a, backend="numpy", kernels=kernels)
    kb = kinegen.load(b, backend="numpy", kernels=kernels)
    q, qd = rng.uniform(-np.pi, np.pi, (2, 40, a.dof))
    for name in kernels:
        args = (q, qd) if name == "coriolis" else (q,)
        x, y = getattr(ka, name)(*args), getattr(kb, name)(*args)
        assert np.abs(x - y).max() < tol * max(1.0, np.abs(x).max()), name


def test_handwritten_puma560_poe_equals_the_dh_puma560(rng):
    dh, poe = kinegen.robot("puma560"), kinegen.robot("puma560_poe")
    assert poe.convention == "paul-schaffa" and "poe" in poe.notes[0]
    _compare(dh, poe, rng)


# modified DH with a prismatic joint, offsets, a base and a tool frame, a point on the base
MIXED = """
name = "mixed_poe"
convention = "modified"
[parameters]
l = 0.4
[[joints]]
type = "R"
alpha = 0
a = 0
d = 0.3
offset = "pi/6"
mass = 2
com = [0.1, 0.02, -0.03]
inertia = [0.02, 0.03, 0.04, 0.001, -0.002, 0.003]
[[joints]]
type = "P"
alpha = "-pi/2"
a = "l"
offset = 0.1
mass = 1.5
com = [0, 0.05, 0.1]
inertia = [0.01, 0.01, 0.005, 0, 0, 0]
[[joints]]
type = "R"
alpha = "pi/2"
a = 0.05
d = 0.1
mass = 0.8
com = [0.02, 0, 0.04]
inertia = [0.004, 0.005, 0.003, 0, 0.0005, 0]
[base]
xyz = [0.1, 0.2, 0.3]
rpy = ["pi/2", 0, 0]
[tool]
xyz = [0, 0, 0.12]
rpy = [0, "pi/2", 0]
[[points]]
name = "on_base"
link = 0
xyz = [0.5, 0, 0]
[[points]]
name = "tip"
link = 3
xyz = [0.01, 0.02, 0.03]
"""


# standard DH (planar 2R; the PUMA's export is the test above's file, written by hand), modified DH,
# a URDF chain, and modified DH with a prismatic joint, base and tool
@pytest.mark.parametrize("name", ["planar2r", "ur5", "handbook6r", "mixed"])
def test_dh_and_urdf_chains_round_trip_through_poe_files(name, rng):
    robot = parse_robot(MIXED, source="<mixed>") if name == "mixed" else kinegen.robot(name)
    text = poe_toml(robot)
    back = parse_robot(text, source="<poe export>")
    kernels = KERNELS if robot.points else [k for k in KERNELS if k != "points"]
    _compare(robot, back, rng, kernels)


def test_exported_twists_are_exact_and_symbolic():
    robot = kinegen.robot("puma560")
    found, links, tool = screws(robot)
    d1, a2, d3 = sp.symbols("d1 a2 d3", real=True)
    assert list(found[2].twist()) == [d1, 0, -a2, 0, -1, 0]  # elbow: -w x p with p = (a2, 0, d1)
    assert tool[:3, 3].free_symbols == {sp.Symbol(s, real=True) for s in ("a2", "a3", "d3", "d1", "d4")}
    # the numbers agree with the expm oracle's twists from the dense FK
    chain = numeric_chain(robot)
    values = robot.param_values
    numeric = np.array([[float(e.xreplace(values)) for e in s.twist()] for s in found])
    assert np.abs(numeric - ref.home_twists(chain)).max() < 1e-15


def _body_form(text: str, robot) -> str:
    """The space-form file rewritten with body twists B = Ad(M^-1) S."""
    found, _, home = screws(robot)
    Rt, p = home[:3, :3].T, home[:3, 3]
    lines, k = [], 0
    for line in text.splitlines():
        if line.startswith('form = "space"'):
            line = 'form = "body"'
        if line.startswith("twist = "):
            s = found[k]
            axis = Rt * sp.Matrix(s.axis)
            v = (Rt * (sp.Matrix(s.point) - p)).cross(axis) if s.type == "R" else axis
            w = axis if s.type == "R" else sp.zeros(3, 1)
            line = "twist = [" + ", ".join(f'"{sp.sstr(sp.expand(e))}"' for e in list(v) + list(w)) + "]"
            k += 1
        lines.append(line)
    return "\n".join(lines) + "\n"


def test_body_form_gives_the_same_chain():
    robot = kinegen.robot("puma560")
    space = parse_robot(poe_toml(robot), source="<space>")
    body = parse_robot(_body_form(poe_toml(robot), robot), source="<body>")
    a, b = numeric_chain(space), numeric_chain(body)
    for q in np.random.default_rng(7).uniform(-3, 3, (10, 6)):
        assert np.abs(dense.fk(a, q) - dense.fk(b, q)).max() < 1e-14
        assert np.abs(dense.fk(a, q) - ref.fk(numeric_chain(robot), q)).max() < 1e-12


BASE = """
name = "bad"
convention = "poe"
M = {{ xyz = [1, 0, 0], rpy = [0, 0, 0] }}
[[joints]]
type = "{type}"
{joint}
"""


@pytest.mark.parametrize("joint, type_, field, words", [
    ("axis = [0, 0, 2]", "R", "axis", "not a unit vector"),
    ("axis = [0, 0, 1]\npoint = [0, 0, 1]\ntwist = [0, 0, 0, 0, 0, 1]", "R", "axis", "either"),
    ("twist = [1, 0, 0, 1, 0, 0]", "R", "twist", "pitch"),
    ("twist = [0, 0, 1, 0, 0, 1]", "P", "twist", "prismatic"),
    ("axis = [1, 0, 0]\npoint = [0, 1, 0]", "P", "point", "no point"),
    ("axis = [0, 0, 1]\npoint = [0, \"inf\", 0]", "R", "point[1]", ""),
    ("axis = [\"a\", 0, 1]", "R", "axis[0]", ""),
    ("point = [0, 0, 0]", "R", "axis", "missing"),
    ("axis = [0, 0, 1]\nM = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]", "R", "M", "not a pose"),
    ("axis = [0, 0, 1]\nM = [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]", "R", "M", "rotation"),
    ("axis = [0, 0, 1]\nM = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]", "R", "M[3]", "last row"),
    ("axis = [0, 0, 1]\nalpha = 0", "R", "alpha", "unknown key"),
])
def test_bad_screws_are_model_errors_naming_joint_and_field(joint, type_, field, words):
    with pytest.raises(ModelError) as info:
        parse_robot(BASE.format(type=type_, joint=joint), source="bad.toml")
    err = info.value
    assert err.source == "bad.toml" and err.joint == 1 and err.field == field and words in str(err)


def test_missing_home_pose_and_keys_of_the_wrong_convention():
    no_m = 'name = "x"\nconvention = "poe"\n[[joints]]\ntype = "R"\naxis = [0, 0, 1]\n'
    with pytest.raises(ModelError, match="field 'M'"):
        parse_robot(no_m)
    with pytest.raises(ModelError, match="field 'tool'"):
        parse_robot(no_m.replace('convention = "poe"', 'convention = "poe"\nM = {xyz = [0, 0, 0]}\n'
                                 'tool = {xyz = [0, 0, 1]}'))
    dh = 'name = "x"\nM = {xyz = [0, 0, 0]}\n[[joints]]\ntype = "R"\nalpha = 0\na = 1\nd = 0\n'
    with pytest.raises(ModelError, match="field 'M'.*screw form"):
        parse_robot(dh)


def test_cli_exports_a_poe_file_that_reads_back(tmp_path, capsys):
    from kinegen.cli import main
    out = tmp_path / "arm_poe.toml"
    assert main(["export", "planar2r", "--format", "poe", "--out", str(out)]) == 0
    back = kinegen.robot(str(out))
    a, b = numeric_chain(kinegen.robot("planar2r")), numeric_chain(back)
    for q in np.random.default_rng(2).uniform(-3, 3, (5, 2)):
        assert np.abs(dense.fk(a, q) - dense.fk(b, q)).max() < 1e-14
