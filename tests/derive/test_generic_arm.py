"""Arms with no special structure (issue #22): every twist, length and offset generic, so det J has
no cheap factored form. The full load completes, every kernel matches the plain-NumPy reference,
jacobian_det (a straight-line program) matches numpy.linalg.det of the reference Jacobian, and
singularities says that no closed-form factorization was found instead of running forever."""
from pathlib import Path

import numpy as np
import pytest

import kinegen
from kinegen import reference
from kinegen.derive import budget
from kinegen.derive.singular import determinant_factors
from kinegen.kind import kind_of
from kinegen.model import numeric_chain
from kinegen.pipeline import derive
from kinegen.reference import differential as rdiff
from kinegen.reference import dynamics as rdyn

from helpers import relative_error

DATA = Path(__file__).resolve().parents[1] / "data"
ARMS = ["generic6r", "generic7r"]


@pytest.fixture(scope="module", params=ARMS)
def arm(request):
    robot = kinegen.robot(DATA / f"{request.param}.toml")
    return robot, kinegen.load(robot), numeric_chain(robot)


def test_every_default_kernel_is_built(arm):
    robot, k, _ = arm
    assert k.quantities == kind_of(robot).selection(robot)
    assert ("jacobian_det" in k.quantities) == (robot.dof == 6)


def test_kinematics_match_the_reference(arm, rng):
    robot, k, ch = arm
    n = robot.dof
    link, x = ch.points[0]
    for q, qd, qdd in rng.uniform(-1.5, 1.5, (3, 3, n)):
        assert relative_error(k.fk(q), reference.fk(ch, q)) < 1e-12
        assert relative_error(k.link_transforms(q), reference.link_transforms(ch, q)) < 1e-12
        assert relative_error(k.points(q), reference.points(ch, q)) < 1e-12
        assert relative_error(k.star_matrices(q), rdiff.star_matrices(ch, q)) < 1e-12
        assert relative_error(k.star_rates(q, qd), rdiff.star_rates(ch, q, qd)) < 1e-12
        assert relative_error(k.jacobian(q), rdiff.jacobian(ch, q, n, np.zeros(3))) < 1e-8
        assert relative_error(k.point_jacobians(q)[0], rdiff.jacobian(ch, q, link, x)) < 1e-8
        lj, lv, la = k.link_jacobians(q), k.link_velocities(q, qd), k.link_accelerations(q, qd, qdd)
        for m in range(n):
            assert relative_error(lj[m], rdiff.jacobian(ch, q, m + 1, np.zeros(3))) < 1e-8
            v, w, a, alpha = rdiff.motion(ch, q, qd, qdd, m + 1, np.zeros(3))
            assert relative_error(lv[m], np.r_[v, w]) < 1e-8 and relative_error(la[m], np.r_[a, alpha]) < 1e-8
        v, _, a, _ = rdiff.motion(ch, q, qd, qdd, link, x)
        assert relative_error(k.point_velocities(q, qd)[0], v) < 1e-8
        assert relative_error(k.point_accelerations(q, qd, qdd)[0], a) < 1e-8
        _, _, a, alpha = rdiff.motion(ch, q, qd, np.zeros(n), n, np.zeros(3))
        assert relative_error(k.jacobian_bias(q, qd), np.r_[a, alpha]) < 1e-8
        wrenches = rng.uniform(-2, 2, (n, 6))
        assert relative_error(k.statics(q, wrenches), rdiff.statics(ch, q, wrenches)) < 1e-8
        assert relative_error(k.statics_virtual_work(q, wrenches), k.statics(q, wrenches)) < 1e-12


def test_dynamics_match_the_reference(arm, rng):
    robot, k, ch = arm
    n = robot.dof
    zero = np.zeros(n)
    rnea = lambda q, qd, qdd, g=ch.gravity: rdyn.rnea(ch, ch.masses, ch.inertias, q, qd, qdd, g)
    for q, qd, qdd in rng.uniform(-1.5, 1.5, (3, 3, n)):
        tau = rnea(q, qd, qdd)
        for name in ("rnea", "denoc", "rnea_action"):
            assert relative_error(getattr(k, name)(q, qd, qdd), tau) < 1e-10, name
        assert relative_error(k.gravity(q), rnea(q, zero, zero)) < 1e-10
        assert relative_error(k.coriolis(q, qd), rnea(q, qd, zero, np.zeros(3))) < 1e-10
        M = rdyn.mass_matrix(ch, ch.masses, ch.inertias, q)
        assert relative_error(k.mass_matrix(q), M) < 1e-10
        assert relative_error(k.kinetic_energy(q, qd)[0], rdyn.kinetic_energy(ch, ch.masses, ch.inertias, q, qd)) < 1e-10
        assert relative_error(k.link_kinetic_energy(q, qd),
                              rdyn.link_kinetic_energies(ch, ch.masses, ch.inertias, q, qd)) < 1e-10
        assert relative_error(k.equivalent_inertia(q), rdyn.equivalent_inertia(ch, ch.masses, ch.inertias, q)) < 1e-10
        assert relative_error(k.forward_dynamics(q, qd, tau), qdd) < 1e-8
        f = rng.uniform(-2, 2, 6)
        assert relative_error(k.rnea_tool(q, qd, qdd, f), tau + rdiff.jacobian(ch, q, n, np.zeros(3)).T @ f) < 1e-8
        drives = rdyn.drive_torques(ch, qd, qdd)
        assert relative_error(k.drive_torques(qd, qdd), drives) < 1e-12
        assert relative_error(k.actuator_torques(q, qd, qdd), tau + drives) < 1e-10


def test_jacobian_det_is_det_of_the_reference_jacobian(arm, rng):
    robot, k, ch = arm
    if robot.dof != 6:
        pytest.skip("det J is derived for six-joint arms only")
    assert derive(robot, "jacobian_det").meta["form"] == "straight-line"
    for q in rng.uniform(-3, 3, (20, 6)):
        want = np.linalg.det(rdiff.jacobian(ch, q, 6, np.zeros(3)))
        assert k.jacobian_det(q)[0] == pytest.approx(want, rel=1e-7, abs=1e-10)
    params = {"a2": 0.45, "d4": -0.1}  # the straight-line kernel takes the run-time parameters too
    moved = kinegen.load(robot, params=params)
    q = rng.uniform(-3, 3, 6)
    want = np.linalg.det(rdiff.jacobian(numeric_chain(robot, params), q, 6, np.zeros(3)))
    assert moved.jacobian_det(q)[0] == pytest.approx(want, rel=1e-7, abs=1e-10)


def test_singularities_state_that_no_factorization_was_found():
    robot = kinegen.robot(DATA / "generic6r.toml")
    found = kinegen.singularities(robot)
    assert not found.complete and list(found) == []
    assert "no closed-form factorization" in found.statement and "FACTOR_EXPANDED" in found.statement
    assert found.kernel.meta["form"] == "straight-line"
    with pytest.raises(budget.OverBudget, match="generic6r"):
        determinant_factors(robot)


def test_ops_names_the_form_and_why(capsys):
    from kinegen.cli import main
    assert main(["ops", str(DATA / "generic6r.toml"), "--quiet", "--kernels", "jacobian_det"]) == 0
    out = capsys.readouterr().out
    assert "generic6r_jacobian_det: straight-line: no closed-form factorization within budget" in out
