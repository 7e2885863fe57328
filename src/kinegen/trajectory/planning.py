"""Point-to-point planning in joint space and straight-line motion in task space (PUMA report
Sections 2.2 and 3, flow chart of Fig. 3.1)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from ..errors import SingularError, UnreachableError
from ..ik import analytic, inverse_acceleration
from ..ik.common import kernels_for, robot_of
from ..spatial import check_pose, wrap
from .kernels import load as load_kernels
from .profiles import PROFILES, constants


def _check_profile(name: str) -> str:
    if name not in PROFILES:
        raise ValueError(f"profile must be one of {', '.join(PROFILES)}; got {name!r}")
    return name


def _positive(name: str, value) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise ValueError(f"{name} must be positive and finite; got {value!r}")
    return a


def min_duration(profile: str, dq, vmax, amax) -> tuple[np.ndarray, np.ndarray]:
    """(T_v,min, T_a,min) per joint: T_v = c_v |Δq| / V_max, T_a = √(c_a |Δq| / A_max), with c_v and
    c_a derived from the profile's shape (``kinegen.trajectory.constants``)."""
    c = constants(_check_profile(profile))
    dq = np.asarray(dq, dtype=float)
    if not np.all(np.isfinite(dq)):
        raise ValueError(f"dq must be finite; got {dq!r}")
    vmax, amax = _positive("vmax", vmax), _positive("amax", amax)
    return float(c.cv) * np.abs(dq) / vmax, np.sqrt(float(c.ca) * np.abs(dq) / amax)


@dataclass(frozen=True)
class Profile:
    """Rest-to-rest motion of every joint from q0 to qf in time T; call it at times t (scalar or
    (m,)) for (q, qd, qdd, jerk), each (m, dof) (or (dof,) for a scalar t). At rest outside [0, T]."""
    name: str
    q0: np.ndarray
    qf: np.ndarray
    T: float
    backend: str = "c"

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        scalar = t.ndim == 0
        tt = np.clip(np.atleast_1d(t), 0.0, self.T)
        m, n = tt.size, self.q0.size
        x = np.empty((m, n, 3))
        x[..., 0], x[..., 1], x[..., 2] = tt[:, None], self.T, (self.qf - self.q0)[None, :]
        y = load_kernels(self.backend)[self.name](x.reshape(-1, 3)).reshape(m, n, 4)
        # one transposing copy: q, qd, qdd, jerk are contiguous (m, n) blocks of it
        out = np.ascontiguousarray(y.transpose(2, 0, 1))
        out[0] += self.q0
        inside = (np.atleast_1d(t) >= 0) & (np.atleast_1d(t) <= self.T)
        if not inside.all():
            out[1:] *= inside[:, None]
        return tuple(a[0] for a in out) if scalar else tuple(out)

    def times(self, n: int = 200) -> np.ndarray:
        return np.linspace(0.0, self.T, n)


def profile(name: str, q0, qf, T: float, backend: str = "c") -> Profile:
    """``kinegen.trajectory.profile``: the named profile from q0 to qf in T seconds."""
    q0, qf = np.atleast_1d(np.asarray(q0, dtype=float)), np.atleast_1d(np.asarray(qf, dtype=float))
    if q0.shape != qf.shape or not (np.all(np.isfinite(q0)) and np.all(np.isfinite(qf))):
        raise ValueError(f"q0 and qf must be finite and of one shape; got {q0.shape} and {qf.shape}")
    return Profile(_check_profile(name), q0, qf, float(_positive("T", T)), backend)


def synchronized(name: str, q0, qf, vmax, amax, backend: str = "c") -> Profile:
    """All joints on one duration T_e = max_i max(T_v,i, T_a,i) (report Section 3)."""
    q0, qf = np.asarray(q0, dtype=float), np.asarray(qf, dtype=float)
    tv, ta = min_duration(name, qf - q0, vmax, amax)
    te = float(np.max(np.maximum(tv, ta)))
    if te == 0.0:
        raise ValueError("q0 equals qf: there is no motion to plan")
    return profile(name, q0, qf, te, backend)


def sum_abs(q_in: np.ndarray, candidates: np.ndarray) -> np.ndarray:
    """The report's criterion: Σ|Δq_i| of each candidate (wrapped)."""
    return np.abs(wrap(candidates - q_in)).sum(axis=-1)


@dataclass(frozen=True)
class PointToPoint:
    """The plan: the chosen joint profile, the branch it ends in, and every candidate's cost."""
    profile: Profile
    branch: int
    label: str
    costs: np.ndarray


def point_to_point(robot, start, T_final, name: str = "peisekah", vmax=1.0, amax=1.0, *,
                   criterion: Callable[[np.ndarray, np.ndarray], np.ndarray] = sum_abs,
                   backend: str = "c") -> PointToPoint:
    """From ``start`` (joint values, or a tool pose (4, 4)) to the tool pose T_final: analytic IK at
    the end (and at the start when it is a pose), the valid pair of least ``criterion`` (Σ|Δq| by
    default), then the synchronized profile (report Fig. 3.1). The final joint values are unwrapped
    to the nearest turn of the start, so every joint goes the short way."""
    start = np.asarray(start, dtype=float)
    T_final = check_pose(T_final, "T_final")
    if start.shape == (4, 4):
        first = analytic(robot, check_pose(start, "start"))
        if not first.valid.any():
            raise UnreachableError(f"the start pose is not reachable: {'; '.join(sorted(set(first.reason)))}")
        starts = first.q[first.valid]
    else:
        starts = start[None]
    best = None
    for q_in in starts:
        sol = analytic(robot, T_final, q_prev=q_in)
        if not sol.valid.any():
            raise UnreachableError(f"the target pose is not reachable: {'; '.join(sorted(set(sol.reason)))}")
        ends = q_in + wrap(sol.q - q_in)
        costs = np.where(sol.valid, criterion(q_in, ends), np.inf)
        i = int(np.argmin(costs))
        if best is None or costs[i] < best[0][best[1]]:
            best = (costs, i, q_in, ends[i], sol.labels[i])
    costs, i, q_in, end, label = best
    return PointToPoint(synchronized(name, q_in, end, vmax, amax, backend), i, label, costs)


