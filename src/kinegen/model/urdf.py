"""URDF import: a serial chain from base to tip of a URDF tree, as a kinegen Robot.

Parsed with the standard library's expat with document types refused, so no
entity is ever expanded and nothing outside the text is read. Revolute, continuous, prismatic and
fixed joints are supported; links hung on the chain by fixed joints (on the path to the tip or not)
are merged into their movable parent with their inertia; movable joints off the path are left out
and listed in the robot's notes. Angles within ``snap_tol`` of k·π/2 become exact (listed too).
"""
from __future__ import annotations

import math
import os
import re
from xml.parsers import expat as _expat
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import sympy as sp

from ..errors import ModelError
from .expr import check_identifier
from .general import HALF_PI_TOL, Body, GeneralJoint, Snaps, to_joints, transform, unit_axis
from .types import Robot

MAX_URDF = 8 << 20
MOVABLE = {"revolute": "R", "continuous": "R", "prismatic": "P"}
KNOWN = set(MOVABLE) | {"fixed", "floating", "planar"}


@dataclass
class _Element:
    tag: str
    attrib: dict
    children: list
    line: int

    def find(self, tag: str) -> "_Element | None":
        return next((c for c in self.children if c.tag == tag), None)

    def findall(self, tag: str) -> list["_Element"]:
        return [c for c in self.children if c.tag == tag]


def _parse_xml(text: str, source: str) -> _Element:
    """The element tree with line numbers; DOCTYPE (and so every entity declaration) refused."""
    stack: list[_Element] = []
    root: list[_Element] = []
    expat = _expat.ParserCreate()
    expat.SetParamEntityParsing(_expat.XML_PARAM_ENTITY_PARSING_NEVER)

    def refuse(*_):
        raise ModelError("document type declarations are not accepted (no entities, no external files)",
                         source=f"{source}:{expat.CurrentLineNumber}", expected="a plain URDF <robot> document")

    def start(tag, attrs):
        el = _Element(tag, dict(attrs), [], expat.CurrentLineNumber)
        (stack[-1].children if stack else root).append(el)
        stack.append(el)

    def end(tag):
        stack.pop()

    expat.StartDoctypeDeclHandler = refuse
    expat.EntityDeclHandler = refuse
    expat.ExternalEntityRefHandler = refuse
    expat.StartElementHandler = start
    expat.EndElementHandler = end
    try:
        expat.Parse(text, True)
    except ModelError:
        raise
    except Exception as exc:  # expat.ExpatError
        raise ModelError(f"malformed XML: {exc}", source=source) from None
    if not root or root[0].tag != "robot":
        raise ModelError("the document element is not <robot>", source=source,
                         value=root[0].tag if root else None, expected="a URDF <robot> document")
    return root[0]


