"""Hostile URDF input (security issue #14): bounded reads, long chains without recursion, duplicate
names, checked options, malformed numbers, odd robot names and unphysical inertia. Every refusal is
a ModelError naming the source, the element and line (or the option), the value and what was
expected."""
import os
import threading
import time
from fractions import Fraction
from importlib.resources import files

import numpy as np
import pytest

import kinegen
from kinegen.errors import ModelError
from kinegen.model.expr import check_identifier
from kinegen.model.files import MAX_URDF_FILE
from kinegen.model.urdf import MAX_NAME, load_urdf

INERTIA = '<inertia ixx="{0}" iyy="{1}" izz="{2}" ixy="0" ixz="0" iyz="0"/>'
LINK_INERTIA = (0.01, 0.02, 0.015)  # physical: 0.01 + 0.015 >= 0.02


def mini(origin='xyz="0 0 0.1"', axis='xyz="0 0 1"', limit='lower="-1" upper="1"', mass='value="1"',
         inertia=INERTIA.format(1, 1, 1), name="mini") -> str:
    """One revolute joint (line 3) moving link b (lines 5-7)."""
    return (f'<robot name="{name}">\n  <link name="a"/>\n'
            f'  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><origin {origin}/>\n'
            f'    <axis {axis}/><limit {limit}/></joint>\n'
            f'  <link name="b"><inertial>\n    <mass {mass}/>\n    {inertia}\n  </inertial></link>\n</robot>\n')


# -- bounded reads ---------------------------------------------------------------------------------
def test_a_device_is_refused_before_reading():
    if not os.path.exists("/dev/zero"):
        pytest.skip("no /dev/zero")
    with pytest.raises(ModelError, match="URDF file is a device") as info:
        load_urdf("/dev/zero")
    assert "/dev/zero" in str(info.value) and "expected a regular file" in str(info.value)


def test_a_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "arm.urdf"
    os.mkfifo(fifo)
    outcome: list[BaseException | None] = []

    def load() -> None:
        try:
            kinegen.robot(fifo)
            outcome.append(None)
        except BaseException as exc:  # noqa: BLE001 - handed to the main thread
            outcome.append(exc)

    worker = threading.Thread(target=load, daemon=True)
    worker.start()
    worker.join(10)
    if worker.is_alive():  # blocked on open or read: give it an end of file, then fail
        fd = os.open(fifo, os.O_WRONLY | os.O_NONBLOCK)
        os.close(fd)
        worker.join(5)
        pytest.fail("reading a FIFO blocked")
    assert isinstance(outcome[0], ModelError) and "URDF file is a FIFO" in str(outcome[0])


def test_a_directory_and_an_oversized_file_are_refused(tmp_path):
    folder = tmp_path / "dir.urdf"
    folder.mkdir()
    with pytest.raises(ModelError, match="URDF file is a directory"):
        kinegen.robot(folder)
    big = tmp_path / "big.urdf"
    with open(big, "wb") as f:  # sparse: refused on its size, before a byte is read
        f.truncate(MAX_URDF_FILE + 1)
    with pytest.raises(ModelError, match=f"is {MAX_URDF_FILE + 1} bytes; expected at most {MAX_URDF_FILE} bytes"):
        load_urdf(big)
    with pytest.raises(ModelError, match="URDF text is .* characters"):
        load_urdf("<robot>" + " " * MAX_URDF_FILE + "</robot>")


def test_unreadable_and_non_utf8_files(tmp_path):
    with pytest.raises(ModelError, match="cannot read URDF file"):
        load_urdf(tmp_path / "missing.urdf")
    latin = tmp_path / "latin.urdf"
    latin.write_bytes(mini(name="caf\xe9").encode("latin-1"))
    with pytest.raises(ModelError, match="not UTF-8 text"):
        load_urdf(latin)
    with pytest.raises(ModelError, match="field 'path_or_text'"):
        load_urdf(b"<robot/>")


# -- long chains -----------------------------------------------------------------------------------
def _fixed_links(prefix: str, parent: str, n: int) -> tuple[list[str], list[tuple[float, tuple, tuple]]]:
    """n links fixed one below the other under ``parent``: the XML and, per link, its mass and joint
    origin (every 97th turned by pi/2 about z, the rest translated only)."""
    parts, spec = [], []
    for i in range(1, n + 1):
        mass = (i % 7 + 1) / 10
        xyz, rpy = (0.001, 0.0, 0.002), ((0.0, 0.0, 1.5707963267948966) if i % 97 == 0 else (0.0, 0.0, 0.0))
        up = parent if i == 1 else f"{prefix}{i - 1}"
        parts.append(f'<joint name="{prefix}j{i}" type="fixed"><parent link="{up}"/><child link="{prefix}{i}"/>'
                     f'<origin xyz="{" ".join(map(repr, xyz))}" rpy="{" ".join(map(repr, rpy))}"/></joint>')
        parts.append(f'<link name="{prefix}{i}"><inertial><mass value="{mass!r}"/>'
                     f'{INERTIA.format(*LINK_INERTIA)}</inertial></link>')
        spec.append((mass, xyz, rpy))
    return parts, spec


