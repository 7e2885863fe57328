import pytest

import kinegen
from kinegen.errors import ModelError
from kinegen.kind import builtin_names, parse_robot
from kinegen.stewart import Platform

from platforms import platform_text, random_platform

BASE = [[9.7, 9.1, 0], [12.76, 3.9, 0], [3, -13, 0], [-3, -13, 0], [-12.76, 3.9, 0], [-9.7, 9.1, 0]]
PLAT = [[0, 7.3, 0]] * 2 + [[4.822, -5.480722, 0]] * 2 + [[-4.822, -5.480722, 0]] * 2


def test_builtin_tssm_is_table_one(tssm):
    assert isinstance(tssm, Platform) and tssm.name in builtin_names("gough-stewart")
    assert "tssm_merlet" not in builtin_names("serial")
    assert tssm.pairs == ((0, 1), (2, 3), (4, 5)) and tssm.architecture == "3-6 (TSSM)"
    assert tssm.base.tolist() == [[float(v) for v in r] for r in BASE]
    assert tssm.platform.tolist() == [[float(v) for v in r] for r in PLAT]
    assert tssm.length_unit == "cm" and tssm.leg_limits == (30.0, 60.0)
    assert tssm.nominal_euler == (0, 0, 40, 0, 12, 0)


def test_six_six_platform_has_no_pairs():
    p = random_platform(3, paired=False)
    assert p.pairs is None and p.architecture == "6-6 (SSM)"


def test_fingerprint_follows_geometry():
    a = parse_robot(platform_text(BASE, PLAT, "a"))
    b = parse_robot(platform_text(BASE, PLAT, "a"))
    moved = [r[:] for r in BASE]
    moved[0] = [9.8, 9.1, 0]
    c = parse_robot(platform_text(moved, PLAT, "a"))
    assert a.fingerprint == b.fingerprint != c.fingerprint


@pytest.mark.parametrize("text, field", [
    (platform_text(BASE[:5], PLAT[:5]), "legs"),
    (platform_text(BASE, PLAT).replace("[[legs]]\nbase = [9.7", "[[legs]]\nbasis = [9.7", 1), "legs[1].basis"),
    (platform_text(BASE, PLAT).replace("base = [9.7, 9.1, 0.0]", "base = [9.7, 9.1]"), "legs[1].base"),
    (platform_text(BASE, PLAT).replace("base = [9.7, 9.1, 0.0]", 'base = [9.7, "x", 0]'), "legs[1].base[1]"),
    (platform_text([BASE[0]] * 2 + BASE[2:], PLAT), "legs[2].base"),
    (platform_text(BASE, [[0, 0, 0]] * 3 + [[1, 0, 0]] * 3), "legs"),
    (platform_text(BASE, PLAT, limits=(40, 30)), "leg_limits"),
    (platform_text(BASE, PLAT, extra='euler = "zyz"\n'), "euler"),
    (platform_text(BASE, PLAT).replace("nominal_euler = [0, 0, 40, 0, 12, 0]\n", ""), "nominal_euler"),
    (platform_text(BASE, PLAT).replace('kind = "gough-stewart"', 'kind = "delta"'), "kind"),
])
def test_bad_platform_files_name_the_field(text, field):
    with pytest.raises(ModelError) as info:
        parse_robot(text, source="bad.toml")
    assert info.value.field == field and "bad.toml" in str(info.value)


def test_serial_robot_functions_refuse_a_platform(tssm):
    with pytest.raises(kinegen.errors.KinegenError):
        kinegen.stewart.forward("puma560", [40] * 6, method="all")
