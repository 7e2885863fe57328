"""Velocities, accelerations, Jacobians and statics from the dense FK by finite differences.

Independent of the symbolic code: everything is derived from ``kinematics.link_transforms`` by
five-point central differences (error O(h^4)), angular rates from Poisson's equation
Omega = Rdot R^T and Omegadot = Rddot R^T + Rdot Rdot^T, and joint torques by virtual work.
"""
from __future__ import annotations

import numpy as np

from .kinematics import base_matrix, link_transforms

H1 = 1e-3  # step of the first-derivative stencil
H2 = 2e-3  # step of the second-derivative stencil


def _d1(f, h: float = H1):
    return (f(-2 * h) - 8 * f(-h) + 8 * f(h) - f(2 * h)) / (12 * h)


def _d2(f, h: float = H2):
    return (-f(-2 * h) + 16 * f(-h) - 30 * f(0.0) + 16 * f(h) - f(2 * h)) / (12 * h * h)


def vee(m: np.ndarray) -> np.ndarray:
    """Dual vector of the skew part of a 3x3 matrix."""
    s = 0.5 * (m - m.T)
    return np.array([s[2, 1], s[0, 2], s[1, 0]])


def frame(chain, q, link: int) -> np.ndarray:
    """T_link (base frame), link 0 being the base."""
    return base_matrix(chain) if link == 0 else link_transforms(chain, q)[link - 1]


def point(chain, q, link: int, local) -> np.ndarray:
    return (frame(chain, q, link) @ np.append(local, 1.0))[:3]


def jacobian(chain, q, link: int, local) -> np.ndarray:
    """[dx/dq; omega columns] of a point fixed in ``link``, (6, N), by central differences."""
    q = np.asarray(q, dtype=float)
    n = len(q)
    out = np.zeros((6, n))
    rot = frame(chain, q, link)[:3, :3]
    for k in range(n):
        e = np.zeros(n)
        e[k] = 1.0
        out[:3, k] = _d1(lambda h: point(chain, q + h * e, link, local))
        out[3:, k] = vee(_d1(lambda h: frame(chain, q + h * e, link)[:3, :3]) @ rot.T)
    return out


def motion(chain, q, qd, qdd, link: int, local):
    """(v, omega, a, alpha) of a point of ``link`` along q(t) = q + qd t + qdd t^2 / 2 at t = 0."""
    q, qd, qdd = (np.asarray(x, dtype=float) for x in (q, qd, qdd))
    traj = lambda t: q + qd * t + 0.5 * qdd * t * t
    x = lambda t: point(chain, traj(t), link, local)
    r = lambda t: frame(chain, traj(t), link)[:3, :3]
    rot, rd, rdd = r(0.0), _d1(r), _d2(r)
    return _d1(x), vee(rd @ rot.T), _d2(x), vee(rdd @ rot.T + rd @ rd.T)


def star_matrices(chain, q) -> np.ndarray:
    """Q*_k = F Q_k F^-1 by dense products, F the frame whose z axis is joint k's (N, 4, 4)."""
    ts = link_transforms(chain, q)
    frames = [base_matrix(chain)] + list(ts)
    out = []
    for k, kind in enumerate(chain.types, start=1):
        f = frames[k - 1] if chain.convention == "standard" else frames[k]
        gen = np.zeros((4, 4))
        if kind == "R":
            gen[0, 1], gen[1, 0] = -1.0, 1.0
        else:
            gen[2, 3] = 1.0
        out.append(f @ gen @ np.linalg.inv(f))
    return np.array(out)


def star_rates(chain, q, qd) -> np.ndarray:
    """Qdot*_k = D_{k-1} Q*_k - Q*_k D_{k-1} with D_{k-1} = sum_{i<k} Q*_i qd_i, dense (N, 4, 4)."""
    qs = star_matrices(chain, q)
    d = np.zeros((4, 4))
    out = []
    for k in range(len(qs)):
        out.append(d @ qs[k] - qs[k] @ d)
        d = d + qs[k] * qd[k]
    return np.array(out)


def statics(chain, q, wrenches) -> np.ndarray:
    """Actuator torques holding wrenches [F; M] (base frame) applied at each link's COM, by virtual
    work with finite-difference Jacobians: tau = -sum_n J_n^T w_n."""
    tau = np.zeros(len(q))
    for n in range(1, len(q) + 1):
        tau -= jacobian(chain, q, n, chain.coms[n - 1]).T @ np.asarray(wrenches[n - 1], dtype=float)
    return tau
