"""Free-flyer configuration arithmetic with Pinocchio's conventions (``pinocchio.integrate`` /
``pinocchio.difference``): q = [p, quaternion xyzw, joints], v = [v, ω] of the base in the base frame,
joint rates. The base moves along the SE(3) exponential of its twist (Murray-Li-Sastry eq. 2.36 /
Sola et al. 2018 eq. 172): q ⊕ v dt = q_base · exp(v dt); joints add."""
from __future__ import annotations

import numpy as np

from ..errors import ShapeError
from ..kind import model_of


def _se3_exp(twist: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(R, p) = exp([v; w]) batched: R = exp([w]x), p = V(w) v with V = I + (1 - cos θ)/θ² [w]x
    + (θ - sin θ)/θ³ [w]x² (series near θ = 0)."""
    from scipy.spatial.transform import Rotation  # SciPy loads on first use
    v, w = twist[..., :3], twist[..., 3:]
    th = np.linalg.norm(w, axis=-1)[..., None]
    small = th < 1e-6
    safe = np.where(small, 1.0, th)
    a = np.where(small, 0.5 - th ** 2 / 24, (1 - np.cos(safe)) / safe ** 2)
    b = np.where(small, 1 / 6 - th ** 2 / 120, (safe - np.sin(safe)) / safe ** 3)
    wxv = np.cross(w, v)
    p = v + a * wxv + b * np.cross(w, wxv)
    return Rotation.from_rotvec(np.ascontiguousarray(w).reshape(-1, 3)).as_matrix().reshape(w.shape[:-1] + (3, 3)), p


def _se3_log(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """[v; w] with exp([v; w]) = (R, p): w = log R, v = V(w)^-1 p."""
    from scipy.spatial.transform import Rotation  # SciPy loads on first use
    w = Rotation.from_matrix(R.reshape(-1, 3, 3)).as_rotvec().reshape(p.shape)
    th = np.linalg.norm(w, axis=-1)[..., None]
    small = th < 1e-6
    safe = np.where(small, 1.0, th)
    # V^-1 = I - 1/2 [w]x + (1/θ² - (1 + cos θ)/(2 θ sin θ)) [w]x²
    c = np.where(small, 1 / 12 + th ** 2 / 720, 1 / safe ** 2 - (1 + np.cos(safe)) / (2 * safe * np.sin(safe)))
    wxp = np.cross(w, p)
    return np.concatenate([p - 0.5 * wxp + c * np.cross(w, wxp), w], axis=-1)


def _sizes(robot) -> tuple[int, int, bool]:
    """(nq, nv, floating) of a tree, or of any model with ``dof`` coordinates (nq = nv = dof)."""
    return getattr(robot, "nq", robot.dof), getattr(robot, "nv", robot.dof), bool(getattr(robot, "floating", False))


def _split(robot, q, v=None):
    nq, nv, _ = _sizes(robot)
    q = np.asarray(q, dtype=float)
    if q.ndim == 0 or q.shape[-1] != nq:
        raise ShapeError(f"q has shape {q.shape}; expected (..., {nq}) for robot '{robot.name}'")
    if v is not None:
        v = np.asarray(v, dtype=float)
        if v.ndim == 0 or v.shape[-1] != nv:
            raise ShapeError(f"v has shape {v.shape}; expected (..., {nv}) for robot '{robot.name}'")
    return q, v


def integrate(robot, q, v, dt: float = 1.0) -> np.ndarray:
    """``kinegen.integrate``: q ⊕ v dt (``pinocchio.integrate(model, q, v * dt)``): the base by the SE(3)
    exponential of its body twist, the joints (and every coordinate of a fixed-base robot) by addition."""
    from scipy.spatial.transform import Rotation  # SciPy loads on first use
    robot = model_of(robot)
    q, v = _split(robot, q, v)
    v = v * float(dt)
    if not _sizes(robot)[2]:
        return q + v
    lead = np.broadcast_shapes(q.shape[:-1], v.shape[:-1])
    q, v = np.array(np.broadcast_to(q, lead + q.shape[-1:])), np.array(np.broadcast_to(v, lead + v.shape[-1:]))
    R0 = Rotation.from_quat(q[..., 3:7].reshape(-1, 4)).as_matrix().reshape(q.shape[:-1] + (3, 3))
    dR, dp = _se3_exp(v[..., :6])
    R = R0 @ dR
    p = q[..., :3] + np.einsum("...ij,...j->...i", R0, dp)
    quat = Rotation.from_matrix(R.reshape(-1, 3, 3)).as_quat().reshape(q.shape[:-1] + (4,))
    quat *= np.where(np.sum(quat * q[..., 3:7], axis=-1, keepdims=True) < 0, -1.0, 1.0)  # same hemisphere as q
    return np.concatenate([p, quat, q[..., 7:] + v[..., 6:]], axis=-1)


def difference(robot, q0, q1) -> np.ndarray:
    """``kinegen.difference``: v with integrate(q0, v) = q1 (``pinocchio.difference``): the base by the
    SE(3) logarithm of q0⁻¹ q1, the joints by subtraction."""
    from scipy.spatial.transform import Rotation  # SciPy loads on first use
    robot = model_of(robot)
    q0, _ = _split(robot, q0)
    q1, _ = _split(robot, q1)
    if not _sizes(robot)[2]:
        return q1 - q0
    q0, q1 = (np.array(x) for x in np.broadcast_arrays(q0, q1))
    R0 = Rotation.from_quat(q0[..., 3:7].reshape(-1, 4)).as_matrix().reshape(q0.shape[:-1] + (3, 3))
    R1 = Rotation.from_quat(q1[..., 3:7].reshape(-1, 4)).as_matrix().reshape(q1.shape[:-1] + (3, 3))
    R0t = np.swapaxes(R0, -1, -2)
    dR = R0t @ R1
    dp = np.einsum("...ij,...j->...i", R0t, q1[..., :3] - q0[..., :3])
    return np.concatenate([_se3_log(dR, dp), q1[..., 7:] - q0[..., 7:]], axis=-1)


def neutral(robot) -> np.ndarray:
    """The zero configuration: base at the origin with the identity quaternion, joints at 0."""
    q = np.zeros(robot.nq)
    if robot.floating:
        q[6] = 1.0
    return q


def random_configuration(robot, rng: np.random.Generator, n: int | None = None) -> np.ndarray:
    """Random q: base position in [-1, 1]^3, a uniformly random unit quaternion, joints in [-pi, pi]."""
    shape = (robot.nq,) if n is None else (n, robot.nq)
    q = rng.uniform(-np.pi, np.pi, shape)
    if robot.floating:
        q[..., :3] = rng.uniform(-1, 1, q[..., :3].shape)
        quat = rng.normal(size=q[..., 3:7].shape)
        q[..., 3:7] = quat / np.linalg.norm(quat, axis=-1, keepdims=True)
    return q
