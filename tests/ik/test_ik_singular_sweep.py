"""Closed-form IK at the edges of its singular sets (issue #23): q5 = ±δ (wrist lock) and the elbow
at stretch ± δ, δ = 1e-3 … 1e-10 and exactly 0, on five arms and both backends.

Poses come from the independent reference FK; the elbow stretch and the wrist lock's combination
θ4 ± θ6 are found here from that FK alone. Every valid branch must give the pose back to 1e-12
(positions relative to the arm's reach), and the generating configuration must be among the
branches to the precision the pose determines it: the wrist angles only through φ = θ4 + ε θ6
and |sin θ5|·(θ4 − ε θ6), the elbow to about ε_mach/δ; a lock (roots within the tolerance) keeps
one root, within the tolerance of the generator.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

import kinegen
from kinegen.ik.analytic import LOCK_TOL, WRIST_TOL
from kinegen.model import numeric_chain
from kinegen.reference import kinematics as rk
from kinegen.spatial import wrap

DATA = Path(__file__).resolve().parents[1] / "data"
ARMS = ["puma560", "puma560_report", str(DATA / "irb140_like.toml"), str(DATA / "kr5_like.toml"),
        str(DATA / "puma560_paul_schaffa.toml")]
DELTAS = [10.0 ** -e for e in range(3, 11)] + [0.0]
SIGNED = [s * d for d in DELTAS for s in ((1, -1) if d else (1,))]
POSES = 12  # base configurations per arm, reused for every δ
POSE_TOL = 1e-12  # |fk(q) − T|: rotation entries, and positions divided by the reach
KERNELS = ["fk", "link_transforms", "analytic_ik"]


@dataclass
class Arm:
    """One arm: its model, the reference chain and the quantities the sweeps need."""
    robot: object
    chain: object
    reach: float
    stretch_q3: float  # q3 at which the wrist centre is farthest from axis 2
    eps: int  # at q5 = 0 the pose depends on θ4 + eps θ6 only
    base_wrist: np.ndarray  # (POSES, 6) configurations for the wrist sweep (q5 replaced)
    base_elbow: np.ndarray  # (POSES, 6) configurations for the elbow sweep (q3 replaced)


def _axis(chain, q: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """(point, unit direction) of joint axis k (1-based) from the reference link frames."""
    frames = [rk.base_matrix(chain), *rk.link_transforms(chain, q)]
    f = frames[k - 1] if chain.convention == "standard" else frames[k]
    return f[:3, 3], f[:3, 2]


def _wrist_centre(chain, q: np.ndarray) -> np.ndarray:
    """The point where axes 4 and 5 meet (closest points of the two lines)."""
    (p4, z4), (p5, z5) = _axis(chain, q, 4), _axis(chain, q, 5)
    t = np.linalg.solve([[z4 @ z4, -z4 @ z5], [z4 @ z5, -z5 @ z5]], [(p5 - p4) @ z4, (p5 - p4) @ z5])
    return p4 + t[0] * z4


def _distance2_from_axis2(chain, q: np.ndarray) -> float:
    p2, z2 = _axis(chain, q, 2)
    c = _wrist_centre(chain, q) - p2
    return float(c @ c - (c @ z2) ** 2)


def _stretch_q3(chain) -> float:
    """Axes 2 and 3 are parallel, so the squared distance of the wrist centre from axis 2 is
    A + B cos q3 + C sin q3: three samples give it, and its maximum is at atan2(C, B)."""
    qs = np.array([0.0, 2 * np.pi / 3, 4 * np.pi / 3])
    f = [_distance2_from_axis2(chain, np.array([0.0, 0.0, x, 0.0, 0.3, 0.0])) for x in qs]
    _, b, c = np.linalg.solve(np.column_stack([np.ones(3), np.cos(qs), np.sin(qs)]), f)
    return float(np.arctan2(c, b))


def _lock_eps(chain) -> int:
    """The sign with fk(q4 + t, q6 − eps t) = fk(q4, q6) at q5 = 0."""
    q = np.array([0.3, -0.4, 0.5, 0.7, 0.0, -0.2])
    moved = {e: rk.fk(chain, q + np.array([0, 0, 0, 0.4, 0, -e * 0.4])) for e in (1, -1)}
    (eps,) = [e for e, T in moved.items() if np.allclose(T, rk.fk(chain, q), atol=1e-12)]
    return eps


def _reach(chain) -> float:
    """An upper bound of the tool's distance from the base origin: the sum of all lengths."""
    tool = 0.0 if chain.tool is None else float(np.linalg.norm(chain.tool[0]))
    if chain.convention == "paul-schaffa":
        return sum(float(np.linalg.norm(p[0])) for p in chain.placements) + tool
    return float(np.abs(chain.a).sum() + np.abs(chain.d).sum()) + tool


