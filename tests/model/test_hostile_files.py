"""Hostile robot files (issue #14): every one is refused with a ModelError naming the file, the
joint, the field and the value, quickly, and never blocks, overflows or escapes as another error."""
import importlib.resources
import os
import shutil
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import kinegen
from kinegen.errors import ModelError
from kinegen.kind import parse_robot, robot as load_robot
from kinegen.model.expr import MAX_DIGITS, ExprError, parse_value
from kinegen.model.files import MAX_ROBOT_FILE, MAX_URDF_FILE
from kinegen.model.inertia_check import check_inertia, half_unit

ROBOTS = Path(importlib.resources.files("kinegen.robots").joinpath("ur5.urdf")).parent
TOWER = "((((2**16)**16)**16)**16)**16"


JOINT_TABLE = '{ type = "R", alpha = 0, a = 1, d = 0 }'


def arm(field: str = "a", value: str = "1", extra: str = "", top: str = "") -> str:
    """A one-joint robot file with ``field = value`` in its joint (values as TOML text)."""
    joint = {"type": '"R"', "alpha": "0", "a": "1", "d": "0"} | {field: value}
    rows = "\n".join(f"{k} = {v}" for k, v in joint.items())
    return f'name = "arm"\n{top}\n[parameters]\nl1 = 0.5\n[[joints]]\n{rows}\n{extra}'


def refused(text: str, **kw) -> ModelError:
    with pytest.raises(ModelError) as info:
        parse_robot(text, source="hostile.toml", **kw)
    assert "hostile.toml" in str(info.value)
    return info.value


def finishes(fn, seconds: float = 10.0):
    """Run ``fn`` in a daemon thread; fail (without hanging the suite) unless it returns in time."""
    box = {}

    def run():
        try:
            box["value"] = fn()
        except BaseException as exc:  # noqa: BLE001 - handed to the test below
            box["error"] = exc
    worker = threading.Thread(target=run, daemon=True)
    worker.start()
    worker.join(seconds)
    assert not worker.is_alive(), f"still running after {seconds} s (blocked?)"
    return box


# -- expressions: bounded by the size of results ---------------------------------------------------

def test_tower_of_powers_is_refused_at_once_by_result_size():
    start = time.perf_counter()
    err = refused(arm("a", f'"{TOWER}"'))
    assert time.perf_counter() - start < 5  # was minutes and gigabytes; now milliseconds
    assert err.joint == 1 and err.field == "a" and err.value == TOWER
    assert f"more than {MAX_DIGITS} digits" in str(err)


@pytest.mark.parametrize("text", ["2**99", "2**-99", "10**30", "(2**16)**6", "(1/2)**99"])
def test_large_but_bounded_exact_powers_are_kept_exactly(text):
    value = parse_value(text, {})
    assert value.is_Rational and value == sp.sympify(text)


@pytest.mark.parametrize("text", ["2**100", "(2**16)**16", "(1+1e-29)**1e29", "10**31", "1e-31", "9" * 31])
def test_exact_numbers_beyond_the_digit_limit_are_refused(text):
    with pytest.raises(ExprError, match=f"more than {MAX_DIGITS} digits"):
        parse_value(text, {})


@pytest.mark.parametrize("text", ["(-8)**(1/3)", "sqrt(-1)", "(-1)**0.5", "sqrt((cos(-32080368799))-(3.7e-20))",
                                  "sqrt(cos(pi/7)**2+sin(pi/7)**2-1)"])
def test_complex_values_are_refused(text):
    err = refused(arm("a", f'"{text}"'))
    assert err.field == "a" and "not real" in str(err)


def test_the_escaped_inertia_expression_is_a_model_error_with_its_field():
    # sqrt(cos(32080368799) - tiny): SymPy cannot see the sign, the value is imaginary
    err = refused(arm(extra='mass = 1\ninertia = [1, 1, 1, 0, 0, "sqrt((cos(-32080368799))-(3.7e-20))"]'))
    assert (err.joint, err.field) == (1, "inertia[5]") and "not real" in str(err)
    err = refused(arm(extra='mass = 1\ninertia = [1, 1, 1, 0, 0, "sqrt((cos(-32080368799))-(3.7e-82))"]'))
    assert (err.joint, err.field) == (1, "inertia[5]") and "digits" in str(err)


def test_huge_trig_arguments_are_finite_and_accepted():
    r = parse_robot(arm("a", '"cos(-32080368799)"'))
    assert abs(float(r.joints[0].a) - np.cos(32080368799.0)) < 1e-6


def test_a_parameter_default_that_makes_a_value_complex_is_refused():
    err = refused(arm("a", '"sqrt(-l1)"'))
    assert err.field == "a" and "not real with the [parameters] at their defaults" in str(err)
    assert parse_robot(arm("a", '"sqrt(l1)"')).joints[0].a == sp.sqrt(sp.Symbol("l1", real=True))