@dataclass(frozen=True)
class TaskMotion:
    """A straight TCP line with trapezoidal speed: joint trajectory and the test-vs-task errors
    (FK of the result against the task: position, orientation, velocity, acceleration)."""
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    task_pose: np.ndarray
    test_pose: np.ndarray
    error_position: float
    error_orientation: float
    error_velocity: float
    error_acceleration: float


def task_line(robot, T_start, T_end, duration: float, q_start=None, n: int = 200, *,
              max_condition: float = 1e6, backend: str = "c") -> TaskMotion:
    """The report's Section 2.2 test: the TCP moves on the straight line from T_start to T_end
    (rotation about one fixed axis) with piecewise constant acceleration (Λ = 1/3, trapezoidal
    speed); q̈ = J⁻¹(A − J̇q̇) from the inverse-acceleration kernel is integrated from the IK branch
    nearest ``q_start`` (DOP853, each constant-acceleration phase separately). Raises
    ``SingularError`` naming the time when the path comes near a singularity."""
    r = robot_of(robot)
    k = kernels_for(robot, backend)
    T0, T1 = check_pose(T_start, "T_start"), check_pose(T_end, "T_end")
    duration = float(_positive("duration", duration))
    sol = analytic(r, T0)
    if not sol.valid.any():
        raise UnreachableError(f"T_start is not reachable: {'; '.join(sorted(set(sol.reason)))}")
    q0 = sol.nearest(np.zeros(r.dof) if q_start is None else q_start)
    dp = T1[:3, 3] - T0[:3, 3]
    rotvec = Rotation.from_matrix(T1[:3, :3] @ T0[:3, :3].T).as_rotvec()
    shape = Profile("const-accel", np.zeros(1), np.ones(1), duration, backend)

    def task(t):
        s, sd, sdd, _ = shape(np.atleast_1d(t))
        s, sd, sdd = s[:, 0], sd[:, 0], sdd[:, 0]
        pose = np.repeat(np.eye(4)[None], s.size, axis=0)
        pose[:, :3, :3] = Rotation.from_rotvec(s[:, None] * rotvec).as_matrix() @ T0[:3, :3]
        pose[:, :3, 3] = T0[:3, 3] + s[:, None] * dp
        V = np.concatenate([sd[:, None] * dp, sd[:, None] * rotvec], axis=1)
        A = np.concatenate([sdd[:, None] * dp, sdd[:, None] * rotvec], axis=1)
        return pose, V, A

    def rhs(t, x, A):
        q, qd = x[:6], x[6:]
        try:
            qdd = inverse_acceleration(k, q, qd, A, max_condition=max_condition)
        except SingularError as exc:
            raise SingularError(f"the line crosses a singularity near t = {t:.4g} s: {exc}") from None
        return np.concatenate([qd, qdd])

    t_all = np.linspace(0.0, duration, n)
    knots = [0.0, duration / 3, 2 * duration / 3, duration]
    state = np.concatenate([q0, np.zeros(6)])
    pieces = []
    for a, b in zip(knots[:-1], knots[1:]):
        ts = np.unique(np.r_[a, t_all[(t_all > a) & (t_all < b)], b])  # the knots: the next phase starts there
        A = task(0.5 * (a + b))[2][0]  # constant in each phase (the knots themselves are ambiguous)
        res = solve_ivp(rhs, (a, b), state, method="DOP853", t_eval=ts, rtol=1e-11, atol=1e-12, args=(A,))
        if not res.success:
            raise SingularError(f"integration along the line failed near t = {res.t[-1]:.4g} s: {res.message}")
        pieces.append((res.t, res.y.T))
        state = res.y[:, -1]
    t = np.concatenate([p[0] for p in pieces])
    x = np.concatenate([p[1] for p in pieces])
    t, idx = np.unique(t, return_index=True)
    keep = np.isin(t, t_all) if n >= 2 else slice(None)
    t, x = t[keep], x[idx][keep]
    q, qd = x[:, :6], x[:, 6:]
    pose, V, A = task(t)
    qdd = inverse_acceleration(k, q, qd, A, max_condition=max_condition)
    test = k.fk(q)
    J = k.jacobian(q)
    v_test = np.einsum("nij,nj->ni", J, qd)
    a_test = np.einsum("nij,nj->ni", J, qdd) + k.jacobian_bias(q, qd)
    rot_err = Rotation.from_matrix(np.einsum("nij,nkj->nik", test[:, :3, :3], pose[:, :3, :3])).magnitude()
    return TaskMotion(t, q, qd, qdd, pose, test, float(np.abs(test[:, :3, 3] - pose[:, :3, 3]).max()),
                      float(rot_err.max()), float(np.abs(v_test - V).max()), float(np.abs(a_test - A).max()))


__all__ = ["PointToPoint", "Profile", "TaskMotion", "min_duration", "point_to_point",
           "profile", "sum_abs", "synchronized", "task_line"]
