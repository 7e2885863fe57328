"""The regressor, the base parameters (grouping rules vs Gautier's QR) and the base-parameter inverse
dynamics, against the Newton–Euler kernels and the plain-NumPy reference."""
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import kinegen
from kinegen.identification import base_parameters, inertial_data, standard_parameters
from kinegen.identification.base import stacked_regressor
from kinegen.model import numeric_chain
from kinegen.reference import dynamics as rd

from helpers import relative_error

DATA = Path(__file__).resolve().parents[1] / "data"
ROBOTS = ["puma560", "planar2r", "panda", "ur5", str(DATA / "mixed_modified.toml"),
          str(DATA / "puma560_paul_schaffa.toml")]
KERNELS = ["rnea", "regressor", "regressor_base", "rnea_base"]


@pytest.fixture(scope="module", params=ROBOTS, ids=lambda p: Path(p).stem)
def arm(request):
    robot = kinegen.robot(request.param)
    return robot, base_parameters(robot, backend="numpy"), {
        b: kinegen.load(robot, backend=b, kernels=KERNELS) for b in ("c", "numpy")}


def _states(rng, n, samples=8):
    return rng.uniform(-2, 2, (3, samples, n))


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_regressor_times_standard_parameters_is_the_inverse_dynamics(arm, backend, rng):
    robot, bp, kernels = arm
    k = kernels[backend]
    q, qd, qdd = _states(rng, robot.dof)
    pi = standard_parameters(robot)
    chain = numeric_chain(robot)
    ref = np.array([rd.rnea(chain, chain.masses, chain.inertias, *x, chain.gravity) for x in zip(q, qd, qdd)])
    assert relative_error(k.regressor(q, qd, qdd) @ pi, ref) < 1e-10
    assert relative_error(k.regressor_base(q, qd, qdd) @ bp.values(), ref) < 1e-10
    beta = np.tile(bp.values(), (q.shape[0], 1))
    assert relative_error(k.rnea_base(q, qd, qdd, beta), ref) < 1e-10
    assert np.array_equal(k.rnea_base(q, qd, qdd, bp.values()), k.rnea_base(q, qd, qdd, beta))  # one beta, broadcast
    one = k.regressor(q[0], qd[0], qdd[0])
    assert one.shape == (robot.dof, len(bp.standard)) and np.allclose(one, k.regressor(q, qd, qdd)[0], rtol=0, atol=1e-12)


def test_base_parameters_hold_for_any_standard_parameters(arm, rng):
    """Y pi = Y_b (K pi) for random pi, not just the file's data: K is the grouping, not a fit."""
    robot, bp, kernels = arm
    k = kernels["numpy"]
    q, qd, qdd = _states(rng, robot.dof)
    pi = rng.normal(size=len(bp.standard))
    assert relative_error(k.regressor_base(q, qd, qdd) @ (bp.matrix @ pi), k.regressor(q, qd, qdd) @ pi) < 1e-10


def test_grouping_and_qr_agree_on_count_and_column_space(arm, rng):
    robot, bp, _ = arm
    assert bp.count == bp.qr.rank
    assert np.linalg.matrix_rank(np.vstack([bp.matrix, bp.qr.matrix]), tol=1e-7) == bp.count
    # the count does not depend on the random states
    w = stacked_regressor(robot, *rng.uniform(-3, 3, (3, 60, robot.dof)), backend="numpy")
    scale = np.linalg.norm(w, axis=0)
    keep = scale > 1e-10 * scale.max()
    assert np.linalg.matrix_rank(w[:, keep] / scale[keep], tol=1e-8) == bp.count
    # K's rows are the expressions' coefficients
    symbols = [sp.Symbol(n, real=True) for n in bp.standard]
    first = bp.expressions[0].xreplace(robot.param_values)
    assert np.allclose([float(first.diff(s)) for s in symbols], bp.matrix[0], rtol=0, atol=1e-12)


def test_puma560_base_parameters_by_name():
    bp = base_parameters("puma560")
    assert bp.count == 36
    assert set(bp.no_effect) == {"XX1", "XY1", "XZ1", "YZ1", "ZZ1", "MX1", "MY1", "MZ1", "M1"}
    table = dict(zip(bp.names, bp.expressions))
    a2, M3, MX2 = (sp.Symbol(n, real=True) for n in ("a2", "M3", "MX2"))
    # ZZ2R gathers the masses beyond joint 2 at a2 (standard DH: frame 2 is at the elbow)
    assert table["ZZ2R"].coeff(M3) == a2 ** 2 and table["ZZ2R"].coeff(MX2) == 2 * a2
    assert "ZZ6" in table and "M6" not in bp.names