@pytest.mark.parametrize("text, words", [
    ("1e308*10", "digits"), ("(1e-320)**(-1)", "digits"), ("1/(cos(pi/7)**2+sin(pi/7)**2-1)", "larger than"),
    ("1/(l1 - 1/2)", "infinite or undefined"), ("(l1**16)**16", "exponent"),
    ("(1e15/l1)**2", "larger than 10**30 in magnitude with the [parameters] at their defaults"),
])
def test_values_that_would_overflow_later_are_refused_now_with_the_field(text, words):
    err = refused(arm("d", f'"{text}"'))
    assert err.field == "d" and err.joint == 1 and words in str(err)


def test_non_finite_toml_numbers_are_refused():
    for raw in ("inf", "nan", "-inf", "1e309"):
        assert refused(arm("a", raw)).field == "a"


def test_exact_rationals_survive():
    r = parse_robot(arm("a", "0.5", extra='offset = "deg(90)"'))
    assert r.joints[0].a == sp.Rational(1, 2) and r.joints[0].offset == sp.pi / 2


# -- bounded reads ------------------------------------------------------------------------------------

@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
def test_a_device_is_refused_before_reading():
    box = finishes(lambda: load_robot("/dev/zero"))
    assert isinstance(box.get("error"), ModelError) and "a device" in str(box["error"])


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs")
def test_a_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "arm.toml"
    os.mkfifo(fifo)
    box = finishes(lambda: load_robot(fifo))
    assert isinstance(box.get("error"), ModelError) and "a FIFO" in str(box["error"])


def test_a_directory_is_refused(tmp_path):
    (tmp_path / "arm.toml").mkdir()
    with pytest.raises(ModelError, match="a directory"):
        load_robot(tmp_path / "arm.toml")


def test_an_oversize_robot_file_is_refused(tmp_path):
    path = tmp_path / "big.toml"
    path.write_text(arm() + "#" * MAX_ROBOT_FILE)
    err = pytest.raises(ModelError, load_robot, path).value
    assert "bytes" in str(err) and err.expected == f"at most {MAX_ROBOT_FILE} bytes"
    path.write_text(arm())
    assert load_robot(path).name == "arm"


def wrapper(folder: Path, urdf: str) -> Path:
    path = folder / "wrapped.toml"
    path.write_text(f'kind = "urdf"\nname = "ur5w"\nurdf = "{urdf}"\nbase = "base_link"\ntip = "tool0"\n')
    return path


def test_a_urdf_symlink_out_of_the_folder_is_refused(tmp_path):
    inside, outside = tmp_path / "robot", tmp_path / "elsewhere"
    inside.mkdir(), outside.mkdir()
    shutil.copy(ROBOTS / "ur5.urdf", outside / "ur5.urdf")
    (inside / "arm.urdf").symlink_to(outside / "ur5.urdf")
    err = pytest.raises(ModelError, load_robot, wrapper(inside, "arm.urdf")).value
    assert err.field == "urdf" and "leaves the robot file's folder" in str(err)
    shutil.copy(ROBOTS / "ur5.urdf", inside / "ur5.urdf")  # a symlink that stays inside is fine
    (inside / "same.urdf").symlink_to(inside / "ur5.urdf")
    assert load_robot(wrapper(inside, "same.urdf")).dof == 6


@pytest.mark.parametrize("urdf, words", [("../ur5.urdf", "unsafe"), ("/etc/passwd", "unsafe"),
                                         ("missing.urdf", "cannot read"), ("sub", "a directory")])
def test_unsafe_or_unreadable_urdf_paths_are_refused(tmp_path, urdf, words):
    (tmp_path / "sub").mkdir()
    err = pytest.raises(ModelError, load_robot, wrapper(tmp_path, urdf)).value
    assert err.field == "urdf" and words in str(err)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs")
def test_a_urdf_fifo_and_oversize_urdf_are_refused(tmp_path):
    os.mkfifo(tmp_path / "pipe.urdf")
    box = finishes(lambda: load_robot(wrapper(tmp_path, "pipe.urdf")))
    assert isinstance(box.get("error"), ModelError) and "a FIFO" in str(box["error"])
    with open(tmp_path / "big.urdf", "wb") as f:
        f.truncate(MAX_URDF_FILE + 1)  # sparse: refused by its size before a byte is read
    err = pytest.raises(ModelError, load_robot, wrapper(tmp_path, "big.urdf")).value
    assert err.field == "urdf" and f"at most {MAX_URDF_FILE} bytes" in str(err)


