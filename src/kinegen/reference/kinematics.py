"""Forward kinematics by dense 4x4 products, one sample at a time (the test oracle).

Written from the DH definitions alone: standard (Paul) A = Rz(θ) Tz(d) Tx(a) Rx(α), modified (Craig)
A = Rx(α) Tx(a) Rz(θ) Tz(d); constant frames from xyz and roll-pitch-yaw (R = Rz(y) Ry(p) Rx(r)).
"""
from __future__ import annotations

import numpy as np


def rot_x(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    m = np.eye(4)
    m[1:3, 1:3] = [[c, -s], [s, c]]
    return m


def rot_y(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    m = np.eye(4)
    m[0, 0], m[0, 2], m[2, 0], m[2, 2] = c, s, -s, c
    return m


def rot_z(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    m = np.eye(4)
    m[0:2, 0:2] = [[c, -s], [s, c]]
    return m


def trans(x: float, y: float, z: float) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def frame(xyz, rpy) -> np.ndarray:
    """Trans(xyz) Rz(y) Ry(p) Rx(r); ``rpy`` may instead be a rotation matrix (3, 3)."""
    rpy = np.asarray(rpy, dtype=float)
    if rpy.shape == (3, 3):
        m = trans(*xyz)
        m[:3, :3] = rpy
        return m
    r, p, y = rpy
    return trans(*xyz) @ rot_z(y) @ rot_y(p) @ rot_x(r)


def dh(convention: str, theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    if convention == "standard":
        return rot_z(theta) @ trans(0, 0, d) @ trans(a, 0, 0) @ rot_x(alpha)
    if convention == "modified":
        return rot_x(alpha) @ trans(a, 0, 0) @ rot_z(theta) @ trans(0, 0, d)
    raise ValueError(f"unknown convention {convention!r}")


def joint_transforms(chain, q) -> list[np.ndarray]:
    """A_1 … A_N for joint values q."""
    out = []
    if chain.convention == "paul-schaffa":  # body matrix K, then the joint matrix about z
        for k, kind in enumerate(chain.types):
            motion = rot_z(q[k] + chain.offset[k]) if kind == "R" else trans(0, 0, q[k] + chain.offset[k])
            out.append(frame(*chain.placements[k]) @ motion)
        return out
    for k, kind in enumerate(chain.types):
        theta = q[k] + chain.offset[k] if kind == "R" else chain.theta[k]
        d = chain.d[k] if kind == "R" else q[k] + chain.offset[k]
        out.append(dh(chain.convention, theta, d, chain.a[k], chain.alpha[k]))
    return out


def base_matrix(chain) -> np.ndarray:
    return np.eye(4) if chain.base is None else frame(*chain.base)


def link_transforms(chain, q) -> np.ndarray:
    """T_k = base A_1 … A_k for k = 1..N, shape (N, 4, 4)."""
    t = base_matrix(chain)
    out = []
    for a in joint_transforms(chain, q):
        t = t @ a
        out.append(t)
    return np.array(out)


def fk(chain, q) -> np.ndarray:
    """Tool pose base A_1 … A_N tool."""
    t = link_transforms(chain, q)[-1]
    return t if chain.tool is None else t @ frame(*chain.tool)


def points(chain, q) -> np.ndarray:
    """Points of interest in the base frame, shape (npoints, 3)."""
    ts = link_transforms(chain, q)
    base = base_matrix(chain)
    out = []
    for link, xyz in chain.points:
        t = base if link == 0 else ts[link - 1]
        out.append((t @ np.append(xyz, 1.0))[:3])
    return np.array(out).reshape(len(chain.points), 3)
