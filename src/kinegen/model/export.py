"""``kinegen export ROBOT --format urdf``: a kinegen robot as a URDF, for the usual viewers and tools.

Each joint matrix is split A_k = Pre_k · M(q_k + offset_k) · Post_k with M = Rz (R) or Tz (P):
standard DH Pre = I (Rz(θ) for P), Post = Tz(d) Tx(a) Rx(α); modified DH Pre = Rx(α) Tx(a)
(· Rz(θ) for P), Post = Tz(d) (I for P); Paul–Schaffa Pre = K, Post = I. URDF joint k is then
origin Post_{k-1} · Pre_k · M(offset_k) (Post_0 = the base frame), axis z, and URDF link k is
kinegen's frame k times Post_k⁻¹, so inertial data move by Post_k. The tool frame and the points
of interest become fixed joints. Values are the robot's parameter defaults (or ``params``).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

import numpy as np
import sympy as sp
from scipy.spatial.transform import Rotation

from ..errors import ModelError
from .numeric import param_vector
from .types import Robot


def _rz(t) -> sp.Matrix:
    c, s = sp.cos(t), sp.sin(t)
    return sp.Matrix([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def _rx(t) -> sp.Matrix:
    c, s = sp.cos(t), sp.sin(t)
    return sp.Matrix([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def _t(x=0, y=0, z=0) -> sp.Matrix:
    m = sp.eye(4)
    m[:3, 3] = sp.Matrix([x, y, z])
    return m


def split(robot: Robot, k: int) -> tuple[sp.Matrix, sp.Matrix]:
    """(Pre_k · M(offset_k), Post_k) of joint k (1-based)."""
    j = robot.joints[k - 1]
    motion = _rz(j.offset) if j.type == "R" else _t(z=j.offset)
    if robot.convention == "standard":
        pre = sp.eye(4) if j.type == "R" else _rz(j.theta)
        post = (_t(z=j.d) if j.type == "R" else sp.eye(4)) * _t(x=j.a) * _rx(j.alpha)
    elif robot.convention == "modified":
        pre = _rx(j.alpha) * _t(x=j.a) * (sp.eye(4) if j.type == "R" else _rz(j.theta))
        post = _t(z=j.d) if j.type == "R" else sp.eye(4)
    else:
        pre, post = j.placement.matrix(), sp.eye(4)
    return pre * motion, post


@dataclass(frozen=True)
class JointFrames:
    """A serial robot as joints about z of URDF-style link frames, numerically: per joint its type,
    the placement (4, 4) from the previous link frame, the link's (mass, COM, inertia about the
    COM) in its own frame; and the tool (4, 4) from the last link frame."""
    types: tuple[str, ...]
    placements: np.ndarray
    masses: np.ndarray
    coms: np.ndarray
    inertias: np.ndarray
    tool: np.ndarray


def joint_frames(robot: Robot, params=None) -> JointFrames:
    """URDF link k = kinegen frame k · Post_k⁻¹; placement_k = Post_{k-1} Pre_k M(offset_k)."""
    if robot.kind != "serial":
        raise ModelError("only serial robots export to URDF", source=robot.name, field="kind", value=robot.kind)
    values = param_vector(robot, params)
    subs = {p.symbol: sp.Float(v, 17) for p, v in zip(robot.parameters, values)}
    num = lambda m: np.array(sp.Matrix(m).xreplace(subs).evalf(17).tolist(), dtype=float)
    post = robot.base.matrix() if robot.base is not None else sp.eye(4)
    placements, masses, coms, inertias = [], [], [], []
    for k in range(1, robot.dof + 1):
        j = robot.joints[k - 1]
        pre, post_k = split(robot, k)
        placements.append(num(post * pre))
        P = num(post_k)
        coms.append(P[:3, :3] @ num(sp.Matrix(j.inertia.com)).ravel() + P[:3, 3])
        inertias.append(P[:3, :3] @ num(j.inertia.matrix()) @ P[:3, :3].T)
        masses.append(float(sp.sympify(j.inertia.mass).xreplace(subs)))
        post = post_k
    tool = num(post * (robot.tool.matrix() if robot.tool is not None else sp.eye(4)))
    return JointFrames(tuple(j.type for j in robot.joints), np.array(placements), np.array(masses),
                       np.array(coms), np.array(inertias), tool)


def to_urdf(robot: Robot, params=None) -> str:
    """The URDF text of ``robot`` (links base_link, link1..linkN, tool; points as fixed links)."""
    jf = joint_frames(robot, params)
    values = param_vector(robot, params)
    subs = {p.symbol: sp.Float(v, 17) for p, v in zip(robot.parameters, values)}
    num = lambda m: np.array(sp.Matrix(m).xreplace(subs).evalf(17).tolist(), dtype=float)
    lines = ['<?xml version="1.0" encoding="utf-8"?>',
             f"<!-- Exported by kinegen from robot '{robot.name}' ({robot.convention} convention): "
             f"{_comment(robot.description)}. Lengths in {robot.length_unit}. -->",
             f"<robot name={quoteattr(robot.name)}>", '  <link name="base_link"/>']
    parent, names = "base_link", []
    for k in range(1, robot.dof + 1):
        j = robot.joints[k - 1]
        child = f"link{k}"
        names.append(child)
        kind = "revolute" if j.type == "R" else "prismatic"
        limit = ""
        if j.limits is not None:
            lo, hi = (float(sp.sympify(v).xreplace(subs)) for v in j.limits)
            limit = f'\n    <limit lower="{_f(lo)}" upper="{_f(hi)}" effort="0" velocity="0"/>'
        elif j.type == "R":
            kind = "continuous"
        else:
            limit = '\n    <limit lower="-1e3" upper="1e3" effort="0" velocity="0"/>'
        lines += [f'  <joint name={quoteattr(j.name or f"joint{k}")} type="{kind}">',
                  f'    <parent link="{parent}"/>', f'    <child link="{child}"/>',
                  f"    {_origin(jf.placements[k - 1])}", '    <axis xyz="0 0 1"/>' + limit, "  </joint>"]
        I = jf.inertias[k - 1]
        lines += [f'  <link name="{child}">', "    <inertial>", f'      <origin xyz="{_v(jf.coms[k - 1])}" rpy="0 0 0"/>',
                  f'      <mass value="{_f(jf.masses[k - 1])}"/>',
                  '      <inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/>'.format(
                      *(_f(I[a, b]) for a, b in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)))),
                  "    </inertial>", "  </link>"]
        parent = child
    lines += ['  <joint name="tool_joint" type="fixed">', f'    <parent link="{parent}"/>', '    <child link="tool"/>',
              f"    {_origin(jf.tool)}", "  </joint>", '  <link name="tool"/>']
    for p in robot.points:
        # link k's points are in kinegen frame k = URDF link k · Post_k; link 0's in the base frame
        frame_post = split(robot, p.link)[1] if p.link else (robot.base.matrix() if robot.base else sp.eye(4))
        owner = names[p.link - 1] if p.link else "base_link"
        xyz = num(frame_post * sp.Matrix([*p.xyz, 1]))[:3, 0]
        lines += [f'  <joint name="point_{p.name}_joint" type="fixed">', f'    <parent link="{owner}"/>',
                  f'    <child link="point_{p.name}"/>', f'    <origin xyz="{_v(xyz)}" rpy="0 0 0"/>', "  </joint>",
                  f'  <link name="point_{p.name}"/>']
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def _f(x: float) -> str:
    x = float(x)
    return "0" if abs(x) < 1e-15 else repr(x)


def _v(v) -> str:
    return " ".join(_f(x) for x in v)


def _origin(m: np.ndarray) -> str:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # gimbal lock: any split of the angles is the same R
        rpy = Rotation.from_matrix(m[:3, :3]).as_euler("xyz")
    return f'<origin xyz="{_v(m[:3, 3])}" rpy="{_v(rpy)}"/>'


def _comment(text: str) -> str:
    return text.replace("--", "-")