def test_a_urdf_whose_text_is_a_path_is_not_followed(tmp_path):
    # load_urdf reads a string that does not start with '<' as a file name: /dev/zero would never end
    (tmp_path / "arm.urdf").write_text("/dev/zero\n")
    box = finishes(lambda: load_robot(wrapper(tmp_path, "arm.urdf")))
    assert isinstance(box.get("error"), ModelError) and "not an XML document" in str(box["error"])


# -- inertia: a rigid body's, up to the rounding of the numbers as written --------------------------

def test_inertia_violating_the_triangle_inequality_is_refused():
    err = refused(arm(extra="mass = 1\ninertia = [1, 1, 3, 0, 0, 0]"))
    assert (err.joint, err.field) == (1, "inertia") and "triangle inequality" in str(err)
    assert err.value == [1, 1, 3, 0, 0, 0] and "psd" in err.expected
    refused(arm(extra="mass = 1\ninertia = [1.0, 1.0, 2.001, 0, 0, 0]"))  # 2.001 is not 2 rounded


def test_inertia_on_the_boundary_or_within_rounding_is_accepted():
    parse_robot(arm(extra="mass = 1\ninertia = [1, 1, 2, 0, 0, 0]"))  # a thin disc: I1 + I2 = I3 exactly
    # principal moments 0.01, 0.0199, 0.0301: within the rounding of numbers written with one digit...
    parse_robot(arm(extra="mass = 1\ninertia = [0.02, 0.03, 0.01, 0.001, 0, 0]"))
    # ...but not when the same values are exact expressions
    refused(arm(extra='mass = 1\ninertia = ["2/100", "3/100", "1/100", "1/1000", 0, 0]'))


def test_inertia_check_psd_accepts_published_data_and_builtins_load():
    parse_robot(arm(extra="mass = 1\ninertia = [0, 0.35, 0, 0, 0, 0]", top='inertia_check = "psd"'))
    refused(arm(extra="mass = 1\ninertia = [0, 0.35, 0, 0, 0, 0]"))
    assert refused(arm(top='inertia_check = "lenient"')).field == "inertia_check"
    for name in kinegen.kind.builtin_names():
        assert kinegen.robot(name).name == name


