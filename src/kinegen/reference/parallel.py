"""Gough–Stewart platform reference: leg lengths by dense products, Jacobians by finite differences.

Independent of kinegen's symbolic derivation: rotations are products of elementary rotations,
rotation perturbations are matrix exponentials (scipy.linalg.expm), and derivatives are
fourth-order central differences.
"""
from __future__ import annotations

import numpy as np
from scipy.linalg import expm


def rot(axis: str, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "z":
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    raise ValueError(axis)


def pose_zxz(X) -> np.ndarray:
    """T of X = [x, y, z, ψ, θ, φ], R = Rz(ψ) Rx(θ) Rz(φ)."""
    T = np.eye(4)
    T[:3, :3] = rot("z", X[3]) @ rot("x", X[4]) @ rot("z", X[5])
    T[:3, 3] = X[:3]
    return T


def leg_lengths(base: np.ndarray, platform: np.ndarray, T: np.ndarray) -> np.ndarray:
    """ρ_i = ‖OC + R CB_i − OA_i‖, one leg at a time."""
    return np.array([np.linalg.norm(T[:3, 3] + T[:3, :3] @ b - a) for a, b in zip(base, platform)])


def _d4(f, h: float) -> np.ndarray:
    """Fourth-order central difference of f at 0."""
    return (-f(2 * h) + 8 * f(h) - 8 * f(-h) + f(-2 * h)) / (12 * h)


def inverse_jacobian(base, platform, T, h: float = 1e-3) -> np.ndarray:
    """∂ρ/∂[v; ω]: translate C along e_k, or rotate by exp(h [e_k]×) in the base frame."""
    cols = []
    for k in range(6):
        def moved(t, k=k):
            M = T.copy()
            if k < 3:
                M[k, 3] += t
            else:
                w = np.zeros(3)
                w[k - 3] = t
                M[:3, :3] = expm(np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])) @ T[:3, :3]
            return leg_lengths(base, platform, M)
        cols.append(_d4(moved, h))
    return np.array(cols).T


def euler_inverse_jacobian(base, platform, X, h: float = 1e-4) -> np.ndarray:
    """∂ρ/∂X for X = [x, y, z, ψ, θ, φ]."""
    X = np.asarray(X, dtype=float)
    return np.array([_d4(lambda t, k=k: leg_lengths(base, platform, pose_zxz(X + t * np.eye(6)[k])), h)
                     for k in range(6)]).T
