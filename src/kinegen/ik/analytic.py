"""``kinegen.ik.analytic``: all eight closed-form branches, with the report's singular cases.

The generated kernel ``analytic_ik`` (see ``kinegen.derive.analytic_ik``) gives every branch and
the margins of the shoulder and elbow equations; this module turns that into a result users can
trust (PUMA report Section 1.5):

* out of reach: a margin below −``lock_tol`` → the branch is not valid, with the reason;
* shoulder or elbow lock (a margin within ±``lock_tol``): the two roots coincide, the second one is
  marked as a duplicate, only the distinct solutions stay valid;
* wrist lock (|s5| ≤ ``wrist_tol``): only φ = θ4 ± θ6 is defined; the other combination is taken
  from ``q_prev`` (the previous configuration, zeros by default), which splits the rotation equally
  between joints 4 and 6 as the report does; the flipped twin becomes a duplicate.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..derive.analytic_ik import BRANCHES, structure
from ..errors import ShapeError
from ..model import Robot
from ..spatial import check_pose, wrap
from .common import kernels_for, robot_of

LABELS = tuple(f"{'shoulder+' if s > 0 else 'shoulder-'} {'elbow+' if e > 0 else 'elbow-'} "
               f"{'noflip' if w > 0 else 'flip'}" for s, e, w in BRANCHES)


@dataclass(frozen=True)
class AnalyticSolution:
    """Branches of one pose (``q`` (8, 6)) or of n poses (``q`` (n, 8, 6)).

    ``valid``: reachable and distinct; ``reason``: why a branch is not valid ('' if it is);
    ``labels``: the branch of each row, by root (shoulder ±, elbow ±, wrist flip or not);
    ``arm``: the geometric names of each row's configuration, e.g. 'right up noflip'
    (right: wrist centre on the positive side of axis 2 about axis 1; up: the elbow above the
    shoulder-wrist chord along axis 1; flip: s5 < 0); ``within_limits``: joint limits respected;
    ``wrist_lock`` / ``elbow_lock`` / ``shoulder_lock``: the singular cases met per row.
    """
    q: np.ndarray
    valid: np.ndarray
    reason: np.ndarray
    labels: tuple[str, ...]
    arm: np.ndarray
    within_limits: np.ndarray
    wrist_lock: np.ndarray
    elbow_lock: np.ndarray
    shoulder_lock: np.ndarray

    def nearest(self, q_ref, weights=None) -> np.ndarray:
        """The valid branch closest to ``q_ref`` by Σ w_i |Δq_i| (wrapped); raises if none is valid."""
        from ..errors import UnreachableError
        q_ref = np.asarray(q_ref, dtype=float)
        w = np.ones(q_ref.shape[-1]) if weights is None else np.asarray(weights, dtype=float)
        if self.q.ndim != 2:
            return np.stack([self._one(i).nearest(q_ref[i] if q_ref.ndim == 2 else q_ref, w)
                             for i in range(self.q.shape[0])])
        if not self.valid.any():
            raise UnreachableError(f"no valid branch: {'; '.join(sorted(set(self.reason)))}")
        cost = np.where(self.valid, (np.abs(wrap(self.q - q_ref)) * w).sum(axis=1), np.inf)
        return self.q[int(np.argmin(cost))]

    def _one(self, i: int) -> "AnalyticSolution":
        return AnalyticSolution(self.q[i], self.valid[i], self.reason[i], self.labels, self.arm[i],
                                self.within_limits[i], self.wrist_lock[i], self.elbow_lock[i],
                                self.shoulder_lock[i])


def analytic(robot, T, q_prev=None, *, lock_tol: float = 1e-10, wrist_tol: float = 1e-10,
             backend: str = "c", params=None) -> AnalyticSolution:
    """All 8 inverse-kinematics branches of the tool pose ``T`` ((4, 4) or (n, 4, 4)).

    ``robot``: a name, a Robot or loaded Kernels. ``q_prev`` ((6,) or (n, 6)): the previous
    configuration, used at a wrist lock. Rows follow ``LABELS``.
    """
    r = robot_of(robot)
    structure(r)  # a ModelError saying why, before anything is built, when there is no closed form
    T = check_pose(T, "T")
    k = kernels_for(robot, backend, params)
    single = T.ndim == 2
    Tb = T[None] if single else T
    n = Tb.shape[0]
    prev = np.zeros((n, 6)) if q_prev is None else np.asarray(q_prev, dtype=float)
    if prev.shape == (6,):
        prev = np.broadcast_to(prev, (n, 6))
    if prev.shape != (n, 6) or not np.all(np.isfinite(prev)):
        raise ShapeError(f"q_prev must be finite, of shape (6,) or ({n}, 6); got shape {np.shape(q_prev)}")
    raw = k.analytic_ik(np.ascontiguousarray(Tb))
    q = raw[..., :6].copy()
    m_sh, m_el, s5, phi = raw[..., 6], raw[..., 7], raw[..., 8], raw[..., 9]
    reason = np.full((n, 8), "", dtype=object)
    reason[~np.isfinite(m_sh)] = "wrist centre on axis 1: q1 is arbitrary"
    reason[(m_sh < -lock_tol) & (reason == "")] = "out of reach: wrist centre in the shoulder's dead zone"
    reason[(m_el < -lock_tol) & (reason == "")] = "out of reach: wrist centre beyond the arm's reach"
    shoulder_lock = np.abs(m_sh) <= lock_tol
    elbow_lock = np.abs(m_el) <= lock_tol
    wrist_lock = np.abs(s5) <= wrist_tol
    _split_wrist(r, q, phi, wrist_lock, prev)
    # coinciding roots: keep the first of each set of identical rows
    sh, el, wr = (np.array(x) for x in zip(*BRANCHES))
    locked = (shoulder_lock | elbow_lock | wrist_lock).any()
    for i in range(8 if locked else 0):
        for j in range(i):
            same = ((sh[i] == sh[j]) | shoulder_lock[:, i]) & ((el[i] == el[j]) | elbow_lock[:, i]) \
                & ((wr[i] == wr[j]) | wrist_lock[:, i])
            dup = same & (reason[:, i] == "") & (reason[:, j] == "")
            reason[dup, i] = f"same as row {j} ({LABELS[j]})"
    valid = reason == ""
    lo, hi = _limits(r, k.params)
    within = np.all((q >= lo - 1e-12) & (q <= hi + 1e-12), axis=-1)
    arm = _arm_names(k, r, q, s5)
    out = AnalyticSolution(q, valid, reason, LABELS, arm, within, wrist_lock, elbow_lock, shoulder_lock)
    return out._one(0) if single else out


def _split_wrist(robot: Robot, q: np.ndarray, phi: np.ndarray, lock: np.ndarray, prev: np.ndarray) -> None:
    """Wrist lock: θ4 + ε θ6 = φ; θ4 − ε θ6 from the previous configuration (report, Section 1.5)."""
    if not lock.any():
        return
    st = structure(robot)
    o4, o6 = (float(robot.joints[i].offset) for i in (3, 5))
    o5 = float(robot.joints[4].offset)
    rows, cols = np.nonzero(lock)
    c5 = np.sign(np.cos(q[rows, cols, 4] + o5))
    eps = np.where(c5 > 0, st.epsilon[1], st.epsilon[-1])
    t4p, t6p = prev[rows, 3] + o4, prev[rows, 5] + o6
    psi = t4p - eps * t6p
    phi_prev = t4p + eps * t6p
    ph = phi_prev + wrap(phi[rows, cols] - phi_prev)
    q[rows, cols, 3] = (ph + psi) / 2 - o4
    q[rows, cols, 5] = eps * (ph - psi) / 2 - o6
    q[rows, cols, 4] = np.where(c5 > 0, 0.0, np.pi) - o5


_LIMITS: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}


def _limits(robot: Robot, params: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joint limits at these parameter values (memoized: they are SymPy expressions)."""
    key = (robot.fingerprint, params.tobytes())
    if key not in _LIMITS:
        values = dict(zip((p.symbol for p in robot.parameters), params))
        lo, hi = np.full(6, -np.inf), np.full(6, np.inf)
        for i, j in enumerate(robot.joints):
            if j.limits is not None:
                lo[i], hi[i] = (float(x.xreplace(values)) for x in j.limits)
        _LIMITS[key] = (lo, hi)
    return _LIMITS[key]