def test_the_shared_checker_names_what_it_is_given():
    with pytest.raises(ModelError) as info:
        check_inertia(np.diag([1.0, 1.0, 3.0]), source="arm.urdf", joint="link2", field="inertia", value="diag")
    assert str(info.value).startswith("arm.urdf, joint link2, field 'inertia'")
    with pytest.raises(ModelError, match="not symmetric"):
        check_inertia(np.array([[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]), source="x")
    with pytest.raises(ModelError, match="finite"):
        check_inertia(np.full((3, 3), np.nan), source="x")
    assert list(check_inertia(np.diag([3.0, 1.0, 2.0]), source="x")) == [1.0, 2.0, 3.0]
    assert (half_unit("0.020"), half_unit(0.5), half_unit("3"), half_unit(0.0)) == (0.0005, 0.05, 0.0, 0.0)


# -- wrong types in every kind of robot file --------------------------------------------------------

WRONG = ["true", "[1, 2]", "[[1]]", "{ a = 1 }", '"not a number"', "[" + ", ".join(["0"] * 2000) + "]",
         "1979-05-27", "123456789012345678901234567890123456789", '"1e400"', f'"{TOWER}"']
SERIAL_FIELDS = ["alpha", "a", "d", "offset", "mass", "com", "inertia", "motor_inertia", "gear_ratio", "viscous",
                 "coulomb", "limits", "type", "name"]
PAIRS = ("coulomb", "limits")  # [1, 2] is right for these


def with_line(text: str, key: str, value: str) -> str:
    """``text`` with its first ``key = ...`` line replaced by ``key = value``."""
    lines = text.splitlines()
    i = next(i for i, line in enumerate(lines) if line.startswith(f"{key} ="))
    return "\n".join(lines[:i] + [f"{key} = {value}"] + lines[i + 1:]) + "\n"


@pytest.mark.parametrize("field", SERIAL_FIELDS)
@pytest.mark.parametrize("value", WRONG)
def test_serial_joint_fields_refuse_wrong_types(field, value):
    if field in PAIRS and value == "[1, 2]":
        assert parse_robot(arm(field, value)).dof == 1
        return
    err = refused(arm(field, value))
    assert err.joint == 1 and err.field.startswith(field)


@pytest.mark.parametrize("key, value", [("name", "7"), ("convention", "[1]"), ("length_unit", "{ m = 1 }"),
                                        ("gravity", '"down"'), ("parameters", "[1]"), ("base", "[0, 0, 0]"),
                                        ("tool", "true"), ("points", "1"), ("description", "[1]"),
                                        ("inertia_check", "true"), ("joints", "{ a = 1 }"),
                                        ("joints", "[" + ", ".join([JOINT_TABLE] * 101) + "]"),
                                        ("points", "[" + ", ".join(["{ link = 1 }"] * 257) + "]")])
def test_serial_top_level_fields_refuse_wrong_types(key, value):
    fields = {"name": '"arm"', "joints": f"[{JOINT_TABLE}]"} | {key: value}
    assert refused("".join(f"{k} = {v}\n" for k, v in fields.items())).field.startswith(key)


STEWART = (ROBOTS / "tssm_merlet.toml").read_text()
PLANAR = (ROBOTS / "planar3rrr.toml").read_text()


@pytest.mark.parametrize("value", WRONG + ['["1e400", 0, 0]', '["(-8)**(1/3)", 0, 0]', '[true, 0, 0]'])
def test_stewart_leg_points_refuse_wrong_types(value):
    err = refused(with_line(STEWART, "base", value))
    assert err.field.startswith("legs[1].base")


@pytest.mark.parametrize("key, value", [("leg_limits", "[0, 1" + "0" * 400 + "]"), ("leg_limits", "[true, 1]"),
                                        ("leg_limits", "[nan, 1]"), ("nominal_kinematic", "[1, 2]"),
                                        ("nominal_euler", '["x", 0, 0, 0, 0, 0]'), ("euler", "[1]"),
                                        ("length_unit", "{ a = 1 }"), ("notes", "7"), ("description", "[]"),
                                        ("name", "1979-05-27")])
def test_stewart_top_level_fields_refuse_wrong_types(key, value):
    assert refused(with_line(STEWART, key, value)).field.startswith(key)


def test_stewart_legs_must_be_tables():
    assert refused(STEWART.split("[[legs]]")[0] + "legs = 7\n").field == "legs"
    assert refused(STEWART.split("[[legs]]")[0] + "legs = [1, 2, 3, 4, 5, 6]\n").field == "legs"


@pytest.mark.parametrize("key, value, field", [
    ("proximal", "{ length = true, mass = 3.0, inertia = 0.04 }", "proximal.length"),
    ("proximal", '{ length = "(-8)**(1/3)", mass = 3.0, inertia = 0.04 }', "proximal.length"),
    ("distal", "{ length = 0.6, mass = [4.0], inertia = 0.12 }", "distal.mass"),
    ("distal", "{ length = 0.6, mass = 4.0, inertia = { a = 1 } }", "distal.inertia"),
    ("platform", f'{{ side = "{TOWER}", mass = 8.0, inertia = 0.0817 }}', "platform.side"),
    ("proximal", "[0.4, 3.0, 0.04]", "proximal"), ("description", "[1]", "description"),
    ("gravity", "true", "gravity"), ("base", '"here"', "base"), ("base", "[[0, 0], [1, 0], [true, 0]]", "base[2][0]"),
    ("attach", "[[1], 2, 3]", "attach[0]"), ("name", "{ a = 1 }", "name"), ("period", '"1e400"', "motion.period"),
    ("amplitude", "[1, 2]", "motion.amplitude"), ("pose0", '["sqrt(-1)", 0, 0]', "motion.pose0[0]"),
])
def test_planar_fields_refuse_wrong_types(key, value, field):
    assert refused(with_line(PLANAR, key, value)).field == field


def test_planar_motion_must_be_a_table():
    assert refused(PLANAR.split("[motion]")[0] + "motion = [1]\n").field == "motion"


@pytest.mark.parametrize("key, value", [("name", '"x; system()"'), ("name", "[1]"), ("description", "1"),
                                        ("base", "1"), ("tip", "[]"), ("missing_inertial", "true"),
                                        ("snap_tol", '"big"'), ("snap_tol", "10"), ("gravity", "[0, 0]"),
                                        ("gravity", '["1e400", 0, 0]'), ("urdf", "[1]"), ("urdf", '"ur5.urdf\\u0000"')])
def test_urdf_wrapper_options_refuse_wrong_types(tmp_path, key, value):
    shutil.copy(ROBOTS / "ur5.urdf", tmp_path / "ur5.urdf")
    fields = {"kind": '"urdf"', "name": '"ur5w"', "urdf": '"ur5.urdf"', "base": '"base_link"', "tip": '"tool0"'}
    path = tmp_path / "w.toml"
    path.write_text("".join(f"{k} = {v}\n" for k, v in (fields | {key: value}).items()))
    err = pytest.raises(ModelError, load_robot, path).value
    assert str(path) in str(err) and (err.field or "").startswith(key)
    path.write_text("".join(f"{k} = {v}\n" for k, v in fields.items()))
    assert load_robot(path).name == "ur5w"
