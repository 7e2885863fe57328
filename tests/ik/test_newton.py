"""Newton–Raphson IK (Handbook, seed 003) with analytic and finite-difference Jacobians."""
from pathlib import Path

import numpy as np
import pytest

import kinegen
from kinegen.errors import ShapeError
from kinegen.ik.newton import gauss_jordan_inverse
from kinegen.spatial import wrap

DATA = Path(__file__).resolve().parents[1] / "data"
TDES = np.array([[-0.707106, 0, 0.707106, 12], [0, -1, 0, 12], [0.707106, 0, 0.707106, -12], [0, 0, 0, 1]])
THETA0 = np.radians([24.0, 103.0, 145.0, 215.0, 29.2, 30.0])


@pytest.mark.parametrize("jacobian", ["analytic", "finite-difference"])
def test_the_handbook_run_converges_to_the_projected_target(jacobian):
    res = kinegen.ik.newton("handbook6r", TDES, THETA0, jacobian=jacobian)
    assert res.converged and res.iterations <= 10 and res.residual < 1e-10
    assert 1e-7 < res.target_deviation < 1e-6  # Tdes.dat is rounded to six digits
    target = TDES.copy()
    target[:3, :3] = kinegen.ik.nearest_rotation(TDES[:3, :3])
    assert np.abs(kinegen.load("handbook6r").fk(res.q) - target).max() < 1e-10
    # one of the closed-form branches of the same pose
    sol = kinegen.ik.analytic("handbook6r", target)
    assert np.abs(wrap(sol.q[sol.valid] - res.q)).max(axis=1).min() < 1e-8


@pytest.mark.parametrize("name", ["puma560", "planar2r", str(DATA / "mixed_modified.toml")],
                         ids=lambda p: Path(p).stem)
def test_converges_for_any_serial_robot(name, rng):
    robot = kinegen.robot(name)
    k = kinegen.load(robot)
    for _ in range(3):
        q = rng.uniform(-1.2, 1.2, robot.dof)
        res = kinegen.ik.newton(k, k.fk(q), q + rng.uniform(-0.2, 0.2, robot.dof))
        assert res.converged, res
        assert np.abs(k.fk(res.q) - k.fk(q)).max() < 1e-9


def test_starts_at_a_singularity_and_still_converges():
    k = kinegen.load("puma560")
    q = np.array([0.3, -0.4, 0.2, 0.5, 0.8, -0.3])
    start = q.copy()
    start[4] = 0.0  # wrist lock: J is singular at the start
    res = kinegen.ik.newton(k, k.fk(q), start)
    assert res.converged and np.abs(k.fk(res.q) - k.fk(q)).max() < 1e-9


def test_unreachable_target_reports_no_convergence():
    k = kinegen.load("puma560")
    T = k.fk(np.zeros(6))
    T[:3, 3] = [3.0, 0.0, 0.0]
    res = kinegen.ik.newton(k, T, np.zeros(6), max_iter=30)
    assert not res.converged and res.iterations == 30 and res.residual > 1.0


def test_bad_input():
    with pytest.raises(ShapeError, match="q0"):
        kinegen.ik.newton("puma560", np.eye(4), np.zeros(5))
    with pytest.raises(ShapeError, match="T_desired"):
        kinegen.ik.newton("puma560", np.full((4, 4), np.nan), np.zeros(6))
    with pytest.raises(ValueError, match="jacobian"):
        kinegen.ik.newton("puma560", np.eye(4), np.zeros(6), jacobian="numeric")


def test_the_program_as_printed_never_meets_its_eps_on_its_own_data():
    printed = kinegen.ik.newton_as_printed("handbook6r", TDES, THETA0)
    ours = kinegen.ik.newton("handbook6r", TDES, THETA0, jacobian="finite-difference")
    assert not printed.converged and printed.iterations == 1000 and len(printed.history) == 1001
    # the 12-entry error stalls at the target's own rounding (its rotation is off orthonormal by 7.8e-7)
    assert abs(printed.residual - ours.target_deviation) < 0.05 * ours.target_deviation
    assert np.ptp(printed.history[10:]) < 1e-12 and printed.history[3] < 1e-3
    assert ours.converged and np.abs(printed.q - ours.q).max() < 1e-8
    # the printed elimination is a plain inverse where no pivot vanishes
    A = np.random.default_rng(3).uniform(-1, 1, (6, 6)) + 6 * np.eye(6)
    assert np.abs(gauss_jordan_inverse(A) @ A - np.eye(6)).max() < 1e-12
