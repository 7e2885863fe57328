"""ZYZ Euler angles of the tool and the report's direct/inverse position problem (Section 1.6).

R = Rz(θ1) Ry(θ2) Rz(θ3). Direct problem (matrix → angles): c2 = r33, s2 = +√(r13² + r23²) (the
report's convention s2 ≥ 0), θ1 = atan2(r23, r13), θ3 = atan2(r32, −r31). At s2 = 0 only
θ1 + θ3 (θ2 = 0) or θ1 − θ3 (θ2 = π) is defined: atan2(r21, r22) or atan2(−r21, r22); the other
combination is kept from the current angles ``prev``, as the report does.
"""
from __future__ import annotations

import numpy as np

from ..spatial import check_pose, wrap
from .common import kernels_for


def zyz_to_matrix(angles) -> np.ndarray:
    """R = Rz(θ1) Ry(θ2) Rz(θ3) of angles (3,) or (n, 3), radians (the report's inverse problem)."""
    a = np.asarray(angles, dtype=float)
    if a.shape[-1] != 3 or not np.all(np.isfinite(a)):
        raise ValueError(f"ZYZ angles must be finite, of shape (3,) or (n, 3); got shape {a.shape}")
    c1, c2, c3 = np.cos(a[..., 0]), np.cos(a[..., 1]), np.cos(a[..., 2])
    s1, s2, s3 = np.sin(a[..., 0]), np.sin(a[..., 1]), np.sin(a[..., 2])
    return np.stack([
        np.stack([c1 * c2 * c3 - s1 * s3, -c1 * c2 * s3 - c3 * s1, c1 * s2], -1),
        np.stack([s1 * c2 * c3 + c1 * s3, -s1 * c2 * s3 + c1 * c3, s1 * s2], -1),
        np.stack([-c3 * s2, s2 * s3, c2], -1)], -2)


def matrix_to_zyz(R, prev=None, tol: float = 1e-12) -> np.ndarray:
    """ZYZ angles (3,) or (n, 3) of rotation(s) R (the report's direct problem), s2 ≥ 0."""
    R = np.asarray(R, dtype=float)
    if R.shape[-2:] != (3, 3) or not np.all(np.isfinite(R)):
        raise ValueError(f"R must be a finite (3, 3) or (n, 3, 3) array; got shape {R.shape}")
    s2 = np.hypot(R[..., 0, 2], R[..., 1, 2])
    out = np.stack([np.arctan2(R[..., 1, 2], R[..., 0, 2]), np.arctan2(s2, R[..., 2, 2]),
                    np.arctan2(R[..., 2, 1], -R[..., 2, 0])], -1)
    lock = s2 <= tol
    if np.any(lock):
        p = np.zeros(out.shape) if prev is None else np.broadcast_to(np.asarray(prev, dtype=float), out.shape)
        up = R[..., 2, 2] > 0  # θ2 = 0: θ1 + θ3 known; θ2 = π: θ1 − θ3 known
        known = np.where(up, np.arctan2(R[..., 1, 0], R[..., 1, 1]), np.arctan2(-R[..., 1, 0], R[..., 1, 1]))
        sgn = np.where(up, 1.0, -1.0)
        free = p[..., 0] - sgn * p[..., 2]  # the combination the pose does not fix
        known = (p[..., 0] + sgn * p[..., 2]) + wrap(known - (p[..., 0] + sgn * p[..., 2]))
        t1, t3 = (known + free) / 2, sgn * (known - free) / 2
        out = np.where(lock[..., None], np.stack([t1, np.where(up, 0.0, np.pi), t3], -1), out)
    return out


def pose_to_matrix(xyz, zyz) -> np.ndarray:
    """The tool pose M0t from TCP position and ZYZ angles (n, 3) or (3,)."""
    xyz = np.asarray(xyz, dtype=float)
    R = zyz_to_matrix(zyz)
    T = np.zeros(R.shape[:-2] + (4, 4))
    T[..., :3, :3], T[..., :3, 3], T[..., 3, 3] = R, xyz, 1.0
    return T


def tool_pose(robot, q, prev=None, backend: str = "c", params=None) -> tuple[np.ndarray, np.ndarray]:
    """Direct position problem of the report's flow chart: joints → (TCP position, ZYZ angles)."""
    k = kernels_for(robot, backend, params)
    T = k.fk(np.asarray(q, dtype=float))
    return T[..., :3, 3], matrix_to_zyz(T[..., :3, :3], prev)


def joints_for_pose(robot, xyz, zyz, q_prev=None, backend: str = "c", params=None):
    """Inverse position problem: (TCP position, ZYZ angles) → all 8 joint solutions (``analytic``)."""
    from .analytic import analytic
    return analytic(robot, check_pose(pose_to_matrix(xyz, zyz)), q_prev, backend=backend, params=params)
