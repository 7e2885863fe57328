"""Poses of the mobile plate: 4x4 transforms from and to x, y, z and the paper's Euler angles.

Merlet's (ψ, θ, φ) are z-x-z angles, R = Rz(ψ) Rx(θ) Rz(φ) (SciPy's intrinsic "ZXZ").
"""
from __future__ import annotations

import warnings

import numpy as np

from ..spatial import check_pose


def pose_from_euler(X, degrees: bool = False) -> np.ndarray:
    """T (4, 4) of X = [x, y, z, ψ, θ, φ] (or (n, 4, 4) of (n, 6))."""
    from scipy.spatial.transform import Rotation  # SciPy loads on first use
    X = np.asarray(X, dtype=float)
    if X.shape[-1] != 6 or X.ndim not in (1, 2):
        raise ValueError(f"X has shape {X.shape}; expected (6,) or (n, 6): x, y, z, psi, theta, phi")
    T = np.zeros(X.shape[:-1] + (4, 4))
    T[..., :3, :3] = Rotation.from_euler("ZXZ", X[..., 3:], degrees=degrees).as_matrix()
    T[..., :3, 3] = X[..., :3]
    T[..., 3, 3] = 1.0
    return T


def euler_from_pose(T, degrees: bool = False) -> np.ndarray:
    """X = [x, y, z, ψ, θ, φ] of a pose; at θ = 0 (gimbal lock) φ is 0 and ψ carries ψ + φ."""
    from scipy.spatial.transform import Rotation  # SciPy loads on first use
    T = check_pose(T)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # SciPy's gimbal-lock notice: handled as documented
        angles = Rotation.from_matrix(T[..., :3, :3]).as_euler("ZXZ", degrees=degrees)
    return np.concatenate([T[..., :3, 3], angles], axis=-1)


def pose_from_rotvec(X) -> np.ndarray:
    """T of X = [x, y, z, θ v] (rotation vector, Reboulet's parametrisation, Merlet Eq. 12)."""
    from scipy.spatial.transform import Rotation  # SciPy loads on first use
    T = np.eye(4)
    T[:3, :3] = Rotation.from_rotvec(np.asarray(X[3:], dtype=float)).as_matrix()
    T[:3, 3] = X[:3]
    return T


def rotvec_from_pose(T) -> np.ndarray:
    from scipy.spatial.transform import Rotation  # SciPy loads on first use
    return np.concatenate([T[:3, 3], Rotation.from_matrix(T[:3, :3]).as_rotvec()])


def pose_from_points(platform_points: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The rigid pose carrying three platform points (platform frame) onto three points (base frame):
    orthonormal frames of the two triangles, R = F(points) F(platform)ᵀ (exact for congruent
    triangles). Batched over a leading axis of ``points`` (n, 3, 3)."""
    def frame(P):
        e1 = P[..., 1, :] - P[..., 0, :]
        e1 = e1 / np.linalg.norm(e1, axis=-1, keepdims=True)
        e3 = np.cross(e1, P[..., 2, :] - P[..., 0, :])
        e3 = e3 / np.linalg.norm(e3, axis=-1, keepdims=True)
        return np.stack([e1, np.cross(e3, e1), e3], axis=-1)
    R = frame(points) @ np.swapaxes(frame(platform_points), -1, -2)
    T = np.zeros(points.shape[:-2] + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = points[..., 0, :] - R @ platform_points[0]
    T[..., 3, 3] = 1.0
    return T