class _Reader:
    def __init__(self, source: str, snaps: Snaps):
        self.source, self.snaps = source, snaps

    def fail(self, el: _Element, message: str, value=None, expected: str | None = None) -> ModelError:
        name = el.attrib.get("name")
        where = f"<{el.tag}{' name=' + repr(name) if name else ''}> at line {el.line}"
        return ModelError(f"{where}: {message}", source=self.source, value=value, expected=expected)

    def numbers(self, el: _Element, key: str, n: int, default: str | None = None) -> list[str]:
        raw = el.attrib.get(key, default)
        if raw is None:
            raise self.fail(el, f"missing attribute '{key}'", expected=f"{n} numbers")
        parts = raw.split()
        if len(parts) != n:
            raise self.fail(el, f"attribute '{key}' has {len(parts)} values", raw, f"{n} numbers")
        for p in parts:
            try:
                v = float(p)
            except ValueError:
                raise self.fail(el, f"attribute '{key}' is not numeric", raw, f"{n} numbers") from None
            if not math.isfinite(v):
                raise self.fail(el, f"attribute '{key}' is not finite", raw, "finite numbers")
        return parts

    def exact(self, text: str) -> sp.Expr:
        v = float(text)
        return sp.Integer(0) if v == 0 else sp.Rational(repr(v))

    def origin(self, el: _Element | None, where: str) -> sp.Matrix:
        """Trans(xyz) Rz Ry Rx(rpy) of an <origin>, angles snapped."""
        if el is None:
            return sp.eye(4)
        xyz = [self.exact(v) for v in self.numbers(el, "xyz", 3, "0 0 0")]
        rpy = [self.snaps.angle(float(v), f"{where} rpy[{i}]") for i, v in enumerate(self.numbers(el, "rpy", 3, "0 0 0"))]
        return transform(xyz, rpy)

    def body(self, link: _Element) -> Body | None:
        inertial = link.find("inertial")
        if inertial is None:
            return None
        mass_el, inertia_el = inertial.find("mass"), inertial.find("inertia")
        if mass_el is None or inertia_el is None:
            raise self.fail(inertial, "an <inertial> needs <mass> and <inertia>")
        (m,) = self.numbers(mass_el, "value", 1)
        if float(m) < 0:
            raise self.fail(mass_el, "negative mass", m, "a mass >= 0")
        vals = {}
        for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
            (vals[key],) = self.numbers(inertia_el, key, 1)
        I = sp.Matrix([[vals["ixx"], vals["ixy"], vals["ixz"]], [vals["ixy"], vals["iyy"], vals["iyz"]],
                       [vals["ixz"], vals["iyz"], vals["izz"]]]).applyfunc(lambda t: self.exact(str(t)))
        eig = np.linalg.eigvalsh(np.array(I.tolist(), dtype=float))
        if eig.min() < -1e-12 * max(1.0, float(np.abs(eig).max())):
            raise self.fail(inertia_el, "inertia is not positive semi-definite", vals,
                            "principal moments >= 0")
        X = self.origin(inertial.find("origin"), f"link {link.attrib.get('name')} inertial")
        return Body(self.exact(m), sp.zeros(3, 1), I).moved(X)


