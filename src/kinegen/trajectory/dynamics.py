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
           backend: str = "c") -> Tracking:
    """Feed τ(t) = rnea(q(t), q̇(t), q̈(t)) of the profile to ``kinegen.simulate`` from rest; the
    tracking error measures how well the integrator follows the profile (smoother profiles, whose
    accelerations have no jumps, are followed more accurately at the same tolerances)."""
    k = kernels_for(robot, backend)

    def tau(t):
        q, qd, qdd, _ = motion(t)
        return k.rnea(q, qd, qdd)

    t = motion.times(n)
    sim = simulate(k.robot, tau, motion.q0, np.zeros_like(motion.q0), (0.0, motion.T), t_eval=t,
                   rtol=rtol, atol=atol, backend=backend)
    plan = motion(sim.t)[0]
    return Tracking(sim.t, sim.q, float(np.abs(sim.q - plan).max()), int(getattr(sim, "nfev", 0)))
