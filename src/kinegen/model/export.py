"""``kinegen export ROBOT --format urdf``: a kinegen robot as a URDF, for the usual viewers and tools.

Each joint matrix is split A_k = Pre_k · M(q_k + offset_k) · Post_k with M = Rz (R) or Tz (P):
standard DH Pre = I (Rz(θ) for P), Post = Tz(d) Tx(a) Rx(α); modified DH Pre = Rx(α) Tx(a)
(· Rz(θ) for P), Post = Tz(d) (I for P); Paul–Schaffa Pre = K, Post = I. URDF joint k is then
origin Post_{k-1} · Pre_k · M(offset_k) (Post_0 = the base frame), axis z, and URDF link k is
kinegen's frame k times Post_k⁻¹, so inertial data move by Post_k. The tool frame and the points
of interest become fixed joints. Values are the robot's parameter defaults (or ``params``).

The document is built with :mod:`xml.etree.ElementTree`, never by string formatting: names and
numbers are attribute values (escaped), and the robot's description, which may be any text, is
written into a single comment that cannot end early or hold characters XML 1.0 forbids
(:func:`comment_text`), so an exported file is well-formed and declares nothing.
"""
from __future__ import annotations

import re
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..kind import expect_kind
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
    expect_kind(robot, "serial", "URDF export")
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


def pinocchio_model(robot: Robot, params=None):
    """The robot as a Pinocchio model (for peer checks and benchmarks; needs ``pin``): joints about z
    of its joint frames (:func:`joint_frames`), link inertias, gravity, and an operational frame
    "tool" at the tool point. Returns (model, tool frame id)."""
    import pinocchio as pin
    from .numeric import numeric_chain

    jf = joint_frames(robot, params)
    model = pin.Model()
    parent = 0
    for k, kind in enumerate(jf.types):
        placement = jf.placements[k]
        joint = pin.JointModelRZ() if kind == "R" else pin.JointModelPZ()
        parent = model.addJoint(parent, joint, pin.SE3(placement[:3, :3], placement[:3, 3]), f"j{k + 1}")
        model.appendBodyToJoint(parent, pin.Inertia(jf.masses[k], jf.coms[k], jf.inertias[k]), pin.SE3.Identity())
    model.gravity.linear = numeric_chain(robot).gravity
    tool = pin.SE3(jf.tool[:3, :3], jf.tool[:3, 3])
    fid = model.addFrame(pin.Frame("tool", parent, parent, tool, pin.FrameType.OP_FRAME))
    return model, fid


def to_urdf(robot: Robot, params=None) -> str:
    """The URDF text of ``robot`` (links base_link, link1..linkN, tool; points as fixed links), built
    with ElementTree: names are escaped as attribute values, and the free text (the description)
    goes into one comment made safe by :func:`comment_text`. Deterministic for a given robot."""
    jf = joint_frames(robot, params)
    values = param_vector(robot, params)
    subs = {p.symbol: sp.Float(v, 17) for p, v in zip(robot.parameters, values)}
    num = lambda m: np.array(sp.Matrix(m).xreplace(subs).evalf(17).tolist(), dtype=float)
    root = ET.Element("robot", {"name": xml_chars(robot.name)})
    root.append(ET.Comment(comment_text(
        f" Exported by kinegen from robot '{robot.name}' ({robot.convention} convention): "
        f"{_clip(robot.description)}. Lengths in {robot.length_unit}. ")))
    _link(root, "base_link")
    parent, names = "base_link", []
    for k in range(1, robot.dof + 1):
        j = robot.joints[k - 1]
        child = f"link{k}"
        names.append(child)
        kind, limit = "revolute" if j.type == "R" else "prismatic", None
        if j.limits is not None:
            lo, hi = (float(sp.sympify(v).xreplace(subs)) for v in j.limits)
            limit = (_f(lo), _f(hi))
        elif j.type == "R":
            kind = "continuous"
        else:
            limit = ("-1e3", "1e3")
        joint = _joint(root, j.name or f"joint{k}", kind, parent, child, jf.placements[k - 1])
        ET.SubElement(joint, "axis", {"xyz": "0 0 1"})
        if limit is not None:
            ET.SubElement(joint, "limit", {"lower": limit[0], "upper": limit[1], "effort": "0", "velocity": "0"})
        I = jf.inertias[k - 1]
        inertial = ET.SubElement(_link(root, child), "inertial")
        ET.SubElement(inertial, "origin", {"xyz": _v(jf.coms[k - 1]), "rpy": "0 0 0"})
        ET.SubElement(inertial, "mass", {"value": _f(jf.masses[k - 1])})
        ET.SubElement(inertial, "inertia", {key: _f(I[a, b]) for key, (a, b) in INERTIA_KEYS})
        parent = child
    _joint(root, "tool_joint", "fixed", parent, "tool", jf.tool)
    _link(root, "tool")
    for p in robot.points:
        # link k's points are in kinegen frame k = URDF link k · Post_k; link 0's in the base frame
        frame_post = split(robot, p.link)[1] if p.link else (robot.base.matrix() if robot.base else sp.eye(4))
        owner = names[p.link - 1] if p.link else "base_link"
        xyz = num(frame_post * sp.Matrix([*p.xyz, 1]))[:3, 0]
        joint = _joint(root, f"point_{p.name}_joint", "fixed", owner, f"point_{p.name}", None)
        ET.SubElement(joint, "origin", {"xyz": _v(xyz), "rpy": "0 0 0"})
        _link(root, f"point_{p.name}")
    ET.indent(root, space="  ")
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