def load_urdf(path_or_text: str | os.PathLike, base: str | None = None, tip: str | None = None, *,
              name: str | None = None, snap_tol: float = HALF_PI_TOL, missing_inertial: str = "error",
              gravity=(0, 0, -9.81), source: str | None = None, lock: dict[str, float] | None = None) -> Robot:
    """``kinegen.robot("arm.urdf", base=..., tip=...)``: the serial chain from ``base`` (default: the
    tree's root) to ``tip`` (default: the only leaf). ``missing_inertial="zero"`` accepts movable
    links without <inertial> as massless; ``snap_tol=0`` keeps every angle as written; ``lock``
    ({joint: value}) freezes movable joints off the chain (grippers) and merges what they carry."""
    text, read_from = _read(path_or_text)
    source = source or read_from
    if missing_inertial not in ("error", "zero"):
        raise ValueError(f"missing_inertial must be 'error' or 'zero'; got {missing_inertial!r}")
    snaps = Snaps(snap_tol)
    rd = _Reader(source, snaps)
    robot_el = _parse_xml(text, source)
    links: dict[str, _Element] = {}
    for el in robot_el.findall("link"):
        n = el.attrib.get("name")
        if not n:
            raise rd.fail(el, "a <link> without a name")
        if n in links:
            raise rd.fail(el, f"link '{n}' defined twice (first at line {links[n].line})")
        links[n] = el
    joints: dict[str, _Element] = {}
    parent_of: dict[str, _Element] = {}   # child link -> joint
    children: dict[str, list[_Element]] = {}
    for el in robot_el.findall("joint"):
        n = el.attrib.get("name")
        if not n:
            raise rd.fail(el, "a <joint> without a name")
        jtype = el.attrib.get("type")
        if jtype not in KNOWN:
            raise rd.fail(el, "unknown joint type", jtype, ", ".join(sorted(KNOWN)))
        p_el, c_el = el.find("parent"), el.find("child")
        if p_el is None or c_el is None:
            raise rd.fail(el, "a joint needs <parent link=...> and <child link=...>")
        p, c = p_el.attrib.get("link"), c_el.attrib.get("link")
        for role, ln, e in (("parent", p, p_el), ("child", c, c_el)):
            if ln not in links:
                raise rd.fail(e, f"{role} link '{ln}' is not defined", ln, "the name of a <link>")
        if c in parent_of:
            raise rd.fail(el, f"link '{c}' is already the child of joint '{parent_of[c].attrib['name']}' "
                              "(a URDF is a tree: one parent per link)")
        joints[n] = el
        parent_of[c] = el
        children.setdefault(p, []).append(el)
    roots = [n for n in links if n not in parent_of]
    if len(roots) != 1:
        raise ModelError("the links do not form one tree", source=source, value=roots,
                         expected="exactly one root link")
    base = base or roots[0]
    if base not in links:
        raise ModelError(f"no link named '{base}'", source=source, value=base, expected="one of " + ", ".join(links))
    if tip is None:
        leaves = _leaves(base, children)
        if len(leaves) != 1:
            raise ModelError("the tree has several leaves: say which is the tip", source=source, value=leaves,
                             expected="tip=<link name>")
        tip = leaves[0]
    if tip not in links:
        raise ModelError(f"no link named '{tip}'", source=source, value=tip, expected="one of " + ", ".join(links))
    path = []  # joints from base to tip
    link = tip
    while link != base:
        j = parent_of.get(link)
        if j is None:
            raise ModelError(f"link '{tip}' is not below link '{base}'", source=source,
                             expected="a tip in the subtree of the base")
        path.append(j)
        link = j.find("parent").attrib["link"]
        if len(path) > len(joints):
            raise rd.fail(j, "the joints form a cycle (a URDF is a tree)")
    path.reverse()
    on_path = {id(j) for j in path}
    notes: list[str] = []
    lock = dict(lock or {})
    for jn in lock:
        if jn not in joints or joints[jn].attrib["type"] not in MOVABLE or id(joints[jn]) in on_path:
            raise ModelError(f"cannot lock joint '{jn}'", source=source, field="lock", value=jn,
                             expected="a movable joint off the chain " + f"{base} -> {tip}")

    def rigid_body(link_name: str, X: sp.Matrix) -> Body:
        """The link and everything fixed to it off the path, in the frame X maps the link into."""
        el = links[link_name]
        b = rd.body(el)
        total = Body.zero() if b is None else b.moved(X)
        for j in children.get(link_name, []):
            if id(j) in on_path:
                continue
            child = j.find("child").attrib["link"]
            if j.attrib["type"] == "fixed":
                total = total + rigid_body(child, X * rd.origin(j.find("origin"), f"joint {j.attrib['name']}"))
            elif j.attrib["name"] in lock:
                value = sp.Rational(repr(float(lock[j.attrib["name"]])))
                motion = _motion(j.attrib["type"], _axis(rd, j), value)
                notes.append(f"joint '{j.attrib['name']}' locked at {float(value)!r}: link '{child}' merged")
                total = total + rigid_body(child, X * rd.origin(j.find("origin"), f"joint {j.attrib['name']}") * motion)
            else:
                notes.append(f"joint '{j.attrib['name']}' ({j.attrib['type']}) is off the chain {base} -> {tip}: "
                             f"left out with link '{child}' and what hangs on it")
        return total

    general: list[GeneralJoint] = []
    acc = sp.eye(4)         # fixed transforms since the last movable joint's link frame
    body_frame = sp.eye(4)  # maps the current path link into the last movable link's frame
    rigid_body(base, sp.eye(4))  # the base's body is fixed: visited only for its notes (off-chain joints)
    for j in path:
        jname, jtype = j.attrib["name"], j.attrib["type"]
        child = j.find("child").attrib["link"]
        origin = rd.origin(j.find("origin"), f"joint {jname}")
        if jtype == "fixed":
            acc = acc * origin
            body_frame = body_frame * origin
            if general:
                general[-1] = _with_body(general[-1], general[-1].body + rigid_body(child, body_frame))
            continue
        if jtype in ("floating", "planar"):
            raise rd.fail(j, f"a {jtype} joint on the chain is not supported", jtype,
                          "revolute, continuous, prismatic or fixed joints")
        if j.find("mimic") is not None:
            raise rd.fail(j.find("mimic"), "mimic joints are not supported on the chain",
                          expected="independent joints (drive the mimicking joint yourself)")
        axis = _axis(rd, j)
        limits = None
        lim = j.find("limit")
        if jtype != "continuous":
            if lim is None:
                raise rd.fail(j, f"a {jtype} joint needs <limit lower=... upper=...>")
            lo, hi = (rd.exact(rd.numbers(lim, k, 1, "0")[0]) for k in ("lower", "upper"))
            if lo < hi:
                limits = (lo, hi)
            elif not lo == hi == 0:
                raise rd.fail(lim, "lower limit not below upper limit", (lo, hi), "lower < upper")
        if links[child].find("inertial") is None and missing_inertial == "error":
            raise rd.fail(links[child], "a link moved by a joint has no <inertial>",
                          expected="<inertial> (mass 0 for a massless link), or missing_inertial='zero'")
        general.append(GeneralJoint(jname, MOVABLE[jtype], acc * origin, axis, rigid_body(child, sp.eye(4)), limits))
        acc = sp.eye(4)
        body_frame = sp.eye(4)
    if not general:
        raise ModelError(f"no movable joint between '{base}' and '{tip}'", source=source,
                         expected="at least one revolute, continuous or prismatic joint")
    joints_ps, tool, frames = to_joints(general, acc)
    rname = name or _identifier(robot_el.attrib.get("name", "urdf_robot"))
    notes = [f"imported from URDF {source}: chain {base} -> {tip}, {len(general)} joints; link frames are "
             "the joint-axis frames C_k R_k (z along each axis); fk is the tip link's frame"] + \
            [f"snapped to k*pi/2: {s}" for s in snaps.items] + notes
    g = tuple(sp.Rational(repr(float(v))) if float(v) != int(v) else sp.Integer(int(v)) for v in gravity)
    return Robot(name=rname, description=f"{robot_el.attrib.get('name', rname)} from URDF ({base} -> {tip})",
                 convention="paul-schaffa", gravity=g, parameters=(), joints=joints_ps, base=None,
                 tool=None if tool.is_identity else tool, points=(), length_unit="m", source=source, text=text,
                 notes=tuple(notes), axis_frames=frames)


