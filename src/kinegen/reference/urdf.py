"""URDF reference: kinematics and inverse dynamics straight from a URDF's joints and inertials.

Independent of kinegen's import (no SymPy, no axis frames, no merging): the document is read with
ElementTree (test and built-in files only, trusted), every link frame is the URDF's
C_child = C_parent · Origin · Rot_axis(q) with Rodrigues' formula, the bodies fixed to a moving
link are summed in the base frame at run time, and the torques come from the textbook recursion
on base-frame geometry (joint axis C_k a_k through the origin of C_k).
"""
from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from .dynamics import rnea_world


def _vec(el, key, default="0 0 0"):
    return np.array([float(v) for v in (el.get(key, default) if el is not None else default).split()])


def _origin(el) -> np.ndarray:
    o = el.find("origin") if el is not None else None
    xyz, (r, p, y) = _vec(o, "xyz"), _vec(o, "rpy")
    cr, sr, cp, sp_, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    m = np.eye(4)
    m[:3, :3] = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]]) @ np.array(
        [[cp, 0, sp_], [0, 1, 0], [-sp_, 0, cp]]) @ np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    m[:3, 3] = xyz
    return m


def _rodrigues(axis, angle) -> np.ndarray:
    a = axis / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


class UrdfChain:
    """The chain base -> tip of a URDF, evaluated numerically."""

    def __init__(self, text: str, base: str, tip: str):
        root = ET.fromstring(text)
        self.links = {l.get("name"): l for l in root.findall("link")}
        joints = root.findall("joint")
        self.parent_joint = {j.find("child").get("link"): j for j in joints}
        self.children = {}
        for j in joints:
            self.children.setdefault(j.find("parent").get("link"), []).append(j)
        path, link = [], tip
        while link != base:
            j = self.parent_joint[link]
            path.append(j)
            link = j.find("parent").get("link")
        self.path = path[::-1]
        self.movable = [j for j in self.path if j.get("type") != "fixed"]
        self.types = tuple("P" if j.get("type") == "prismatic" else "R" for j in self.movable)
        on_path = {j.get("name") for j in self.path}
        self._off = lambda j: j.get("name") not in on_path

    @property
    def dof(self) -> int:
        return len(self.movable)

    def _axis(self, j) -> np.ndarray:
        a = j.find("axis")
        v = _vec(a, "xyz", "1 0 0") if a is not None else np.array([1.0, 0, 0])
        return v / np.linalg.norm(v)

    def walk(self, q):
        """[(joint, frame C after the joint)] along the path, and the tip frame."""
        C, out, k = np.eye(4), [], 0
        for j in self.path:
            C = C @ _origin(j)
            if j.get("type") != "fixed":
                motion = np.eye(4)
                if j.get("type") == "prismatic":
                    motion[:3, 3] = self._axis(j) * q[k]
                else:
                    motion[:3, :3] = _rodrigues(self._axis(j), q[k])
                C = C @ motion
                k += 1
            out.append((j, C.copy()))
        return out, C

    def fk(self, q) -> np.ndarray:
        return self.walk(np.asarray(q, dtype=float))[1]

    def jacobian(self, q, h: float = 1e-3) -> np.ndarray:
        """[v; ω] of the tip by fourth-order central differences: v of its origin, ω from Ṙ Rᵀ."""
        q = np.asarray(q, dtype=float)
        cols = []
        for k in range(len(q)):
            e = np.zeros(len(q))
            e[k] = h
            d = (-self.fk(q + 2 * e) + 8 * self.fk(q + e) - 8 * self.fk(q - e) + self.fk(q - 2 * e)) / (12 * h)
            v = d[:3, 3]
            S = d[:3, :3] @ self.fk(q)[:3, :3].T
            cols.append(np.r_[v, S[2, 1], S[0, 2], S[1, 0]])
        return np.array(cols).T

    def _bodies(self, link: str, C: np.ndarray) -> list[tuple[float, np.ndarray, np.ndarray]]:
        """(mass, COM, inertia about the COM) in the base frame of the link and its fixed, off-path children."""
        out = []
        inertial = self.links[link].find("inertial")
        if inertial is not None:
            X = C @ _origin(inertial)
            m = float(inertial.find("mass").get("value"))
            i = {k: float(inertial.find("inertia").get(k)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
            I = np.array([[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]], [i["ixz"], i["iyz"], i["izz"]]])
            out.append((m, X[:3, 3], X[:3, :3] @ I @ X[:3, :3].T))
        for j in self.children.get(link, []):
            if self._off(j) and j.get("type") == "fixed":
                out += self._bodies(j.find("child").get("link"), C @ _origin(j))
        return out

    def rnea(self, q, qd, qdd, gravity=(0, 0, -9.81)) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        frames, _ = self.walk(q)
        z, o, bodies = [], [], []
        for j, C in frames:
            if j.get("type") != "fixed":
                z.append(C[:3, :3] @ self._axis(j))
                o.append(C[:3, 3])
                bodies.append([])
            if bodies:  # the link after a movable joint, and every link fixed to it along the path
                bodies[-1] += self._bodies(j.find("child").get("link"), C)
        masses, coms, inertias = [], [], []
        for group in bodies:
            m = sum(b[0] for b in group)
            c = sum(b[0] * b[1] for b in group) / m if m else np.zeros(3)
            I = sum(b[2] + b[0] * (np.dot(b[1] - c, b[1] - c) * np.eye(3) - np.outer(b[1] - c, b[1] - c))
                    for b in group) if group else np.zeros((3, 3))
            masses.append(m)
            coms.append(c)
            inertias.append(I)
        return rnea_world(self.types, z, o, coms, masses, inertias, qd, qdd, gravity)

    def mass_matrix(self, q) -> np.ndarray:
        n = self.dof
        return np.array([self.rnea(q, np.zeros(n), e, (0, 0, 0)) for e in np.eye(n)]).T