def test_inertial_data_round_trip():
    robot = kinegen.robot("puma560")
    pi = standard_parameters(robot)
    for link, j in zip(inertial_data(robot, pi), robot.joints):
        assert np.isclose(link["mass"], float(j.inertia.mass))
        if link["com"] is not None:
            assert np.allclose(link["com"], [float(x) for x in j.inertia.com], atol=1e-12)
            assert np.allclose(link["inertia"], [float(x) for x in j.inertia.inertia], atol=1e-12)


FRICTION_ARM = """
name = "arm2f"
convention = "modified"
friction = ["Ia", "Fv", "Fc", "Fo"]
[[joints]]
type = "R"
alpha = 0
a = 0
d = 0
mass = 2.0
com = [0.2, 0.01, 0.0]
inertia = [0.01, 0.02, 0.03, 0.001, 0.0, 0.0]
motor_inertia = 2e-4
gear_ratio = 50
viscous = 1e-3
coulomb = [0.4, -0.3]
[[joints]]
type = "R"
alpha = "pi/2"
a = 0.5
d = 0.1
mass = 1.0
com = [0.25, 0.0, 0.02]
inertia = [0.005, 0.01, 0.012, 0.0, 0.0, 0.0]
motor_inertia = 1e-4
gear_ratio = -30
viscous = 2e-3
coulomb = [0.2, -0.25]
"""


def test_friction_and_drive_columns_match_actuator_torques(tmp_path, rng):
    path = tmp_path / "arm2f.toml"
    path.write_text(FRICTION_ARM)
    robot = kinegen.robot(path)
    assert robot.friction == ("Ia", "Fv", "Fc", "Fo")
    k = kinegen.load(robot, backend="numpy", kernels=["regressor", "regressor_base", "rnea_base", "actuator_torques"])
    q, qd, qdd = _states(rng, 2)
    pi = standard_parameters(robot)
    assert k.regressor(q, qd, qdd).shape == (8, 2, 28)
    assert relative_error(k.regressor(q, qd, qdd) @ pi, k.actuator_torques(q, qd, qdd)) < 1e-10
    bp = base_parameters(robot, backend="numpy")
    assert bp.count == bp.qr.rank
    # Ia1 has the column qdd1, as ZZ1R does: folded into it
    assert any(f.startswith("Ia1") for f in bp.folded) and "Ia1" not in bp.names
    assert relative_error(k.rnea_base(q, qd, qdd, np.tile(bp.values(), (8, 1))), k.actuator_torques(q, qd, qdd)) < 1e-10


def test_friction_field_is_validated(tmp_path):
    from kinegen.errors import ModelError
    path = tmp_path / "bad.toml"
    path.write_text(FRICTION_ARM.replace('"Fo"]', '"Fx"]'))
    with pytest.raises(ModelError, match="friction.*Fx"):
        kinegen.robot(path)


def test_rnea_base_counts_are_reported():
    c = kinegen.count("puma560", "rnea_base", numeric=True)
    assert c.mul > 0 and c.add > 0
    assert kinegen.count("puma560", "regressor_base", numeric=True).mul < kinegen.count("puma560", "regressor", numeric=True).mul


def test_rx90_counts_below_opensymoro():
    """OpenSYMORO 0.2.1's customized Newton-Euler for the RX-90 in standard parameters (its repository's
    Robots/RX90/RX90_idm.txt) counts 325 Mu / 276 Ad once its friction, drive-inertia and tip-wrench terms
    and two unused lines are removed, and it has no gravity term; kinegen's, with gravity and general
    inertial data on the same symbolic geometry, and in the 36 base parameters, stays below."""
    robot = kinegen.robot(DATA / "rx90.toml")
    for c in (kinegen.count(robot, "rnea"), kinegen.count(robot, "rnea_base", numeric=True)):
        assert c.mul < 325 and c.add < 276


def test_against_pinocchio_regressor_rank():
    """Pinocchio's joint-torque regressor of the same URDF has the rank kinegen counts."""
    pin = pytest.importorskip("pinocchio")
    import xml.etree.ElementTree as ET
    urdf = Path(kinegen.__file__).parent / "robots" / "panda.urdf"
    root = ET.fromstring(urdf.read_text())
    for el in list(root):
        if "finger" in el.get("name", ""):
            root.remove(el)
    model = pin.buildModelFromXML(ET.tostring(root, encoding="unicode"))
    data = model.createData()
    rng = np.random.default_rng(3)
    rows = [pin.computeJointTorqueRegressor(model, data, *rng.uniform(-2, 2, (3, model.nq))) for _ in range(40)]
    w = np.vstack(rows)
    scale = np.linalg.norm(w, axis=0)
    keep = scale > 1e-10 * scale.max()
    rank = np.linalg.matrix_rank(w[:, keep] / scale[keep], tol=1e-8)
    robot = kinegen.robot(urdf, base="panda_link0", tip="panda_hand_tcp")
    assert rank == base_parameters(robot, backend="numpy").count == 43
