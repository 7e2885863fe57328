"""Excitation trajectories for identification: a finite Fourier series per joint (Swevers, Ganseman,
Tukel, De Schutter & Van Brussel 1997, Eq. 8),

    q_i(t) = q0_i + sum_{l=1..H} a_il / (w_f l) sin(w_f l t) - b_il / (w_f l) cos(w_f l t),

periodic with w_f = 2 pi / T, whose coefficients minimize the condition number of the base regressor
stacked over one period, under joint position, velocity and acceleration limits (scipy SLSQP).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import IdentificationError
from ..kind import expect_kind, model_of
from ..model.numeric import joint_limits
from .base import base_parameters, stacked_regressor


@dataclass(frozen=True)
class FourierTrajectory:
    """q0 (N,), a and b (N, H), period T (s): ``evaluate(t)`` gives q, qd, qdd (len(t), N)."""
    q0: np.ndarray
    a: np.ndarray
    b: np.ndarray
    period: float

    @property
    def harmonics(self) -> int:
        return self.a.shape[1]

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=float).reshape(-1)
        wf = 2 * np.pi / self.period
        wl = wf * np.arange(1, self.harmonics + 1)  # (H,)
        s, c = np.sin(np.outer(t, wl)), np.cos(np.outer(t, wl))  # (m, H)
        q = self.q0 + (s / wl) @ self.a.T - (c / wl) @ self.b.T
        qd = c @ self.a.T + s @ self.b.T
        qdd = (-s * wl) @ self.a.T + (c * wl) @ self.b.T
        return q, qd, qdd


def joint_ranges(robot) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper joint limits from the robot file (±pi for revolute, ±0.5 length units for
    prismatic joints without limits): :func:`kinegen.model.numeric.joint_limits`."""
    return joint_limits(robot, unlimited=(np.pi, 0.5))


def optimize_excitation(robot_or_name, harmonics: int = 5, period: float = 10.0, *, qd_max=None, qdd_max=None,
                        samples: int = 60, margin: float = 0.1, seed: int = 0, maxiter: int = 60,
                        backend: str = "c") -> FourierTrajectory:
    """The Fourier trajectory of ``harmonics`` terms and ``period`` seconds that minimizes log cond of
    the stacked base regressor at ``samples`` instants, with q inside the joint ranges shrunk by
    ``margin`` of their span, |qd| <= qd_max and |qdd| <= qdd_max (per joint or scalar; default
    1 rad/s and 2 rad/s^2) at max(400, 40 H) instants of the period (between them the limits may be
    exceeded by a fraction of a percent). Deterministic for a given seed."""
    from scipy.optimize import minimize

    robot = expect_kind(model_of(robot_or_name), "serial", "excite")
    n = robot.dof
    if not (isinstance(harmonics, int) and 1 <= harmonics <= 20) or not (np.isfinite(period) and period > 0):
        raise IdentificationError(f"excite: harmonics must be an integer in 1..20 and period a positive number of "
                                  f"seconds; got {harmonics!r} and {period!r}")
    lo, hi = joint_ranges(robot)
    span = hi - lo
    lo_m, hi_m = lo + margin * span, hi - margin * span
    qd_max = np.broadcast_to(np.asarray(1.0 if qd_max is None else qd_max, dtype=float), (n,))
    qdd_max = np.broadcast_to(np.asarray(2.0 if qdd_max is None else qdd_max, dtype=float), (n,))
    t = np.linspace(0.0, period, samples, endpoint=False)
    h = harmonics
    t_limits = np.linspace(0.0, period, max(400, 40 * h), endpoint=False)  # limits hold between samples too
    base_parameters(robot, backend)  # the base regressor exists (and the robot has base parameters)

    def unpack(x: np.ndarray) -> FourierTrajectory:
        return FourierTrajectory(x[:n], x[n:n + n * h].reshape(n, h), x[n + n * h:].reshape(n, h), period)

    def cost(x: np.ndarray) -> float:
        q, qd, qdd = unpack(x).evaluate(t)
        s = np.linalg.svd(stacked_regressor(robot, q, qd, qdd, "regressor_base", backend), compute_uv=False)
        return float(np.log(s[0] / max(s[-1], 1e-300)))

    def limits(x: np.ndarray) -> np.ndarray:
        q, qd, qdd = unpack(x).evaluate(t_limits)
        return np.concatenate([(q - lo_m).ravel(), (hi_m - q).ravel(), (qd_max - np.abs(qd)).ravel(),
                               (qdd_max - np.abs(qdd)).ravel()])

    rng = np.random.default_rng(seed)
    wl = 2 * np.pi / period * np.arange(1, h + 1)
    amp = 0.3 * np.minimum(qd_max[:, None] / h, qdd_max[:, None] / (h * wl[None, :]))
    x0 = np.concatenate([(lo_m + hi_m) / 2, (amp * rng.uniform(-1, 1, (n, h))).ravel(),
                         (amp * rng.uniform(-1, 1, (n, h))).ravel()])
    sol = minimize(cost, x0, method="SLSQP", constraints=[{"type": "ineq", "fun": limits}],
                   options={"maxiter": maxiter, "ftol": 1e-6})
    best = sol.x if np.all(limits(sol.x) >= -1e-9) else x0
    if np.any(limits(best) < -1e-9):
        raise IdentificationError("excite: no trajectory within the joint limits was found; expected wider limits "
                                  "or smaller qd_max / qdd_max")
    return unpack(best)


def write_trajectory(traj: FourierTrajectory, path, rate: float = 100.0) -> None:
    """t, q1..qN, qd1..qN, qdd1..qN at ``rate`` Hz over one period, as CSV (atomic write)."""
    from ..cache import atomic_write

    t = np.arange(0.0, traj.period, 1.0 / rate)
    q, qd, qdd = traj.evaluate(t)
    n = q.shape[1]
    head = ["t"] + [f"{p}{i}" for p in ("q", "qd", "qdd") for i in range(1, n + 1)]
    rows = np.column_stack([t, q, qd, qdd])
    atomic_write(path, ",".join(head) + "\n" + "\n".join(",".join(f"{v:.17g}" for v in r) for r in rows) + "\n")
