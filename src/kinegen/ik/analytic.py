"""``kinegen.ik.analytic``: all eight closed-form branches, with the report's singular cases.

The generated kernel ``analytic_ik`` (see ``kinegen.derive.analytic_ik``) gives every branch and
the margins m = 1 − d²/r² of the shoulder (eq. 1.1) and elbow (eq. 1.2) equations a C + b S = d;
this module turns that into a result users can trust (PUMA report Section 1.5). Every decision is
taken on an angle, never on the squared margin:

* the two roots of a C + b S = d are θ* ± β with sin β = √m (eq. 1.1/1.2 solved as in the
  kernel), so they are 2β = 2 asin √m apart; for m < 0 they are complex, θ* ± iγ with
  sinh γ = √−m (:func:`root_separation` returns −2γ then);
* out of reach: complex roots more than ``shoulder_tol`` / ``elbow_tol`` apart (2γ > tol): the
  branch is not valid, with the reason;
* shoulder or elbow lock: the two roots within the tolerance of each other (|2β| or 2γ ≤ tol): the
  second one is marked as a duplicate of the first, only the distinct solutions stay valid; two
  roots farther apart than the tolerance are both returned, however close;
* wrist lock (|s5| = |sin θ5| ≤ ``wrist_tol``, an angle from the lock to first order): only
  φ = θ4 ± θ6 is defined; the other combination is taken from ``q_prev`` (the previous
  configuration, zeros by default), which splits the rotation equally between joints 4 and 6 as
  the report does; the flipped twin becomes a duplicate. θ5 is kept as computed, so a locked row
  misses the pose only through θ4 ∓ θ6, whose weight in R36 is |s5| (entries off by at most
  2|s5| ≤ 2·wrist_tol); an unlocked row meets it to rounding (θ6 is computed from θ4 and φ, see
  ``kinegen.derive.analytic_ik``).

Each reason names the tolerance that decided it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..derive.analytic_ik import BRANCHES, structure
from ..errors import ShapeError
from ..model import Robot
from ..spatial import check_pose, wrap
from .common import kernels_for, robot_of

LOCK_TOL = 1e-6  # rad: shoulder and elbow roots closer than this are one root (pose rounding alone: ~1e-7)
WRIST_TOL = 1e-12  # |sin θ5| at or below which the wrist is locked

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


def analytic(robot, T, q_prev=None, *, lock_tol: float = LOCK_TOL, wrist_tol: float = WRIST_TOL,
             shoulder_tol: float | None = None, elbow_tol: float | None = None,
             backend: str = "c", params=None) -> AnalyticSolution:
    """All 8 inverse-kinematics branches of the tool pose ``T`` ((4, 4) or (n, 4, 4)).

    ``robot``: a name, a Robot or loaded Kernels. ``q_prev`` ((6,) or (n, 6)): the previous
    configuration, used at a wrist lock. Rows follow ``LABELS``.

    Tolerances (see the module docstring): ``lock_tol`` (rad, default 1e-6) is the angle within
    which two roots of the shoulder (eq. 1.1) or elbow (eq. 1.2) equation are one root (a lock) and
    beyond which complex roots are out of reach; ``shoulder_tol`` and ``elbow_tol`` override it for
    one equation. (Until issue #23, ``lock_tol`` bounded the squared margin 1 − d²/r²: its 1e-10
    there merged roots up to 2e-5 rad apart.) The rounding of a pose alone moves a double root
    apart by about 1e-7 rad, so tolerances below that may return a lock as two near-equal roots
    (both valid). ``wrist_tol`` (default 1e-12) bounds |sin θ5| at a wrist lock.
    """
    tols = _tolerances(lock_tol, wrist_tol, shoulder_tol, elbow_tol)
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
    s5, phi = raw[..., 8], raw[..., 9]
    sep_sh, sep_el = root_separation(raw[..., 6]), root_separation(raw[..., 7])
    reason = _reach_reasons(raw[..., 6], sep_sh, sep_el, tols)
    shoulder_lock = np.abs(sep_sh) <= tols["shoulder_tol"]
    elbow_lock = np.abs(sep_el) <= tols["elbow_tol"]
    wrist_lock = np.abs(s5) <= tols["wrist_tol"]
    _split_wrist(r, q, phi, wrist_lock, prev)
    _mark_duplicates(reason, (shoulder_lock, elbow_lock, wrist_lock), tols)
    valid = reason == ""
    lo, hi = _limits(r, k.params)
    within = np.all((q >= lo - 1e-12) & (q <= hi + 1e-12), axis=-1)
    arm = _arm_names(k, r, q, s5)
    out = AnalyticSolution(q, valid, reason, LABELS, arm, within, wrist_lock, elbow_lock, shoulder_lock)
    return out._one(0) if single else out


def _tolerances(lock_tol, wrist_tol, shoulder_tol, elbow_tol) -> dict[str, float]:
    """The three tolerances by name (``shoulder_tol``/``elbow_tol`` default to ``lock_tol``), each
    a finite number >= 0, else a ValueError naming it."""
    tols = {"lock_tol": lock_tol, "wrist_tol": wrist_tol,
            "shoulder_tol": lock_tol if shoulder_tol is None else shoulder_tol,
            "elbow_tol": lock_tol if elbow_tol is None else elbow_tol}
    for name, value in tols.items():
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
                or not np.isfinite(value) or value < 0:
            raise ValueError(f"kinegen.ik.analytic: {name} must be a finite number >= 0 (rad); got {value!r}")
    return {name: float(v) for name, v in tols.items() if name != "lock_tol"}


def root_separation(margin: np.ndarray) -> np.ndarray:
    """Signed angle between the two roots of a C + b S = d, from the margin m = 1 − d²/r².

    The roots are θ* ± β with cos β = d/r (θ* = atan2(b, a)), so sin²β = m and they are 2 asin √m
    apart (m in [0, 1]); for m < 0 they are θ* ± iγ with cosh γ = |d|/r, sinh²γ = −m, returned as
    −2 asinh √−m. NaN (no equation: r = 0) stays NaN.
    """
    m = np.asarray(margin, dtype=float)
    with np.errstate(invalid="ignore"):
        real = 2 * np.arcsin(np.sqrt(np.clip(m, 0.0, 1.0)))
        imag = -2 * np.arcsinh(np.sqrt(np.clip(-m, 0.0, None)))
    return np.where(np.isnan(m), np.nan, np.where(m >= 0, real, imag))


def _reach_reasons(m_sh: np.ndarray, sep_sh: np.ndarray, sep_el: np.ndarray, tols: dict) -> np.ndarray:
    """'' or why a branch has no real solution: r = 0 in eq. 1.1, or complex shoulder or elbow
    roots more than the tolerance apart (the reason names it)."""
    reason = np.full(m_sh.shape, "", dtype=object)
    reason[~np.isfinite(m_sh)] = "wrist centre on axis 1: q1 is arbitrary"
    reason[(sep_sh < -tols["shoulder_tol"]) & (reason == "")] = (
        "out of reach: wrist centre in the shoulder's dead zone "
        f"(shoulder roots complex, 2|Im θ1| > shoulder_tol = {tols['shoulder_tol']:g} rad)")
    reason[(sep_el < -tols["elbow_tol"]) & (reason == "")] = (
        "out of reach: wrist centre beyond the arm's reach "
        f"(elbow roots complex, 2|Im θ3| > elbow_tol = {tols['elbow_tol']:g} rad)")
    return reason


_LOCK_WORDS = ("shoulder roots within shoulder_tol = {shoulder_tol:g} rad",
               "elbow roots within elbow_tol = {elbow_tol:g} rad",
               "wrist lock, |s5| <= wrist_tol = {wrist_tol:g}")


def _mark_duplicates(reason: np.ndarray, locks: tuple[np.ndarray, ...], tols: dict) -> None:
    """Coinciding roots: row i repeats an earlier valid row j when, for each of shoulder, elbow and
    wrist, the two take the same root or row i is locked there; the reason names row j and the
    tolerances that made the roots one."""
    if not any(lock.any() for lock in locks):
        return
    signs = np.array(BRANCHES)
    for i in range(8):
        for j in range(i):
            differ = signs[i] != signs[j]
            same = np.ones(reason.shape[0], dtype=bool)
            for which in np.nonzero(differ)[0]:
                same &= locks[which][:, i]
            dup = same & (reason[:, i] == "") & (reason[:, j] == "")
            if dup.any():
                why = "; ".join(_LOCK_WORDS[w].format(**tols) for w in np.nonzero(differ)[0])
                reason[dup, i] = f"same as row {j} ({LABELS[j]}): {why}"


def _split_wrist(robot: Robot, q: np.ndarray, phi: np.ndarray, lock: np.ndarray, prev: np.ndarray) -> None:
    """Wrist lock: θ4 + ε θ6 = φ; θ4 − ε θ6 from the previous configuration (report, Section 1.5).

    θ5 stays as computed (|sin θ5| ≤ wrist_tol), so the row misses the pose only through the
    split of θ4 − ε θ6, by at most 2|s5| in R36, rather than by the whole of θ5."""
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
