"""Dynamics along a planned motion (PUMA report Section 4): torques by ``rnea``, kinetic energy,
equivalent inertia, and the round trip through ``kinegen.simulate``."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..ik.common import kernels_for
from ..solvers import simulate
from .planning import Profile


@dataclass(frozen=True)
class Loads:
    """Along the sampled times t: joint torques (m, dof), kinetic energy (m,), equivalent inertia (m, dof)."""
    t: np.ndarray
    tau: np.ndarray
    kinetic_energy: np.ndarray
    equivalent_inertia: np.ndarray


def loads(robot, motion: Profile, n: int = 200, backend: str = "c") -> Loads:
    k = kernels_for(robot, backend)
    t = motion.times(n)
    q, qd, qdd, _ = motion(t)
    return Loads(t, k.rnea(q, qd, qdd), k.kinetic_energy(q, qd)[:, 0], k.equivalent_inertia(q))


@dataclass(frozen=True)
class Tracking:
    """Open-loop replay: the profile's rnea torques integrated by forward dynamics; the largest
    joint error |q_sim − q_plan| (rad) and the number of right-hand-side evaluations it took."""
    t: np.ndarray
    q: np.ndarray
    error: float
    evaluations: int


def replay(robot, motion: Profile, n: int = 200, rtol: float = 1e-8, atol: float = 1e-10,
           backend: str = "c", *, samples: int | None = None, method: str = "DOP853",
           max_step: float = np.inf) -> Tracking:
    """Feed τ(t) = rnea(q(t), q̇(t), q̈(t)) of the profile to ``kinegen.simulate`` from rest; the
    tracking error measures how well the integrator follows the profile (smoother profiles, whose
    accelerations have no jumps, are followed more accurately at the same tolerances).

    ``samples``: τ is computed at ``samples`` intervals of [0, T] only and interpolated linearly
    in between, as the PUMA report's replay does ("actions discretization" 221 intervals, MATLAB's
    ODE45 with a 0.001 s step: ``samples=221, method="RK45", rtol=1e-3, atol=1e-6,
    max_step=1e-3``, see :func:`report_settings`); None evaluates τ exactly at every step."""
    k = kernels_for(robot, backend)
    if samples is None:
        def tau(t):
            q, qd, qdd, _ = motion(t)
            return k.rnea(q, qd, qdd)
    else:
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise ValueError(f"samples must be a positive integer; got {samples!r}")
        grid = np.linspace(0.0, motion.T, samples + 1)
        table = k.rnea(*motion(grid)[:3])
        tau = lambda t: np.array([np.interp(t, grid, table[:, j]) for j in range(table.shape[1])])
    t = motion.times(n)
    sim = simulate(k, tau, motion.q0, np.zeros_like(motion.q0), (0.0, motion.T), t_eval=t,
                   rtol=rtol, atol=atol, backend=backend, method=method, max_step=max_step)
    plan = motion(sim.t)[0]
    return Tracking(sim.t, sim.q, float(np.abs(sim.q - plan).max()), int(getattr(sim, "nfev", 0)))


def report_settings() -> dict:
    """The PUMA report's replay (Section 4.3.2): torques on 221 intervals, MATLAB ODE45 (SciPy's
    RK45, the same Dormand–Prince 5(4) pair) at MATLAB's default tolerances and a 0.001 s step."""
    return {"samples": 221, "method": "RK45", "rtol": 1e-3, "atol": 1e-6, "max_step": 1e-3}
