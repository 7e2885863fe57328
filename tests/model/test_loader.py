import textwrap

import numpy as np
import pytest
import sympy as sp

import kinegen
from kinegen.errors import ModelError
from kinegen.kind import builtin_names, parse_robot
from kinegen.model import numeric_chain, param_vector

MINIMAL = """
name = "arm"
[parameters]
l = 0.5
[[joints]]
type = "R"
alpha = "pi/2"
a = "l"
d = 0
"""


def test_builtins_are_shipped():
    assert {"puma560", "puma560_report", "handbook6r", "planar2r"} <= set(builtin_names())


def test_puma560_table():
    r = kinegen.robot("puma560")
    assert r.dof == 6 and r.convention == "standard"
    assert [j.alpha for j in r.joints] == [sp.pi / 2, 0, -sp.pi / 2, sp.pi / 2, -sp.pi / 2, 0]
    values = {p.name: float(p.value) for p in r.parameters}
    assert values == {"d1": 0.67183, "a2": 0.4318, "a3": 0.0203, "d3": 0.15005, "d4": 0.4318}
    assert float(r.joints[1].inertia.mass) == 17.4
    assert r.joints[0].drive.coulomb == (sp.Rational("0.395"), sp.Rational("-0.435"))
    assert r.joints[5].limits[1] == sp.Rational(266, 180) * sp.pi


def test_puma560_report_frames():
    r = kinegen.robot("puma560_report")
    names = [p.name for p in r.parameters]
    assert names == ["h", "l2", "b3", "l3", "l4", "dwt"]
    l2, b3 = sp.Symbol("l2", real=True), sp.Symbol("b3", real=True)
    assert r.joints[1].a == -l2 and r.joints[2].a == -b3
    assert r.joints[0].offset == sp.pi and r.joints[4].offset == sp.pi
    assert r.tool.rpy[2] == sp.pi / 2


def test_handbook_arm_is_modified_dh_in_inches():
    r = kinegen.robot("handbook6r")
    assert r.convention == "modified" and r.length_unit == "in"
    assert [j.alpha for j in r.joints] == [0, -sp.pi / 2, 0, -sp.pi / 2, sp.pi / 2, -sp.pi / 2]


def test_robot_from_path(tmp_path):
    path = tmp_path / "arm.toml"
    path.write_text(MINIMAL)
    r = kinegen.robot(path)
    assert r.name == "arm" and r.dof == 1 and r.source == str(path)


def test_param_vector_overrides_by_name_and_rejects_unknown():
    r = parse_robot(MINIMAL)
    assert param_vector(r, {"l": 2.0}).tolist() == [2.0]
    with pytest.raises(ModelError, match="unknown parameter name 'x'"):
        param_vector(r, {"x": 1.0})
    with pytest.raises(ModelError, match="wrong number of parameters"):
        param_vector(r, [1.0, 2.0])


def test_numeric_chain_has_floats_only():
    chain = numeric_chain(kinegen.robot("puma560_report"), {"l2": 1.0})
    assert chain.a.dtype == np.float64 and chain.a[1] == -1.0
    assert chain.offset[0] == pytest.approx(np.pi)


def bad(text: str) -> ModelError:
    with pytest.raises(ModelError) as info:
        parse_robot(textwrap.dedent(text), source="bad.toml")
    assert "bad.toml" in str(info.value)
    return info.value


JOINT = '[[joints]]\ntype = "R"\nalpha = 0\na = 1\nd = 0\n'