def _well_conditioned(chain, q: np.ndarray, stretch: float, reach: float, sweep: str) -> bool:
    """Away from the singular sets the sweep does not visit: the wrist centre off axis 1, the
    elbow off stretch and fold (wrist sweep), the wrist off its lock (elbow sweep)."""
    p1, z1 = _axis(chain, q, 1)
    c = _wrist_centre(chain, q) - p1
    off_axis1 = np.linalg.norm(c - (c @ z1) * z1) > 0.15 * reach
    elbow = min(abs(wrap(q[2] - stretch)), abs(wrap(q[2] - stretch - np.pi))) > 0.3
    wrist = abs(np.sin(q[4] + chain.offset[4])) > 0.3
    return bool(off_axis1 and (elbow if sweep == "wrist" else wrist))


def make_arm(name: str) -> Arm:
    """The arm and its sweep configurations (seeded: the same for every run)."""
    robot = kinegen.robot(name)
    chain = numeric_chain(robot)
    reach, stretch = _reach(chain), _stretch_q3(chain)
    rng = np.random.default_rng(2301)
    bases = {}
    for sweep in ("wrist", "elbow"):
        out = []
        while len(out) < POSES:
            q = rng.uniform(-2.5, 2.5, 6)
            if _well_conditioned(chain, q, stretch, reach, sweep):
                out.append(q)
        bases[sweep] = np.array(out)
    return Arm(robot, chain, reach, stretch, _lock_eps(chain), bases["wrist"], bases["elbow"])


@pytest.fixture(scope="module", params=ARMS, ids=lambda p: Path(p).stem)
def arm(request) -> Arm:
    return make_arm(request.param)


@pytest.fixture(scope="module", params=["c", "numpy"])
def kernels(request, arm):
    return kinegen.load(arm.robot, backend=request.param, kernels=KERNELS)


def _poses(arm: Arm, sweep: str, delta: float) -> tuple[np.ndarray, np.ndarray]:
    """(generating configurations, their reference poses) at signed distance ``delta`` from the lock."""
    q = (arm.base_wrist if sweep == "wrist" else arm.base_elbow).copy()
    if sweep == "wrist":
        q[:, 4] = delta
    else:
        q[:, 2] = wrap(arm.stretch_q3 + delta)
    return q, np.array([rk.fk(arm.chain, x) for x in q])


def _pose_error(k, arm: Arm, q: np.ndarray, T: np.ndarray) -> np.ndarray:
    """max |fk(q) − T| per branch, positions relative to the reach."""
    F = k.fk(q.reshape(-1, 6)).reshape(q.shape[:-1] + (4, 4))
    D = np.abs(F - T[:, None])
    D[..., :3, 3] /= arm.reach
    return D.max(axis=(-1, -2))


