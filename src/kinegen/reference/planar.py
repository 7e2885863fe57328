"""Planar 3-RRR reference: Lagrange multipliers on all seven bodies (not DeNOC).

Each body b has absolute coordinates q_b = (x, y, φ) of its mass centre; 18 pin equations
(r_i + R_i s_i − r_k − R_k s_k = 0) and 3 drivers (φ_proximal,j − θ_j(t) = 0) close the system:
positions by Newton on Φ(q, t) = 0 (SciPy), velocities from Φ_q q̇ = ν, accelerations from
Φ_q q̈ = γ, and the multipliers from Φ_qᵀ λ = Q − M q̈; the actuator torques are −λ of the drivers.
Works on plain numbers: ``geometry`` is the dict of ``PlanarParallel.numbers``.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import root

E = np.array([[0.0, -1.0], [1.0, 0.0]])


def _R(phi: float) -> np.ndarray:
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[c, -s], [s, c]])


class ThreeRRR:
    """Bodies 0-2: proximal links, 3-5: distal links, 6: the platform."""

    def __init__(self, geometry: dict):
        g = geometry
        self.g = g
        L1, L2, r = g["L1"], g["L2"], g["r"]
        self.pins = []  # (body i, s_i, body k or None for ground, s_k or ground point)
        for j in range(3):
            self.pins.append((j, np.array([-L1 / 2, 0.0]), None, g["base"][j]))
            self.pins.append((j, np.array([L1 / 2, 0.0]), 3 + j, np.array([-L2 / 2, 0.0])))
            a = g["attach"][j]
            self.pins.append((3 + j, np.array([L2 / 2, 0.0]), 6, r * np.array([np.cos(a), np.sin(a)])))
        self.mass = np.array([g["m1"]] * 3 + [g["m2"]] * 3 + [g["mp"]])
        self.inertia = np.array([g["I1"]] * 3 + [g["I2"]] * 3 + [g["Ip"]])
        self.M = np.diag(np.ravel(np.column_stack([self.mass, self.mass, self.inertia])))

    def phi(self, q: np.ndarray, theta: np.ndarray) -> np.ndarray:
        Q = q.reshape(7, 3)
        out = []
        for i, si, k, sk in self.pins:
            pi = Q[i, :2] + _R(Q[i, 2]) @ si
            pk = sk if k is None else Q[k, :2] + _R(Q[k, 2]) @ sk
            out.extend(pi - pk)
        out.extend(Q[:3, 2] - theta)
        return np.array(out)

    def jac(self, q: np.ndarray) -> np.ndarray:
        Q = q.reshape(7, 3)
        J = np.zeros((21, 21))
        for row, (i, si, k, sk) in enumerate(self.pins):
            J[2 * row:2 * row + 2, 3 * i:3 * i + 2] = np.eye(2)
            J[2 * row:2 * row + 2, 3 * i + 2] = _R(Q[i, 2]) @ E @ si
            if k is not None:
                J[2 * row:2 * row + 2, 3 * k:3 * k + 2] = -np.eye(2)
                J[2 * row:2 * row + 2, 3 * k + 2] = -_R(Q[k, 2]) @ E @ sk
        for j in range(3):
            J[18 + j, 3 * j + 2] = 1.0
        return J

    def gamma(self, q, qd, theta_dd) -> np.ndarray:
        Q, Qd = q.reshape(7, 3), qd.reshape(7, 3)
        out = []
        for i, si, k, sk in self.pins:
            gi = _R(Q[i, 2]) @ si * Qd[i, 2] ** 2
            gk = np.zeros(2) if k is None else _R(Q[k, 2]) @ sk * Qd[k, 2] ** 2
            out.extend(gi - gk)
        out.extend(theta_dd)
        return np.array(out)

    def initial(self, theta: np.ndarray, pose: np.ndarray) -> np.ndarray:
        """Coordinates from the actuated angles and a platform pose (the assembly mode's guess)."""
        g = self.g
        q = np.zeros((7, 3))
        for j in range(3):
            u = np.array([np.cos(theta[j]), np.sin(theta[j])])
            elbow = g["base"][j] + g["L1"] * u
            a = pose[2] + g["attach"][j]
            vertex = pose[:2] + g["r"] * np.array([np.cos(a), np.sin(a)])
            q[j] = [*(g["base"][j] + g["L1"] / 2 * u), theta[j]]
            q[3 + j] = [*((elbow + vertex) / 2), np.arctan2(*(vertex - elbow)[::-1])]
        q[6] = pose
        return q.ravel()

    def solve_position(self, theta, guess) -> np.ndarray:
        sol = root(lambda q: self.phi(q, theta), guess, jac=self.jac, method="hybr", options={"xtol": 1e-15})
        return sol.x

    def state(self, q, theta_d, theta_dd):
        """(q̇, q̈) for the drivers' rates and accelerations."""
        J = self.jac(q)
        nu = np.r_[np.zeros(18), theta_d]
        qd = np.linalg.solve(J, nu)
        qdd = np.linalg.solve(J, self.gamma(q, qd, theta_dd))
        return qd, qdd

    def torques(self, q, qd, qdd, gravity, wrench=None) -> np.ndarray:
        """Actuator torques: −λ of the drivers from Φ_qᵀ λ = Q − M q̈."""
        Qf = np.zeros(21)
        for b in range(7):
            Qf[3 * b:3 * b + 2] = self.mass[b] * np.asarray(gravity)
        if wrench is not None:  # [n, f_x, f_y] on the platform at P: body 6 has (x, y, φ) at 18, 19, 20
            Qf[18:20] += wrench[1:]
            Qf[20] += wrench[0]
        lam = np.linalg.solve(self.jac(q).T, Qf - self.M @ qdd)
        return -lam[18:]

    def energy_rate(self, q, qd, qdd, gravity) -> float:
        """d(T + V)/dt = Σ m v·a + I φ̇ φ̈ − m g·v."""
        Qd, Qdd = qd.reshape(7, 3), qdd.reshape(7, 3)
        return float(sum(self.mass[b] * (Qd[b, :2] @ Qdd[b, :2] - np.asarray(gravity) @ Qd[b, :2])
                         + self.inertia[b] * Qd[b, 2] * Qdd[b, 2] for b in range(7)))