@pytest.mark.parametrize("text, joint, field, words", [
    ('name = "x"\nconvention = "weird"\n' + JOINT, None, "convention", "unknown convention"),
    ('name = "x"\n[[joints]]\ntype = "Q"\nalpha = 0\na = 1\nd = 0\n', 1, "type", "unknown joint type"),
    ('name = "x"\n[[joints]]\ntype = "R"\na = 1\nd = 0\n', 1, "alpha", "missing field"),
    ('name = "x"\n[[joints]]\ntype = "R"\nalpha = 0\na = "l9"\nd = 0\n', 1, "a", "unknown parameter"),
    ('name = "x"\n[[joints]]\ntype = "R"\nalpha = "q1"\na = 1\nd = 0\n', 1, "alpha", "joint variable"),
    ('name = "x"\n' + JOINT + 'mass = -1\n', 1, "mass", "negative"),
    ('name = "x"\n' + JOINT + 'inertia = [1, 1, 1, 5, 0, 0]\n', 1, "inertia", "positive semi-definite"),
    ('name = "x"\n' + JOINT + 'inertia = [[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]\n', 1, "inertia", "not symmetric"),
    ('name = "x"\n' + JOINT + 'inertia = [1, 1]\n', 1, "inertia", "wrong length"),
    ('name = "x"\n' + JOINT + 'colour = "red"\n', 1, "colour", "unknown key"),
    ('name = "x"\n' + JOINT + 'limits = [1, -1]\n', 1, "limits", "lower limit"),
    ('name = "x"\n[[joints]]\ntype = "R"\nalpha = 0\na = 1\nd = 0\ntheta = 1\n', 1, "theta", "joint variable"),
    ('name = "x"\n[[joints]]\ntype = "P"\nalpha = 0\na = 1\nd = 0\n', 1, "d", "joint variable"),
    ('name = "x; system(\\"rm\\")"\n' + JOINT, None, "name", "not an identifier"),
    ('name = "int"\n' + JOINT, None, "name", "keyword"),
    ('name = "x"\n[parameters]\n"a b" = 1\n' + JOINT, None, "parameters.a b", "not an identifier"),
    ('name = "x"\n[parameters]\npi = 1\n' + JOINT, None, "parameters.pi", "reserved"),
    ('name = "x"\n[parameters]\nq1 = 1\n' + JOINT, None, "parameters.q1", "reserved"),
    ('name = "x"\n[parameters]\nbeta2 = 1\n' + JOINT, None, "parameters.beta2", "reserved"),
    ('name = "x"\nfriction = ["Fv", "Fv"]\n' + JOINT, None, "friction", "named twice"),
    ('name = "x"\nfriction = "Fv"\n' + JOINT, None, "friction", "not an array"),
    ('name = "x"\n', None, "joints", "missing or empty"),
    ('name = "x"\n' + JOINT + '[[points]]\nlink = 7\n', None, "points[0].link", "no such link"),
    ('name = "x"\n' + JOINT + '[tool]\nxyz = [0, 0]\n', None, "tool.xyz", "wrong length"),
    ('name = "x"\nlength_unit = "furlong"\n' + JOINT, None, "length_unit", "unknown length unit"),
])
def test_bad_files_name_place_field_and_expectation(text, joint, field, words):
    err = bad(text)
    assert words in str(err)
    assert err.field == field
    assert err.joint == joint
    assert "expected" in str(err) or err.expected is None


def test_bad_toml_and_missing_file(tmp_path):
    err = bad("name = \n")
    assert "not valid TOML" in str(err)
    with pytest.raises(ModelError, match="no built-in robot"):
        kinegen.robot("no_such_robot")
    with pytest.raises(ModelError, match="cannot read"):
        kinegen.robot(tmp_path / "missing.toml")


def test_fingerprint_ignores_comments_but_not_values():
    a = parse_robot(MINIMAL)
    b = parse_robot("# a comment\n" + MINIMAL)
    c = parse_robot(MINIMAL.replace("0.5", "0.6"))
    assert a.fingerprint == b.fingerprint != c.fingerprint


@pytest.mark.parametrize("axis, words", [
    ('["l", 0, 1]', "must be a constant"), ('["cos(1)", "sin(1)", 0]', "not a rational number"),
    ("[0, 0, 0]", "zero joint axis"), ("[1e30, 1e-30, 1]", "cannot be made an exact unit axis frame"),
])
def test_urdf_convention_axes_must_normalize_exactly(axis, words):
    text = f'name = "x"\nconvention = "urdf"\n[parameters]\nl = 1\n[[joints]]\ntype = "R"\naxis = {axis}\n'
    err = bad(text)
    assert (err.joint, err.field) == (1, "axis") and words in str(err)


def test_urdf_convention_axes_with_square_roots_are_exact():
    r = parse_robot('name = "x"\nconvention = "urdf"\n[[joints]]\ntype = "R"\naxis = ["sqrt(2)/2", 0, "sqrt(2)/2"]\n')
    R = r.axis_frames[0]
    assert sp.simplify(R.T * R - sp.eye(3)) == sp.zeros(3, 3)
    assert list(R[:, 2]) == [sp.sqrt(2) / 2, 0, sp.sqrt(2) / 2]


def test_3x3_inertia_with_parameters_must_repeat_the_same_expression():
    head = 'name = "x"\n[parameters]\nc = 0.1\n' + JOINT + 'mass = 1\n'
    r = parse_robot(head + 'inertia = [[1, "c/2", 0], ["0.5*c", 1, 0], [0, 0, 1]]\n')
    assert r.joints[0].inertia.inertia[3] == sp.Symbol("c", real=True) / 2
    err = bad(head + 'inertia = [[1, "(c+1)**2", 0], ["c**2 + 2*c + 1", 1, 0], [0, 0, 1]]\n')
    assert err.field == "inertia" and "not symmetric" in str(err)


def test_counts_and_expression_text_are_bounded():
    many = "\n".join(JOINT for _ in range(101))
    assert bad('name = "x"\n' + many).field == "joints"
    long = '"' + "1 + " * 25 + '1"'  # 101 characters
    text = 'name = "x"\n' + "".join(f'[[joints]]\ntype = "R"\nalpha = {long}\na = {long}\nd = {long}\n'
                                    for _ in range(100))
    err = bad(text)
    assert "characters in all" in str(err) and err.joint is not None
