"""Forward-dynamics simulation: integrate qdd = M^-1 (tau - C qd - g) with scipy's solve_ivp."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import SingularError


@dataclass(frozen=True)
class Simulation:
    """Joint trajectories at the solver's (or the requested) times: t (m,), q and qd (m, dof)."""
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    success: bool
    message: str
    nfev: int
    solution: object  # scipy's OdeResult (dense output when asked for)


def simulate(robot, tau: Callable[[float, np.ndarray, np.ndarray], np.ndarray] | np.ndarray,
             q0, qd0, t_span: tuple[float, float], *, backend: str = "c", params=None,
             method: str = "DOP853", rtol: float = 1e-10, atol: float = 1e-12, t_eval=None,
             **solver_options) -> Simulation:
    """``kinegen.simulate``: integrate the robot's forward dynamics from (q0, qd0) over ``t_span``.

    ``tau(t, q, qd)`` gives the joint torques (a constant array is accepted too). The state is
    [q; qd]; the right-hand side is the generated ``forward_dynamics`` kernel (LDL^T solve).
    """
    from scipy.integrate import solve_ivp

    from ..build import load
    k = load(robot, backend=backend, params=params)
    if "forward_dynamics" not in k.quantities:
        raise SingularError(f"robot '{k.robot.name}' has no forward dynamics (its mass matrix is singular)")
    n = k.dof
    q0, qd0 = np.asarray(q0, dtype=float), np.asarray(qd0, dtype=float)
    if q0.shape != (n,) or qd0.shape != (n,):
        raise ValueError(f"q0 and qd0 must have shape ({n},); got {q0.shape} and {qd0.shape}")
    torque = (lambda t, q, qd: tau) if not callable(tau) else tau
    fd = k.forward_dynamics

    def rhs(t, x):
        q, qd = x[:n], x[n:]
        qdd = fd(np.ascontiguousarray(q), np.ascontiguousarray(qd), np.asarray(torque(t, q, qd), dtype=float))
        if not np.all(np.isfinite(qdd)):
            raise SingularError(f"t = {t:.6g}: forward dynamics gave non-finite accelerations at q = {q}")
        return np.concatenate([qd, qdd])

    sol = solve_ivp(rhs, t_span, np.concatenate([q0, qd0]), method=method, rtol=rtol, atol=atol,
                    t_eval=t_eval, **solver_options)
    return Simulation(sol.t, sol.y[:n].T, sol.y[n:].T, bool(sol.success), str(sol.message), int(sol.nfev), sol)