def long_urdf(n: int, where: str) -> tuple[str, str, list]:
    """A revolute joint moving link l0 and n fixed links: on the path to the tip ("path"), in a tail
    off the chain hanging from l0 ("tail"), or hanging from the base ("base"). Returns the text,
    the tip and the spec of the links merged into l0."""
    head = ['<robot name="long">', '<link name="base"/>',
            '<joint name="j" type="revolute"><parent link="base"/><child link="l0"/><axis xyz="0 0 1"/>'
            '<limit lower="-1" upper="1"/></joint>',
            f'<link name="l0"><inertial><mass value="1"/>{INERTIA.format(*LINK_INERTIA)}</inertial></link>']
    parent = {"path": "l0", "tail": "l0", "base": "base"}[where]
    links, spec = _fixed_links("x", parent, n)
    tip = f"x{n}" if where == "path" else "tip"
    if where != "path":
        head.append('<joint name="t" type="fixed"><parent link="l0"/><child link="tip"/></joint><link name="tip"/>')
    merged = [(1.0, None, None)] + (spec if where != "base" else [])
    return "\n".join(head + links + ["</robot>"]), tip, merged


def reference_body(spec: list) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, COM and inertia about the COM of the chain of bodies in ``spec``, in l0's frame (numpy)."""
    R, p = np.eye(3), np.zeros(3)
    masses, coms, inertias = [], [], []
    for mass, xyz, rpy in spec:
        if xyz is not None:
            c, s = np.cos(rpy[2]), np.sin(rpy[2])
            p = p + R @ np.array(xyz)
            R = R @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
        masses.append(mass)
        coms.append(p.copy())
        inertias.append(R @ np.diag(LINK_INERTIA) @ R.T)
    m = np.array(masses)
    com = (m[:, None] * np.array(coms)).sum(0) / m.sum()
    total = np.zeros((3, 3))
    for mi, ci, Ii in zip(m, coms, inertias):
        d = ci - com
        total += Ii + mi * (d @ d * np.eye(3) - np.outer(d, d))
    return float(m.sum()), com, total


@pytest.mark.parametrize("where", ["path", "tail", "base"])
@pytest.mark.parametrize("n", [1500, 20000])
def test_long_fixed_chains_load_without_recursion_and_merge_exactly(n, where):
    text, tip, merged = long_urdf(n, where)
    start = time.perf_counter()
    robot = load_urdf(text, tip=tip)
    print(f"{n} fixed links ({where}): loaded in {time.perf_counter() - start:.2f} s")  # pytest -s shows it
    assert robot.dof == 1
    inertia = robot.joints[0].inertia
    assert inertia.mass == sum(Fraction(repr(m)) for m, _, _ in merged)  # exact
    mass, com, about_com = reference_body(merged)
    assert float(inertia.mass) == pytest.approx(mass, rel=1e-12)
    assert np.allclose([float(v) for v in inertia.com], com, rtol=1e-9, atol=1e-12)
    ours = np.array(inertia.matrix().evalf().tolist(), dtype=float)
    assert np.abs(ours - about_com).max() <= 1e-9 * np.abs(about_com).max()
    assert (where == "path") == (robot.tool is not None)


def test_a_long_cycle_is_an_error_at_its_line():
    n = 1500
    joints = "".join(f'<joint name="c{i}" type="fixed"><parent link="k{i}"/><child link="k{(i + 1) % n}"/></joint>\n'
                     for i in range(n))
    text = '<robot name="c">\n<link name="r"/>\n' + "".join(f'<link name="k{i}"/>' for i in range(n)) + "\n" + joints + "</robot>"
    with pytest.raises(ModelError, match=r"<joint name='c1499'> at line 1503: the joints form a cycle"):
        load_urdf(text, base="r", tip="k0")
    loop = mini().replace("</robot>", '<link name="s"/><joint name="self" type="fixed"><parent link="s"/>'
                                      '<child link="s"/></joint></robot>')
    with pytest.raises(ModelError, match="<joint name='self'> at line 9: the joints form a cycle"):
        load_urdf(loop)


