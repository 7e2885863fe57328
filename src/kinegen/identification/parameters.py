"""Standard inertial parameters <-> the robot file's mass, centre of mass and inertia at the COM.

pi_k = [XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, M] about the origin of the robot file's frame k, in its
axes (Khalil & Dombre 2002, Sec. 9.3): I_o = I_c + m (c.c 1 - c c^T) (parallel axes), (MX, MY, MZ)
= m c; then the joint's friction and drive parameters the file asks for (``friction = [...]``):
Ia = G^2 Jm, Fv = G^2 B, Fc = |G| (Tc+ - Tc-)/2 and Fo = G (Tc+ + Tc-)/2 from its drive data, so
that Ia qdd + Fv qd + Fc sign(qd) + Fo equals ``drive_torques`` whenever the joint moves.
"""
from __future__ import annotations

import numpy as np

from ..derive.regressor import FRICTION, STANDARD, parameter_names
from ..model import Robot, numeric_chain

__all__ = ["STANDARD", "FRICTION", "parameter_names", "standard_parameters", "inertial_data"]


def standard_parameters(robot: Robot) -> np.ndarray:
    """The robot file's inertial (and asked-for friction) data as the standard parameter vector,
    in :func:`parameter_names` order (parameters at their default values; the numbers of
    :func:`kinegen.model.numeric_chain`)."""
    chain = numeric_chain(robot)
    out = []
    for m, c, (ixx, iyy, izz, ixy, ixz, iyz), drive in zip(chain.masses, chain.coms, chain.inertias, chain.drives):
        i_c = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        i_o = i_c + m * (c @ c * np.eye(3) - np.outer(c, c))
        out += [i_o[0, 0], i_o[0, 1], i_o[0, 2], i_o[1, 1], i_o[1, 2], i_o[2, 2], *(m * c), m]
        g, jm, b, pos, neg = drive  # no drive data: G = 1 and zeros, so every friction value is 0
        values = {"Ia": g * g * jm, "Fv": g * g * b, "Fc": abs(g) * (pos - neg) / 2, "Fo": g * (pos + neg) / 2}
        out += [values[f] for f in robot.friction]
    return np.array(out, dtype=float)


def inertial_data(robot: Robot, pi) -> list[dict]:
    """Per link, the robot file's form of a standard parameter vector: mass, com (None when the mass
    is zero) and the inertia about the COM [Ixx, Iyy, Izz, Ixy, Ixz, Iyz], plus the friction values."""
    pi = np.asarray(pi, dtype=float)
    width = len(STANDARD) + len(robot.friction)
    if pi.shape != (width * robot.dof,):
        raise ValueError(f"expected {width * robot.dof} standard parameters ({', '.join(parameter_names(robot)[:3])}, "
                         f"...), got shape {pi.shape}")
    out = []
    for k in range(robot.dof):
        xx, xy, xz, yy, yz, zz, mx, my, mz, m = pi[k * width:k * width + len(STANDARD)]
        i_o = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        c = np.array([mx, my, mz]) / m if m != 0 else None
        i_c = i_o - m * (c @ c * np.eye(3) - np.outer(c, c)) if c is not None else i_o
        out.append({"mass": float(m), "com": None if c is None else c.tolist(),
                    "inertia": [i_c[0, 0], i_c[1, 1], i_c[2, 2], i_c[0, 1], i_c[0, 2], i_c[1, 2]],
                    "friction": dict(zip(robot.friction, pi[k * width + len(STANDARD):(k + 1) * width].tolist()))})
    return out