INERTIA_KEYS = (("ixx", (0, 0)), ("ixy", (0, 1)), ("ixz", (0, 2)), ("iyy", (1, 1)), ("iyz", (1, 2)), ("izz", (2, 2)))
MAX_DESCRIPTION = 2000  # characters of the description kept in the exported comment
# characters XML 1.0 cannot hold: C0 controls but tab, LF and CR; lone surrogates; U+FFFE, U+FFFF
NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def xml_chars(text: str) -> str:
    """``text`` without the characters XML 1.0 cannot hold (ElementTree escapes, but does not drop them)."""
    return NOT_XML.sub("", str(text))


def comment_text(text: str) -> str:
    """``text`` as the content of an XML comment (ElementTree writes comments verbatim): characters
    XML cannot hold dropped, ``--`` removed until none remains and no trailing ``-``, so the
    comment cannot end early (``-->``) and nothing after it (a DOCTYPE or ENTITY) becomes markup."""
    text = xml_chars(text)
    while "--" in text:
        text = text.replace("--", "")
    return text.rstrip("-")


def _clip(text: str) -> str:
    text = str(text)
    return text if len(text) <= MAX_DESCRIPTION else f"{text[:MAX_DESCRIPTION]}... ({len(text)} characters)"


def _link(root: ET.Element, name: str) -> ET.Element:
    return ET.SubElement(root, "link", {"name": xml_chars(name)})


def _joint(root: ET.Element, name: str, kind: str, parent: str, child: str, placement: np.ndarray | None) -> ET.Element:
    """A <joint> with <parent>, <child> and (unless ``placement`` is None) <origin>."""
    joint = ET.SubElement(root, "joint", {"name": xml_chars(name), "type": kind})
    ET.SubElement(joint, "parent", {"link": xml_chars(parent)})
    ET.SubElement(joint, "child", {"link": xml_chars(child)})
    if placement is not None:
        ET.SubElement(joint, "origin", _origin(placement))
    return joint


def _f(x: float) -> str:
    x = float(x)
    return "0" if abs(x) < 1e-15 else repr(x)


def _v(v) -> str:
    return " ".join(_f(x) for x in v)


def _origin(m: np.ndarray) -> dict[str, str]:
    from scipy.spatial.transform import Rotation  # SciPy loads on first use
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # gimbal lock: any split of the angles is the same R
        rpy = Rotation.from_matrix(m[:3, :3]).as_euler("xyz")
    return {"xyz": _v(m[:3, 3]), "rpy": _v(rpy)}
