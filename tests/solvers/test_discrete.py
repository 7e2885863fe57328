"""Discrete dynamics x+ = f(x, u, dt) (semi-implicit Euler, RK4) and their Jacobians; the iLQR example."""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

import kinegen
from kinegen.solvers import discrete

from helpers import relative_error

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module", params=["planar2r", "puma560"])
def kernels(request):
    return kinegen.load(request.param, backend="numpy", kernels=["forward_dynamics_derivatives", "forward_dynamics"])


def central(f, x, h=1e-6):
    return np.stack([(f(x + e) - f(x - e)) / (2 * h) for e in np.eye(x.size) * h], axis=-1)


@pytest.mark.parametrize("name", ["euler", "rk4"])
def test_step_jacobians_match_central_differences(kernels, name, rng):
    step = discrete.INTEGRATORS[name]
    n, dt = kernels.dof, 0.01
    for x, u in zip(rng.uniform(-1, 1, (3, 2 * n)), rng.uniform(-5, 5, (3, n))):
        s = step(kernels, x, u, dt)
        assert s.x.shape == (2 * n,) and s.A.shape == (2 * n, 2 * n) and s.B.shape == (2 * n, n)
        assert relative_error(s.A, central(lambda y: step(kernels, y, u, dt).x, x)) < 1e-6
        assert relative_error(s.B, central(lambda v: step(kernels, x, v, dt).x, u)) < 1e-6


def test_steps_follow_the_forward_dynamics(kernels, rng):
    n, dt = kernels.dof, 1e-4
    x, u = rng.uniform(-1, 1, 2 * n), rng.uniform(-1, 1, n)
    qdd = kernels.forward_dynamics(x[:n], x[n:], u)
    e = discrete.euler_step(kernels, x, u, dt).x
    assert np.allclose(e[n:], x[n:] + dt * qdd) and np.allclose(e[:n], x[:n] + dt * e[n:])
    # one RK4 step against ten of a tenth (local error O(dt^5)); Euler's local error is O(dt^2)
    r = discrete.rk4_step(kernels, x, u, dt).x
    fine = x
    for _ in range(10):
        fine = discrete.rk4_step(kernels, fine, u, dt / 10).x
    assert relative_error(r, fine) < 1e-10
    error = lambda h: np.abs(discrete.euler_step(kernels, x, u, h).x - discrete.rk4_step(kernels, x, u, h).x).max()
    assert 3.0 < error(dt) / error(dt / 2) < 5.0


def test_batches(kernels, rng):
    n = kernels.dof
    xs, us = rng.uniform(-1, 1, (4, 2 * n)), rng.uniform(-5, 5, (4, n))
    for step in discrete.INTEGRATORS.values():
        batch = step(kernels, xs, us, 0.01)
        for i in range(4):
            one = step(kernels, xs[i], us[i], 0.01)
            assert np.allclose(batch.x[i], one.x, rtol=0, atol=1e-13)
            assert np.allclose(batch.A[i], one.A, rtol=0, atol=1e-12)
            assert np.allclose(batch.B[i], one.B, rtol=0, atol=1e-12)


def test_kernel_set_without_the_derivatives_is_refused():
    k = kinegen.load("planar2r", backend="numpy", kernels=["forward_dynamics"])
    with pytest.raises(ValueError, match="forward_dynamics_derivatives"):
        discrete.euler_step(k, np.zeros(4), np.zeros(2), 0.01)


def test_ilqr_example_decreases_the_cost():
    spec = importlib.util.spec_from_file_location("ilqr_example", ROOT / "examples" / "ilqr_puma560.py")
    ex = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = ex  # dataclasses look their module up there
    spec.loader.exec_module(ex)
    p, us = ex.puma_problem("planar2r", backend="numpy", steps=30)
    xs, us, costs = ex.ilqr(p, us, iterations=8)
    assert all(b <= a for a, b in zip(costs, costs[1:]))
    assert costs[-1] < 0.05 * costs[0]
    T = p.k.fk(xs[-1, :2])
    assert np.linalg.norm(T[:3, 3] - p.target[:3, 3]) < 0.02