def _axis(rd: _Reader, j: _Element) -> tuple:
    """The joint's unit axis (URDF default x), exact; a zero axis is an error at its line."""
    ax_el = j.find("axis")
    raw_axis = rd.numbers(ax_el, "xyz", 3) if ax_el is not None else ["1", "0", "0"]
    axis = unit_axis([rd.exact(v) for v in raw_axis])
    if axis is None:
        raise rd.fail(ax_el, "zero joint axis", " ".join(raw_axis), "a non-zero axis")
    return axis


def _motion(jtype: str, axis, value) -> sp.Matrix:
    """Rot_axis(value) (Rodrigues, exact) or Trans_axis(value)."""
    m = sp.eye(4)
    a = sp.Matrix(axis)
    if jtype == "prismatic":
        m[:3, 3] = a * value
        return m
    K = sp.Matrix([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    m[:3, :3] = (sp.eye(3) + sp.sin(value) * K + (1 - sp.cos(value)) * K * K).applyfunc(
        lambda e: e if e.is_Rational else sp.Float(sp.sympify(e).evalf(20), 17))
    return m


def _with_body(j: GeneralJoint, body: Body) -> GeneralJoint:
    return GeneralJoint(j.name, j.type, j.placement, j.axis, body, j.limits)


def _leaves(base: str, children: dict) -> list[str]:
    out, todo, seen = [], [base], set()
    while todo:
        n = todo.pop()
        if n in seen:
            continue
        seen.add(n)
        kids = [j.find("child").attrib["link"] for j in children.get(n, [])]
        if not kids:
            out.append(n)
        todo.extend(kids)
    return sorted(out)


def _identifier(text: str) -> str:
    """The URDF robot name as a C identifier (it prefixes every generated function)."""
    ident = re.sub(r"[^A-Za-z0-9_]", "_", text) or "urdf_robot"
    ident = ident if not ident[0].isdigit() else "r_" + ident
    return ident if check_identifier(ident) is None else ident + "_robot"


def _read(path_or_text) -> tuple[str, str]:
    text = str(path_or_text)
    if text.lstrip().startswith("<"):
        return text, "<urdf string>"
    path = Path(text)
    try:
        size = path.stat().st_size
        if size > MAX_URDF:
            raise ModelError(f"file is {size} bytes", source=str(path), expected=f"at most {MAX_URDF} bytes")
        return path.read_text(encoding="utf-8"), str(path)
    except OSError as exc:
        raise ModelError(f"cannot read URDF file: {exc.strerror or exc}", source=str(path)) from None
    except UnicodeDecodeError:
        raise ModelError("URDF file is not UTF-8 text", source=str(path)) from None