def _determined_distance(arm: Arm, sol_q: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Distance of every branch from the generator in what the pose determines: q1, q2, q3, q5,
    φ = θ4 + ε θ6, and θ4 − ε θ6 weighted by |sin θ5| (the pose's sensitivity to it)."""
    d = wrap(sol_q - q[:, None])
    s5 = np.abs(np.sin(q[:, 4] + arm.chain.offset[4]))[:, None]
    parts = [np.abs(d[..., i]) for i in (0, 1, 2, 4)]
    parts += [np.abs(wrap(d[..., 3] + arm.eps * d[..., 5])), s5 * np.abs(wrap(d[..., 3] - arm.eps * d[..., 5]))]
    return np.max(parts, axis=0)


@pytest.mark.parametrize("delta", SIGNED)
def test_wrist_near_its_lock(arm, kernels, delta):
    q, T = _poses(arm, "wrist", delta)
    prev = q + 0.05  # a nearby previous configuration, not the generator itself
    sol = kinegen.ik.analytic(kernels, T, q_prev=prev)
    err = _pose_error(kernels, arm, sol.q, T)
    assert sol.valid.any(axis=1).all(), set(sol.reason.ravel())
    assert err[sol.valid].max() <= POSE_TOL, (delta, err[sol.valid].max())
    near = np.where(sol.valid, _determined_distance(arm, sol.q, q), np.inf).min(axis=1)
    assert near.max() < 1e-12, (delta, near.max())
    locked = (sol.wrist_lock & sol.valid).any(axis=1)
    assert locked.all() if abs(np.sin(delta)) <= WRIST_TOL else not locked.any()
    if delta != 0.0:  # away from the exact lock the pose determines θ4 and θ6 to about ε/|δ|
        d = np.abs(wrap(sol.q - q[:, None])).max(axis=-1)
        assert np.where(sol.valid, d, np.inf).min(axis=1).max() < 1e-12 + 1e-14 / abs(delta)


@pytest.mark.parametrize("delta", SIGNED)
def test_elbow_near_stretch(arm, kernels, delta):
    q, T = _poses(arm, "elbow", delta)
    sol = kinegen.ik.analytic(kernels, T)
    err = _pose_error(kernels, arm, sol.q, T)
    assert sol.valid.any(axis=1).all(), set(sol.reason.ravel())
    assert err[sol.valid].max() <= POSE_TOL, (delta, err[sol.valid].max())
    d = np.where(sol.valid, np.abs(wrap(sol.q - q[:, None])).max(axis=-1), np.inf)
    gen = d.argmin(axis=1)
    rows = np.arange(len(q))
    if 2 * abs(delta) > 1.5 * LOCK_TOL:  # two roots 2δ apart: both kept, the generator among them
        assert not sol.elbow_lock[rows, gen].any()
        assert d.min(axis=1).max() < 1e-12 + 2e-14 / abs(delta), (delta, d.min(axis=1).max())
    elif 2 * abs(delta) < LOCK_TOL / 2:  # a lock: one root kept, within the tolerance of the generator
        assert sol.elbow_lock[rows, gen].all()
        assert all("elbow roots within elbow_tol" in r for r in sol.reason[~sol.valid & sol.elbow_lock])
        assert d.min(axis=1).max() < LOCK_TOL


def _shoulder_pose(arm: Arm, separation: float) -> np.ndarray:
    """A configuration whose two shoulder roots are ``separation`` apart.

    The wrist centre keeps its offset h = (c − p1)·z2 from axis 1 along axis 2, so the roots of
    q1 are θc ± acos(h/ρ), ρ its distance from axis 1: they are 2 atan(|u|/|h|) apart, u the
    in-plane component (c − p1)·(z1 × z2), a sinusoid in q2 (three samples give it), solved for u.
    """
    q = np.array([0.3, 0.0, 0.4, 0.5, 0.7, 0.2])

    def parts(q2: float) -> tuple[float, float]:
        x = q.copy()
        x[1] = q2
        (p1, z1), (_, z2) = _axis(arm.chain, x, 1), _axis(arm.chain, x, 2)
        c = _wrist_centre(arm.chain, x) - p1
        return float(c @ np.cross(z1, z2)), float(c @ z2)
    qs = np.array([0.0, 2 * np.pi / 3, 4 * np.pi / 3])
    a0, b, c = np.linalg.solve(np.column_stack([np.ones(3), np.cos(qs), np.sin(qs)]), [parts(x)[0] for x in qs])
    h = parts(0.0)[1]
    d = abs(h) * np.tan(separation / 2) - a0  # b cos q2 + c sin q2 = d
    q[1] = np.arctan2(c, b) + np.arccos(d / np.hypot(b, c))
    u, h = parts(q[1])
    assert abs(2 * np.arctan2(abs(u), abs(h)) - separation) < 1e-12 * max(1.0, separation)
    return q


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_shoulder_roots_are_one_only_within_the_angle_tolerance(backend):
    arm = make_arm("puma560_report")
    k = kinegen.load(arm.robot, backend=backend, kernels=KERNELS)
    for separation in (4e-6, 2e-7):
        q = _shoulder_pose(arm, separation)
        T = rk.fk(arm.chain, q)
        for kwargs, merged in (({}, separation < LOCK_TOL), ({"shoulder_tol": 1e-8}, False),
                               ({"lock_tol": 1e-8}, False), ({"elbow_tol": 1e-8}, separation < LOCK_TOL)):
            sol = kinegen.ik.analytic(k, T, **kwargs)
            assert sol.valid.sum() == (4 if merged else 8), (separation, kwargs, sol.reason)
            assert _pose_error(k, arm, sol.q[None], T[None])[0][sol.valid].max() <= POSE_TOL
            d = np.abs(wrap(sol.q[sol.valid] - q)).max(axis=-1).min()
            assert d < (LOCK_TOL if merged else 1e-12 + 2e-14 / separation)
            if merged:
                tol = kwargs.get("shoulder_tol", kwargs.get("lock_tol", LOCK_TOL))
                assert sum(f"shoulder roots within shoulder_tol = {tol:g} rad" in r for r in sol.reason) == 4


def test_tolerances_are_checked_by_name():
    T = kinegen.load("puma560", kernels=KERNELS).fk(np.full(6, 0.3))
    for name, bad in (("lock_tol", -1e-6), ("wrist_tol", float("nan")), ("elbow_tol", "1e-6"), ("shoulder_tol", True)):
        with pytest.raises(ValueError, match=f"{name} must be a finite number >= 0"):
            kinegen.ik.analytic("puma560", T, **{name: bad})


def test_out_of_reach_reasons_name_the_tolerance():
    k = kinegen.load("puma560", kernels=KERNELS)
    T = k.fk(np.zeros(6))
    T[:3, 3] = [3.0, 0.0, 0.5]
    sol = kinegen.ik.analytic(k, T, elbow_tol=2e-6)
    assert not sol.valid.any()
    assert all(r.startswith("out of reach") and "> elbow_tol = 2e-06 rad" in r for r in sol.reason)