def _arm_names(k, robot: Robot, q: np.ndarray, s5: np.ndarray) -> np.ndarray:
    """'right|left up|down noflip|flip' from the branch's own geometry (frames from link_transforms)."""
    n = q.shape[0]
    frames = k.link_transforms(q.reshape(-1, 6)).reshape(n, 8, 6, 4, 4)
    base = _base(robot, k.params)
    allf = np.concatenate([np.broadcast_to(base, (n, 8, 1, 4, 4)), frames], axis=2)
    ax = (lambda j: j - 1) if robot.convention == "standard" else (lambda j: j)
    z1, p1 = allf[..., ax(1), :3, 2], allf[..., ax(1), :3, 3]
    z2, p2 = allf[..., ax(2), :3, 2], allf[..., ax(2), :3, 3]
    p3 = allf[..., ax(3), :3, 3]
    c = allf[..., structure(robot).wrist_frame, :3, 3]
    right = np.einsum("...i,...i", z1, np.cross(z2, c - p1)) >= 0
    # elbow height above the shoulder-wrist chord, in the plane normal to axis 2
    proj = lambda x: x - np.einsum("...i,...i", x, z2)[..., None] * z2
    e, w = proj(p3 - p2), proj(c - p2)
    t = np.einsum("...i,...i", e, w) / np.maximum(np.einsum("...i,...i", w, w), 1e-300)
    up = np.einsum("...i,...i", e - t[..., None] * w, z1) >= 0
    return _ARM_NAMES[4 * right + 2 * up + (s5 >= 0)]


_ARM_NAMES = np.array([f"{s} {e} {w}" for s in ("left", "right") for e in ("down", "up") for w in ("flip", "noflip")],
                      dtype=object)


_BASES: dict[tuple, np.ndarray] = {}


def _base(robot: Robot, params: np.ndarray) -> np.ndarray:
    """The base frame as a float matrix at these parameter values (memoized like the limits)."""
    key = (robot.fingerprint, params.tobytes())
    if key not in _BASES:
        _BASES[key] = np.eye(4) if robot.base is None else np.array(robot.base.matrix().xreplace(
            dict(zip((p.symbol for p in robot.parameters), params)))).astype(float)
    return _BASES[key]
