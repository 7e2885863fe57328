"""Textbook inverse dynamics in the base frame (Luh, Walker & Paul), one sample at a time.

Geometry comes from the dense reference FK: each joint's axis z and a point o on it (frame k-1 in
standard DH, frame k otherwise), each link's centre of mass c and rotation R. Forward: angular
velocity and acceleration and the acceleration of every centre of mass, gravity entering as an
acceleration -g of the base; backward: Newton and Euler for each link, forces and moments about
the joint axes, projected on z.
"""
from __future__ import annotations

import numpy as np

from .kinematics import base_matrix, link_transforms


def _geometry(chain, q):
    ts = link_transforms(chain, q)
    frames = [base_matrix(chain)] + list(ts)
    axis = [frames[k - 1] if chain.convention == "standard" else frames[k] for k in range(1, len(q) + 1)]
    z = [f[:3, 2] for f in axis]
    o = [f[:3, 3] for f in axis]
    c = [t[:3, :3] @ chain.coms[k] + t[:3, 3] for k, t in enumerate(ts)]
    rot = [t[:3, :3] for t in ts]
    return z, o, c, rot


def _inertia_world(inertia, rot):
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    local = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    return rot @ local @ rot.T


def rnea(chain, masses, inertias, q, qd, qdd, gravity) -> np.ndarray:
    """Joint torques/forces for motion (q, qd, qdd) under ``gravity`` (base frame vector)."""
    q, qd, qdd = (np.asarray(x, dtype=float) for x in (q, qd, qdd))
    z, o, c, rot = _geometry(chain, q)
    world = [_inertia_world(inertias[k], rot[k]) for k in range(len(q))]
    return rnea_world(chain.types, z, o, c, masses, world, qd, qdd, gravity)


def rnea_world(types, z, o, c, masses, inertias_world, qd, qdd, gravity) -> np.ndarray:
    """The recursion on base-frame geometry: joint axes z_k through o_k, link COMs c_k, masses and
    inertias about the COMs (3x3, base frame)."""
    n = len(qd)
    w, dw = np.zeros(3), np.zeros(3)
    a_prev, c_prev = -np.asarray(gravity, dtype=float), o[0]  # base: a point accelerating at -g
    acc, omega, domega = [], [], []
    for k in range(n):
        a_axis = a_prev + np.cross(dw, o[k] - c_prev) + np.cross(w, np.cross(w, o[k] - c_prev))
        if types[k] == "R":
            w_new = w + z[k] * qd[k]
            dw_new = dw + z[k] * qdd[k] + np.cross(w, z[k]) * qd[k]
            a_c = a_axis + np.cross(dw_new, c[k] - o[k]) + np.cross(w_new, np.cross(w_new, c[k] - o[k]))
        else:
            w_new, dw_new = w, dw
            a_c = (a_axis + z[k] * qdd[k] + 2 * np.cross(w, z[k]) * qd[k]
                   + np.cross(dw_new, c[k] - o[k]) + np.cross(w_new, np.cross(w_new, c[k] - o[k])))
        w, dw, a_prev, c_prev = w_new, dw_new, a_c, c[k]
        acc.append(a_c)
        omega.append(w)
        domega.append(dw)
    tau = np.zeros(n)
    f, nm = np.zeros(3), np.zeros(3)
    for k in range(n - 1, -1, -1):
        inertia = inertias_world[k]
        force = masses[k] * acc[k]
        moment = inertia @ domega[k] + np.cross(omega[k], inertia @ omega[k])
        o_next = o[k + 1] if k + 1 < n else o[k]
        nm = moment + nm + np.cross(c[k] - o[k], force) + np.cross(o_next - o[k], f)
        f = force + f
        tau[k] = z[k] @ nm if types[k] == "R" else z[k] @ f
    return tau


def mass_matrix(chain, masses, inertias, q) -> np.ndarray:
    """M(q) column by column: rnea with one unit acceleration, no velocity, no gravity."""
    n = len(q)
    return np.array([rnea(chain, masses, inertias, q, np.zeros(n), e, np.zeros(3)) for e in np.eye(n)]).T


def kinetic_energy(chain, masses, inertias, q, qd) -> float:
    """1/2 sum m v_c^2 + 1/2 omega^T I omega, velocities by the same forward recursion."""
    return float(np.sum(link_kinetic_energies(chain, masses, inertias, q, qd)))


def link_kinetic_energies(chain, masses, inertias, q, qd) -> np.ndarray:
    """Each link's 1/2 m v_c^2 + 1/2 omega^T I omega."""
    q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
    z, o, c, rot = _geometry(chain, q)
    w, v_prev, c_prev = np.zeros(3), np.zeros(3), o[0]
    out = []
    for k in range(len(q)):
        v_axis = v_prev + np.cross(w, o[k] - c_prev)
        if chain.types[k] == "R":
            w = w + z[k] * qd[k]
            v_c = v_axis + np.cross(w, c[k] - o[k])
        else:
            v_c = v_axis + z[k] * qd[k] + np.cross(w, c[k] - o[k])
        out.append(0.5 * masses[k] * v_c @ v_c + 0.5 * w @ _inertia_world(inertias[k], rot[k]) @ w)
        v_prev, c_prev = v_c, c[k]
    return np.array(out)


def equivalent_inertia(chain, masses, inertias, q) -> np.ndarray:
    """Axial inertia of links i..N about joint i's axis (revolute) or the mass they carry (prismatic)."""
    z, o, c, rot = _geometry(chain, q)
    n = len(q)
    out = np.zeros(n)
    for i in range(n):
        for j in range(i, n):
            if chain.types[i] == "P":
                out[i] += masses[j]
                continue
            r = c[j] - o[i]
            about = _inertia_world(inertias[j], rot[j]) + masses[j] * (r @ r * np.eye(3) - np.outer(r, r))
            out[i] += z[i] @ about @ z[i]
    return out


def drive_torques(chain, qd, qdd) -> np.ndarray:
    """Rotor inertia, viscous and Coulomb friction referred to the joints, joint by joint."""
    tau = np.zeros(len(qd))
    for k, (g, jm, b, pos, neg) in enumerate(chain.drives):
        motor_rate = g * qd[k]
        coulomb = pos if motor_rate > 0 else (neg if motor_rate < 0 else 0.0)
        tau[k] = g * g * jm * qdd[k] + g * g * b * qd[k] + g * coulomb
    return tau
