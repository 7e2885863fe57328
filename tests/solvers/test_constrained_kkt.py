"""The generic KKT solver (kinegen.solvers.constrained) on random SPD systems, single and batched."""
import numpy as np
import pytest

from kinegen.errors import ShapeError, SingularError
from kinegen.solvers.constrained import impact_map, kkt_forward_dynamics, kkt_inverse_dynamics


def _system(rng, batch=(), n=5, m=2):
    X = rng.normal(size=batch + (n, n))
    M = X @ np.swapaxes(X, -1, -2) + n * np.eye(n)
    return M, rng.normal(size=batch + (n,)), rng.normal(size=batch + (n,)), rng.normal(size=batch + (m, n)), \
        rng.normal(size=batch + (m,))


@pytest.mark.parametrize("batch", [(), (4,), (2, 3)])
def test_kkt_forward_dynamics_satisfies_both_equations(batch):
    rng = np.random.default_rng(1)
    M, h, tau, A, gamma = _system(rng, batch)
    qdd, lam = kkt_forward_dynamics(M, h, tau, A, gamma)
    assert qdd.shape == batch + (5,) and lam.shape == batch + (2,)
    lhs = np.einsum("...ij,...j->...i", M, qdd) + h
    rhs = tau + np.einsum("...ji,...j->...i", A, lam)
    assert np.abs(lhs - rhs).max() < 1e-10
    assert np.abs(np.einsum("...ij,...j->...i", A, qdd) - gamma).max() < 1e-10


def test_kkt_inverse_dynamics_round_trip_and_passive_joints():
    rng = np.random.default_rng(2)
    M, h, tau, A, gamma = _system(rng)
    qdd, lam = kkt_forward_dynamics(M, h, tau, A, gamma)
    tau2, lam2 = kkt_inverse_dynamics(M, h, qdd, A)
    assert np.abs(M @ qdd + h - tau2 - A.T @ lam2).max() < 1e-10 and abs(A @ tau2).max() < 1e-10
    passive = np.array([False, True, False, True, False])
    tau3, lam3 = kkt_inverse_dynamics(M, h, qdd, A, tau_free=passive)
    assert np.abs(tau3[passive]).max() < 1e-10
    assert np.abs(M @ qdd + h - tau3 - A.T @ lam3).max() < 1e-10


def test_impact_map_restitution():
    rng = np.random.default_rng(3)
    M, _, qd, A, _ = _system(rng, (6,))
    for e in (0.0, 0.5, 1.0):
        qp, impulse = impact_map(M, A, qd, e)
        Aqm, Aqp = (np.einsum("...ij,...j->...i", A, v) for v in (qd, qp))
        assert np.abs(Aqp + e * Aqm).max() < 1e-10
        assert np.abs(np.einsum("...ij,...j->...i", M, qp - qd) - np.einsum("...ji,...j->...i", A, impulse)).max() < 1e-10
    qp, _ = impact_map(M, A, qd, 1.0)
    energy = lambda v: 0.5 * np.einsum("...i,...ij,...j->...", v, M, v)
    assert np.abs(energy(qp) - energy(qd)).max() < 1e-10 * energy(qd).max()
    qp, _ = impact_map(M, A, qd, 0.0)
    assert (energy(qp) <= energy(qd) + 1e-12).all()


def test_bad_inputs_are_named_errors():
    rng = np.random.default_rng(4)
    M, h, tau, A, gamma = _system(rng)
    with pytest.raises(ShapeError):
        kkt_forward_dynamics(M, h[:3], tau, A, gamma)
    with pytest.raises(SingularError):
        kkt_forward_dynamics(M, h, tau, np.vstack([A[0], A[0]]), gamma)
    with pytest.raises(SingularError):
        kkt_forward_dynamics(-M, h, tau, A, gamma)
    with pytest.raises(ValueError):
        impact_map(M, A, h, 1.5)