# -- names -----------------------------------------------------------------------------------------
def test_duplicate_link_and_joint_names_are_reported_as_such():
    twice = mini().replace("</robot>", '<link name="b"/>\n</robot>')
    with pytest.raises(ModelError, match=r"link 'b' is defined twice, at lines 5 and 9") as info:
        load_urdf(twice)
    assert info.value.field == "name" and "expected unique link names" in str(info.value)
    joint = ('<joint name="j" type="fixed"><parent link="b"/><child link="c"/></joint>\n'
             '<link name="c"/>\n</robot>')
    with pytest.raises(ModelError, match=r"joint 'j' is defined twice, at lines 3 and 9"):
        load_urdf(mini().replace("</robot>", joint))
    with pytest.raises(ModelError, match="the URDF has no <link>"):
        load_urdf('<robot name="empty"/>')


@pytest.mark.parametrize("raw", ["x" * 10_000, "ロボット", "ünïcödé arm", "-arm", "_arm", "9lives", "int", ""])
def test_robot_names_become_short_valid_identifiers(raw):
    robot = load_urdf(mini(name=raw))
    assert check_identifier(robot.name) is None and len(robot.name) <= MAX_NAME and robot.name.isascii()
    assert len(robot.description) < 200
    assert load_urdf(mini(name=raw)).name == robot.name  # deterministic


def test_distinct_names_stay_distinct_and_plain_names_stay_as_they_were():
    names = {load_urdf(mini(name=n)).name for n in ("x" * 100 + "a", "x" * 100 + "b", "日本", "中文")}
    assert len(names) == 4
    assert [load_urdf(mini(name=n)).name for n in ("ur5", "my-robot", "2dof")] == ["ur5", "my_robot", "r_2dof"]


# -- options ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("options, field, words", [
    ({"gravity": "down"}, "gravity", "is not a vector of 3 numbers"),
    ({"gravity": (0, -9.81)}, "gravity", "is not a vector of 3 numbers"),
    ({"gravity": (0, 0, float("nan"))}, "gravity", "is not finite"),
    ({"gravity": (0, 0, float("inf"))}, "gravity", "is not finite"),
    ({"gravity": (0, 0, True)}, "gravity", "is not a number"),
    ({"gravity": (0, 0, "-9.81")}, "gravity", "is not a number"),
    ({"gravity": np.zeros((3, 3))}, "gravity", "is not a vector of 3 numbers"),
    ({"gravity": ([0], [0], [-9.81])}, "gravity", "is not a number"),
    ({"gravity": np.float64(9.81)}, "gravity", "is not a vector of 3 numbers"),
    ({"lock": [("j", 0.0)]}, "lock", "is not a mapping"),
    ({"lock": {"j": float("nan")}}, "lock", "is not finite"),
    ({"lock": {"j": "0.1"}}, "lock", "is not a number"),
    ({"lock": {3: 0.1}}, "lock", "has a key that is not a joint name"),
    ({"lock": {"nope": 0.1}}, "lock", "cannot lock joint 'nope'"),
    ({"lock": {"j": 0.1}}, "lock", "cannot lock joint 'j'"),  # on the chain
    ({"snap_tol": -1e-3}, "snap_tol", "is out of range"),
    ({"snap_tol": 0.5}, "snap_tol", "is out of range"),
    ({"snap_tol": float("nan")}, "snap_tol", "is not finite"),
    ({"snap_tol": "0.01"}, "snap_tol", "is not a number"),
    ({"snap_tol": True}, "snap_tol", "is not a number"),
    ({"base": 5}, "base", "is not a non-empty string"),
    ({"base": ""}, "base", "is not a non-empty string"),
    ({"base": "zz"}, "base", "no link named 'zz'"),
    ({"tip": ["b"]}, "tip", "is not a non-empty string"),
    ({"tip": "zz"}, "tip", "no link named 'zz'"),
    ({"missing_inertial": "maybe"}, "missing_inertial", "is not 'error' or 'zero'"),
    ({"missing_inertial": None}, "missing_inertial", "is not 'error' or 'zero'"),
    ({"inertia_check": "none"}, "inertia_check", "is not 'physical' or 'psd'"),
    ({"name": "1abc"}, "name", "is not an identifier"),
    ({"name": "int"}, "name", "is a C or Python keyword"),
    ({"name": "_x"}, "name", "starting with '_'"),
    ({"name": "a" * (MAX_NAME + 1)}, "name", f"is longer than {MAX_NAME} characters"),
    ({"name": 5}, "name", "is not an identifier"),
    ({"source": 5}, "source", "is not a non-empty string"),
])
def test_every_option_is_checked(options, field, words):
    with pytest.raises(ModelError) as info:
        load_urdf(mini(), **options)
    assert info.value.field == field and words in str(info.value), str(info.value)
    if not words.startswith(("no link", "cannot lock")):  # those two are checked against the document
        assert f"load_urdf option '{field}'" in str(info.value)


