"""Forward-dynamics simulation: integrate qdd = M^-1 (tau - C qd - g) with scipy's solve_ivp."""
from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import SingularError
from ..ik.common import kernels_for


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

    ``tau`` gives the joint torques: a function of time ``tau(t)``, a feedback law
    ``tau(t, q, qd)``, or a constant array. The state is [q; qd]; the right-hand side is the
    generated ``forward_dynamics`` kernel (LDL^T solve).
    """
    from scipy.integrate import solve_ivp

    k = kernels_for(robot, backend=backend, params=params)
    if "forward_dynamics" not in k.quantities:
        raise SingularError(f"robot '{k.robot.name}' has no forward dynamics (its mass matrix is singular)")
    n = k.dof
    q0, qd0 = np.asarray(q0, dtype=float), np.asarray(qd0, dtype=float)
    if q0.shape != (n,) or qd0.shape != (n,):
        raise ValueError(f"q0 and qd0 must have shape ({n},); got {q0.shape} and {qd0.shape}")
    torque = _torque_law(tau, n)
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


def _torque_law(tau, n: int):
    """tau(t, q, qd) from a constant, a function of t, or a function of (t, q, qd)."""
    if not callable(tau):
        value = np.asarray(tau, dtype=float)
        if value.shape != (n,):
            raise ValueError(f"constant torques must have shape ({n},); got {value.shape}")
        return lambda t, q, qd: value
    try:
        params = [p for p in inspect.signature(tau).parameters.values()
                  if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD) and p.default is p.empty]
        takes_state = len(params) >= 3 or any(p.kind == p.VAR_POSITIONAL
                                              for p in inspect.signature(tau).parameters.values())
    except (TypeError, ValueError):  # builtins without a signature: assume tau(t)
        takes_state = False
    return tau if takes_state else (lambda t, q, qd: tau(t))