def test_valid_options_are_taken_exactly():
    robot = load_urdf(mini(), gravity=np.array([0.0, 0.0, -9.81]), snap_tol=0, name="arm", base="a", tip="b",
                      source="mine.urdf")
    assert [str(g) for g in robot.gravity] == ["0", "0", "-981/100"] and robot.name == "arm"
    assert "mine.urdf" in robot.source
    assert load_urdf(mini(), gravity=[0, 0, -10]).gravity == (0, 0, -10)


# -- numbers and inertia ---------------------------------------------------------------------------
@pytest.mark.parametrize("origin, words", [
    ('xyz="1 2"', "attribute 'xyz' has 2 values"),
    ('xyz="0 0 nan"', "attribute 'xyz' is not finite"),
    ('xyz="0 0 inf"', "attribute 'xyz' is not finite"),
    ('xyz="0 0 -Infinity"', "attribute 'xyz' is not finite"),
    ('xyz="0 0 1e400"', "attribute 'xyz' is not finite"),
    ('xyz="0 0 0x10"', "attribute 'xyz' is not numeric"),
    ('xyz="0 0 1_0"', "attribute 'xyz' is not numeric"),
    ('xyz="0 0 ١"', "attribute 'xyz' is not numeric"),  # a digit float() would take
    (f'xyz="0 0 {"1" * 100}"', "attribute 'xyz' has a number of 100 characters"),
    (f'xyz="0 0 {"1" * 2_000_000}"', "attribute 'xyz' has a number of 2000000 characters"),
    (f'xyz="0 0 {"1" * 2_000_000}x"', "attribute 'xyz' has a number of 2000001 characters"),
    ('rpy="0 0"', "attribute 'rpy' has 2 values"),
])
def test_malformed_numbers_are_errors_at_their_line(origin, words):
    with pytest.raises(ModelError) as info:
        load_urdf(mini(origin=origin))
    text = str(info.value)
    assert "<origin> at line 3" in text and words in text and info.value.field in ("xyz", "rpy"), text
    assert "expected" in text and len(text) < 600  # the value is clipped


@pytest.mark.parametrize("urdf, words, line", [
    (mini(mass='value="-0.5"'), "negative mass", 6),
    (mini(mass='value="1e999"'), "attribute 'value' is not finite", 6),
    (mini(mass='value="heavy"'), "attribute 'value' is not numeric", 6),
    (mini(inertia=INERTIA.format(1, 1, -1)), "inertia is not positive semi-definite", 7),
    (mini(inertia=INERTIA.format(1, 1, 3)), "violate the triangle inequality", 7),
    (mini(inertia=INERTIA.format("nan", 1, 1)), "attribute 'ixx' is not finite", 7),
    (mini(limit='lower="1" upper="-1"'), "lower limit not below upper limit", 4),
    (mini(axis='xyz="0 0 0"'), "zero joint axis", 4),
])
def test_bad_inertial_data_is_an_error_at_its_line(urdf, words, line):
    with pytest.raises(ModelError) as info:
        load_urdf(urdf)
    assert words in str(info.value) and f"at line {line}" in str(info.value), str(info.value)


def test_inertia_on_the_boundary_within_rounding_is_accepted_and_psd_opts_out():
    plate = mini(inertia=INERTIA.format("0.0833", "0.0833", "0.1667"))  # 1/12, 1/12, 1/6 written to 4 digits
    assert load_urdf(plate).joints[0].inertia.mass == 1
    rod = mini(inertia=INERTIA.format(1, 1, 3))
    assert load_urdf(rod, inertia_check="psd").dof == 1
    with pytest.raises(ModelError, match="not positive semi-definite"):
        load_urdf(mini(inertia=INERTIA.format(1, 1, -1)), inertia_check="psd")


def test_builtin_urdfs_still_load():
    for name, tip in (("ur5", "tool0"), ("panda", "panda_hand_tcp")):
        text = (files("kinegen.robots") / f"{name}.urdf").read_text(encoding="utf-8")
        robot = load_urdf(text, tip=tip)
        assert robot.dof == {"ur5": 6, "panda": 7}[name] and robot.name == name
