"""URDF import: a serial chain from base to tip of a URDF tree, as a kinegen Robot.

URDF files are untrusted. A file is read with :func:`kinegen.model.files.read_text_bounded`
(regular files only, at most ``MAX_URDF_FILE`` bytes, FIFOs never block) and parsed with the
standard library's expat with document types refused, so no entity is ever expanded and nothing
outside the text is read. Numbers are plain decimals of at most ``MAX_NUMBER`` characters; names
must be unique; the links must form one tree; inertias must be physical. Every walk over the tree
is a loop, so chains of any length load without recursion.

Revolute, continuous, prismatic and fixed joints are supported; links hung on the chain by fixed
joints (on the path to the tip or not) are merged into their movable parent with their inertia
(one pass per movable link: :class:`_Lump`); movable joints off the path that hang from a moving
link are left out and listed in the robot's notes. Bodies fixed to the base, and joints hanging
from them, are not read (nor listed: the notes concern the imported chain only). Angles within
``snap_tol`` of k·π/2 become exact (listed too; only angles the chain reads are ever snapped).
"""
from __future__ import annotations

import hashlib
import math
import numbers
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from xml.parsers import expat as _expat

import numpy as np
import sympy as sp

from ..errors import ModelError
from .expr import check_identifier
from .files import MAX_URDF_FILE, read_text_bounded
from .general import HALF_PI_TOL, Body, GeneralJoint, Snaps, rpy_matrix, to_joints, unit_axis
from .inertia_check import check_inertia, half_unit
from .types import Robot

MOVABLE = {"revolute": "R", "continuous": "R", "prismatic": "P"}
KNOWN = set(MOVABLE) | {"fixed", "floating", "planar"}
MAX_NUMBER = 64  # characters of one number in an attribute
MAX_NAME = 64  # characters of a robot name (it prefixes generated functions and file names)
MAX_JOINTS = 100  # movable joints of an imported chain, the TOML files' limit
MAX_SNAP_TOL = 0.1  # rad; snapping is for rounding of k·π/2, not for moving joints
INERTIA_CHECKS = ("physical", "psd")  # see kinegen.model.inertia_check
# a plain ASCII decimal (float() also takes "nan", "1_0" and other scripts' digits); unambiguous: linear time
NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?\Z", re.ASCII)
_ZERO, _ONE = sp.Integer(0), sp.Integer(1)  # SymPy's singletons: exact zeros and ones are these objects
_UPPER = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))  # entries of a symmetric 3x3


def _clip(value: object, limit: int = 80) -> object:
    """``value`` for an error message: long strings are cut (with their length), others kept."""
    if isinstance(value, str) and len(value) > limit:
        return f"{value[:limit]}... ({len(value)} characters)"
    return value


def _listing(names: list[str], limit: int = 8) -> str:
    """At most ``limit`` names, comma-separated, and how many there are in all."""
    shown = ", ".join(str(_clip(n, 40)) for n in names[:limit])
    return shown if len(names) <= limit else f"{shown}, ... ({len(names)} in all)"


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
                         value=_clip(root[0].tag) if root else None, expected="a URDF <robot> document")
    return root[0]


class _Reader:
    """Attribute values of one document as exact numbers, and errors naming the element and line."""

    def __init__(self, source: str, snaps: Snaps, physical: bool = True):
        self.source, self.snaps, self.physical = source, snaps, physical

    def where(self, el: _Element) -> str:
        name = el.attrib.get("name")
        return f"<{_clip(el.tag, 40)}{' name=' + repr(_clip(name, 60)) if name else ''}> at line {el.line}"

    def check_inertia(self, rows, el: _Element, what: str, value: object, rounding: np.ndarray | None) -> None:
        """The shared physical check (:func:`kinegen.model.inertia_check.check_inertia`) of an
        inertia about a COM, its errors naming ``what`` and the element and line of ``el``."""
        check_inertia(np.array(rows, dtype=float), source=f"{self.source}: {what} {self.where(el)}", field="inertia",
                      value=_clip(value), physical=self.physical, rounding=rounding)

    def fail(self, el: _Element, message: str, value=None, expected: str | None = None,
             field: str | None = None) -> ModelError:
        return ModelError(f"{self.where(el)}: {message}", source=self.source, field=field, value=_clip(value),
                          expected=expected)

    def numbers(self, el: _Element, key: str, n: int, default: str | None = None) -> list[float]:
        """The ``n`` decimal numbers of attribute ``key``: finite, at most MAX_NUMBER characters each."""
        raw = el.attrib.get(key, default)
        want = f"{n} decimal number{'s' if n > 1 else ''}"
        if raw is None:
            raise self.fail(el, f"missing attribute '{key}'", field=key, expected=want)
        parts = raw.split()
        if len(parts) != n:
            raise self.fail(el, f"attribute '{key}' has {len(parts)} values", raw, want, field=key)
        out = []
        for p in parts:
            if len(p) > MAX_NUMBER:
                raise self.fail(el, f"attribute '{key}' has a number of {len(p)} characters", raw,
                                f"{want} of at most {MAX_NUMBER} characters each", field=key)
            if not NUMBER.match(p):
                finite = _float_or_none(p)
                what = "is not finite" if finite is not None and not math.isfinite(finite) else "is not numeric"
                raise self.fail(el, f"attribute '{key}' {what}", raw, f"{want} (like 0.25 or -1e-3)", field=key)
            v = float(p)
            if not math.isfinite(v):
                raise self.fail(el, f"attribute '{key}' is not finite", raw, f"finite {want}", field=key)
            out.append(v)
        return out

    @staticmethod
    def exact(v: float) -> sp.Expr:
        """A double as the exact rational of its shortest decimal (0 stays the integer 0)."""
        return _ZERO if v == 0 else sp.Rational(repr(v))

    def origin(self, el: _Element | None, where: str) -> "_Affine":
        """Trans(xyz) Rz Ry Rx(rpy) of an <origin>, angles snapped."""
        if el is None:
            return _IDENTITY
        xyz = tuple(self.exact(v) for v in self.numbers(el, "xyz", 3, "0 0 0"))
        angles = self.numbers(el, "rpy", 3, "0 0 0")
        if not any(angles):
            return _Affine(None, xyz)
        R = rpy_matrix([self.snaps.angle(v, f"{where} rpy[{k}]") for k, v in enumerate(angles)]).tolist()
        return _Affine(None if R == _EYE3 else tuple(map(tuple, R)), xyz)

    def inertial(self, link: _Element) -> tuple[sp.Expr, list[list[sp.Expr]], "_Affine", np.ndarray] | None:
        """(mass, inertia about the COM, COM frame in the link frame, rounding of the inertia as
        written: half a unit of each entry's last digit) of a link's <inertial>, checked."""
        inertial = link.find("inertial")
        if inertial is None:
            return None
        mass_el, inertia_el = inertial.find("mass"), inertial.find("inertia")
        if mass_el is None or inertia_el is None:
            raise self.fail(inertial, "an <inertial> needs <mass> and <inertia>")
        (m,) = self.numbers(mass_el, "value", 1)
        if m < 0:
            raise self.fail(mass_el, "negative mass", m, "a mass >= 0", field="value")
        keys = (("ixx", "ixy", "ixz"), ("ixy", "iyy", "iyz"), ("ixz", "iyz", "izz"))
        v = {key: self.numbers(inertia_el, key, 1)[0] for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        rows = [[v[k] for k in row] for row in keys]
        rounding = np.array([[half_unit(inertia_el.attrib[k].strip()) for k in row] for row in keys])
        self.check_inertia(rows, inertia_el, f"link '{_clip(link.attrib.get('name'), 60)}':", v, rounding)
        I = [[self.exact(x) for x in row] for row in rows]
        X = self.origin(inertial.find("origin"), f"link {_clip(link.attrib.get('name'), 40)} inertial")
        return self.exact(m), I, X, rounding


_EYE3 = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]


def _dot3(u, v) -> sp.Expr:
    """u · v of exact numbers, skipping exact zeros and ones (rotations snapped to k·π/2 are signed
    permutations, so most products are trivial; a SymPy product costs microseconds)."""
    total = _ZERO
    for a, b in zip(u, v):
        if a is _ZERO or b is _ZERO:
            continue
        term = b if a is _ONE else a if b is _ONE else a * b
        total = term if total is _ZERO else total + term
    return total


def _rotate(R, I) -> list[list[sp.Expr]]:
    """R I Rᵀ (3x3 rows)."""
    columns = tuple(zip(*I))
    RI = [[_dot3(row, col) for col in columns] for row in R]
    return [[_dot3(a, b) for b in R] for a in RI]


@dataclass(frozen=True)
class _Affine:
    """A rigid transform of exact numbers: rotation rows (None: the identity, so the fixed joints of
    most files cost three additions) and translation."""
    R: tuple[tuple[sp.Expr, ...], ...] | None
    p: tuple[sp.Expr, sp.Expr, sp.Expr]

    def __mul__(self, other: "_Affine") -> "_Affine":
        """self · other: other's frame mapped through self."""
        if self.R is None:
            return _Affine(other.R, tuple(a + b for a, b in zip(self.p, other.p)))
        R = self.R
        p = tuple(_dot3(R[i], other.p) + self.p[i] for i in range(3))
        if other.R is None:
            return _Affine(R, p)
        columns = tuple(zip(*other.R))
        RS = tuple(tuple(_dot3(row, col) for col in columns) for row in R)
        return _Affine(None if RS == _EYE3_T else RS, p)

    @staticmethod
    def of(m: sp.Matrix) -> "_Affine":
        rows = m.tolist()
        R = [r[:3] for r in rows[:3]]
        return _Affine(None if R == _EYE3 else tuple(map(tuple, R)), (rows[0][3], rows[1][3], rows[2][3]))

    def matrix(self) -> sp.Matrix:
        R = self.R or _EYE3
        return sp.Matrix(4, 4, [*R[0], self.p[0], *R[1], self.p[1], *R[2], self.p[2], 0, 0, 0, 1])


_IDENTITY = _Affine(None, (_ZERO, _ZERO, _ZERO))
_EYE3_T = ((1, 0, 0), (0, 1, 0), (0, 0, 1))


class _Lump:
    """Bodies rigidly joined in one frame, merged in one pass: the sums of mass M, first moment
    h = Σ m c, second moment S = Σ m c cᵀ and inertia Σ I (each about its own COM, rotated into
    this frame). At the end (:meth:`body`) the COM is h / M and, with the second moment about it
    S_c = S − h hᵀ / M, the inertia about the COM is Σ I + tr(S_c) E − S_c (parallel-axis theorem)."""

    def __init__(self) -> None:
        self.mass: sp.Expr = _ZERO
        self.moment = [_ZERO] * 3
        self.second = {ij: _ZERO for ij in _UPPER}
        self.inertia = {ij: _ZERO for ij in _UPPER}
        self.rounding = np.zeros((3, 3))  # entrywise bound of the rounding of Σ I as written
        self.count = 0

    def add(self, mass: sp.Expr, inertia: list[list[sp.Expr]], X: "_Affine", rounding: np.ndarray) -> None:
        """A body of ``mass`` with ``inertia`` about its COM (written with ``rounding``, 3x3), whose COM
        frame X maps into this frame. A rotated rounding ΔI' = R ΔI Rᵀ is bounded entrywise by
        ‖ΔI‖₂ <= the largest row sum of ``rounding``; mass and COM rounding cannot make the merged
        inertia unphysical (each point-mass term m c cᵀ is positive semi-definite)."""
        R, c, I = X.R, X.p, inertia
        if R is not None:
            I = _rotate(R, I)
        if rounding.any():
            self.rounding += rounding if R is None else rounding.sum(axis=1).max()
        for i, j in _UPPER:
            if I[i][j] is not _ZERO:
                self.inertia[i, j] += I[i][j]
        if mass is not _ZERO:
            self.mass += mass
            mc = [_ZERO if x is _ZERO else mass * x for x in c]
            for i in range(3):
                if mc[i] is not _ZERO:
                    self.moment[i] += mc[i]
                    for j in range(i, 3):
                        if c[j] is not _ZERO:
                            self.second[i, j] += mc[i] * c[j]
        self.count += 1

    def body(self) -> Body:
        """The merged body: mass, COM and inertia about the COM (massless: COM at the origin)."""
        M, h = self.mass, self.moment
        com = [_ZERO] * 3 if M == 0 else [v / M for v in h]
        central = {(i, j): self.second[i, j] - (0 if M == 0 else h[i] * com[j]) for i, j in _UPPER}
        trace = central[0, 0] + central[1, 1] + central[2, 2]
        I = {(i, j): self.inertia[i, j] + (trace if i == j else 0) - central[i, j] for i, j in _UPPER}
        rows = [[I[min(i, j), max(i, j)] for j in range(3)] for i in range(3)]
        return Body(M, sp.Matrix(com), sp.Matrix(rows))


@dataclass
class _Tree:
    """The links and joints of a URDF, checked to be one tree with unique names."""
    links: dict[str, _Element]
    joints: dict[str, _Element]
    parent_of: dict[str, _Element]  # child link -> joint
    children: dict[str, list[_Element]]  # link -> joints, in document order
    root: str

    @staticmethod
    def read(rd: _Reader, robot_el: _Element) -> "_Tree":
        links = _named(rd, robot_el, "link")
        joints = _named(rd, robot_el, "joint")
        parent_of: dict[str, _Element] = {}
        children: dict[str, list[_Element]] = {}
        for el in joints.values():
            jtype = el.attrib.get("type")
            if jtype not in KNOWN:
                raise rd.fail(el, "unknown joint type", jtype, ", ".join(sorted(KNOWN)), field="type")
            p_el, c_el = el.find("parent"), el.find("child")
            if p_el is None or c_el is None:
                raise rd.fail(el, "a joint needs <parent link=...> and <child link=...>")
            p, c = p_el.attrib.get("link"), c_el.attrib.get("link")
            for role, ln, e in (("parent", p, p_el), ("child", c, c_el)):
                if ln not in links:
                    raise rd.fail(e, f"{role} link '{_clip(ln, 60)}' is not defined", ln, "the name of a <link>",
                                  field="link")
            if c in parent_of:
                raise rd.fail(el, f"link '{_clip(c, 60)}' is already the child of joint "
                                  f"'{_clip(parent_of[c].attrib['name'], 60)}' (a URDF is a tree: one parent per link)")
            parent_of[c] = el
            children.setdefault(p, []).append(el)
        roots = [n for n in links if n not in parent_of]
        tree = _Tree(links, joints, parent_of, children, roots[0] if roots else "")
        tree.check_one_tree(rd, roots)
        return tree

    def check_one_tree(self, rd: _Reader, roots: list[str]) -> None:
        """One root, and every link below it (a link not reached from the root is on a cycle)."""
        if len(roots) > 1:
            raise ModelError("the links do not form one tree", source=rd.source, value=_listing(roots),
                             expected="exactly one root link")
        if not self.links:
            raise ModelError("the URDF has no <link>", source=rd.source, expected="a tree of <link>s and <joint>s")
        reached = set(self.below(self.root)) if roots else set()
        for name, el in self.links.items():
            if name not in reached:
                raise rd.fail(self.parent_of[name], "the joints form a cycle (a URDF is a tree)",
                              expected="every link reached from one root link")

    def child(self, j: _Element) -> str:
        return j.find("child").attrib["link"]

    def below(self, link: str) -> list[str]:
        """``link`` and every link below it (iterative; the tree has one parent per link)."""
        out, todo = [], [link]
        while todo:
            n = todo.pop()
            out.append(n)
            todo.extend(self.child(j) for j in self.children.get(n, []))
        return out

    def leaves(self, base: str) -> list[str]:
        return sorted(n for n in self.below(base) if not self.children.get(n))

    def path(self, base: str, tip: str, source: str) -> list[_Element]:
        """The joints from ``base`` down to ``tip``."""
        path, link = [], tip
        while link != base:
            j = self.parent_of.get(link)
            if j is None:
                raise ModelError(f"link '{_clip(tip, 60)}' is not below link '{_clip(base, 60)}'", source=source,
                                 expected="a tip in the subtree of the base")
            path.append(j)
            link = j.find("parent").attrib["link"]
        return path[::-1]


def _named(rd: _Reader, robot_el: _Element, tag: str) -> dict[str, _Element]:
    """The <link> or <joint> children of <robot> by name; a missing or repeated name is an error."""
    out: dict[str, _Element] = {}
    for el in robot_el.findall(tag):
        n = el.attrib.get("name")
        if not n:
            raise rd.fail(el, f"a <{tag}> without a name", field="name", expected="a non-empty name")
        if n in out:
            raise rd.fail(el, f"{tag} '{_clip(n, 60)}' is defined twice, at lines {out[n].line} and {el.line}",
                          n, f"unique {tag} names", field="name")
        out[n] = el
    return out


class _Chain:
    """What the chain base -> tip needs from the tree: its movable joints with the bodies merged
    into their links, the notes on what was left out, locked or snapped."""

    def __init__(self, rd: _Reader, tree: _Tree, base: str, tip: str, lock: dict[str, float],
                 missing_inertial: str):
        self.rd, self.tree, self.base, self.tip = rd, tree, base, tip
        self.lock, self.missing_inertial = lock, missing_inertial
        self.path = tree.path(base, tip, rd.source)
        self.on_path = {id(j) for j in self.path}
        self.notes: list[str] = []

    def walk(self, start: str, X: _Affine, lump: _Lump) -> None:
        """Link ``start`` (moved by the chain) and everything fixed (or locked) to it off the path, in
        document preorder: their bodies are merged into ``lump`` in the frame X maps ``start`` into,
        and the joints left out or locked are noted."""
        todo: list[tuple[str | _Element, _Affine]] = [(start, X)]
        while todo:
            item, X = todo.pop()
            if isinstance(item, str):
                self.add_link(lump, item, X)
                todo.extend((j, X) for j in reversed(self.tree.children.get(item, [])) if id(j) not in self.on_path)
                continue
            jname, jtype, child = item.attrib["name"], item.attrib["type"], self.tree.child(item)
            if jtype == "fixed":
                todo.append((child, X * self.rd.origin(item.find("origin"), f"joint {_clip(jname, 40)}")))
            elif jname in self.lock:
                value = sp.Rational(repr(self.lock[jname]))
                self.notes.append(f"joint '{_clip(jname)}' locked at {float(value)!r}: link '{_clip(child)}' merged")
                todo.append((child, X * self.rd.origin(item.find("origin"), f"joint {_clip(jname, 40)}")
                             * _Affine.of(_motion(jtype, _axis(self.rd, item), value))))
            else:
                self.notes.append(f"joint '{_clip(jname)}' ({jtype}) is off the chain {_clip(self.base)} -> "
                                  f"{_clip(self.tip)}: left out with link '{_clip(child)}' and what hangs on it")

    def add_link(self, lump: _Lump, link: str, X: _Affine) -> None:
        found = self.rd.inertial(self.tree.links[link])
        if found is not None:
            mass, inertia, X_com, rounding = found
            lump.add(mass, inertia, X * X_com, rounding)

    def joints(self) -> tuple[list[GeneralJoint], sp.Matrix]:
        """The movable joints of the path with their merged bodies, and the fixed transform after the last."""
        pending: list[tuple[_Element, GeneralJoint, _Lump]] = []
        since = _IDENTITY  # fixed transforms since the last movable joint's link frame
        for j in self.path:
            jname, jtype, child = j.attrib["name"], j.attrib["type"], self.tree.child(j)
            origin = self.rd.origin(j.find("origin"), f"joint {_clip(jname, 40)}")
            if jtype == "fixed":
                since = since * origin
                if pending:  # links fixed to the base carry nothing the chain moves
                    self.walk(child, since, pending[-1][2])
                continue
            joint = self.movable(j, (since * origin).matrix())
            lump = _Lump()
            self.walk(child, _IDENTITY, lump)
            pending.append((j, joint, lump))
            since = _IDENTITY
        out = []
        for j, joint, lump in pending:
            body = lump.body()
            if lump.count:
                self.rd.check_inertia(body.inertia.tolist(), j, f"the body of link '{_clip(self.tree.child(j), 60)}' "
                                      f"({lump.count} <inertial> merged), moved by", body.inertia.tolist(), lump.rounding)
            out.append(GeneralJoint(joint.name, joint.type, joint.placement, joint.axis, body, joint.limits))
        return out, since.matrix()

    def movable(self, j: _Element, placement: sp.Matrix) -> GeneralJoint:
        """Joint ``j`` of the path (its body still empty), checked: type, mimic, limits, inertial."""
        rd, jname, jtype = self.rd, j.attrib["name"], j.attrib["type"]
        if jtype in ("floating", "planar"):
            raise rd.fail(j, f"a {jtype} joint on the chain is not supported", jtype,
                          "revolute, continuous, prismatic or fixed joints", field="type")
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
                raise rd.fail(lim, "lower limit not below upper limit", (float(lo), float(hi)), "lower < upper")
        child = self.tree.links[self.tree.child(j)]
        if child.find("inertial") is None and self.missing_inertial == "error":
            raise rd.fail(child, "a link moved by a joint has no <inertial>",
                          expected="<inertial> (mass 0 for a massless link), or missing_inertial='zero'")
        return GeneralJoint(jname, MOVABLE[jtype], placement, axis, Body.zero(), limits)


def load_urdf(path_or_text: str | os.PathLike, base: str | None = None, tip: str | None = None, *,
              name: str | None = None, snap_tol: float = HALF_PI_TOL, missing_inertial: str = "error",
              gravity=(0, 0, -9.81), source: str | None = None, lock: dict[str, float] | None = None,
              inertia_check: str = "physical") -> Robot:
    """``kinegen.robot("arm.urdf", base=..., tip=...)``: the serial chain from ``base`` (default: the
    tree's root) to ``tip`` (default: the only leaf). ``missing_inertial="zero"`` accepts movable
    links without <inertial> as massless; ``snap_tol=0`` keeps every angle as written; ``lock``
    ({joint: value}) freezes movable joints off the chain (grippers) and merges what they carry;
    ``inertia_check="psd"`` accepts inertias that are not a rigid body's (see
    :mod:`kinegen.model.inertia_check`). Every option is checked (:func:`_check_options`); every
    problem is a ModelError."""
    label = _label(path_or_text, source)
    options = _check_options(label, base=base, tip=tip, name=name, snap_tol=snap_tol,
                             missing_inertial=missing_inertial, gravity=gravity, source=source, lock=lock,
                             inertia_check=inertia_check)
    source, text, snaps, rd, robot_el, tree = _open_tree(path_or_text, source, options["snap_tol"], inertia_check)
    base = tree.root if base is None else _known(tree.links, base, "base", source)
    if tip is None:
        leaves = tree.leaves(base)
        if len(leaves) != 1:
            raise ModelError("the tree has several leaves: say which is the tip", source=source,
                             value=_listing(leaves), expected="tip=<link name>")
        tip = leaves[0]
    tip = _known(tree.links, tip, "tip", source)
    chain = _Chain(rd, tree, base, tip, options["lock"], missing_inertial)
    _check_lock(chain, source)
    general, tool_placement = chain.joints()
    if len(general) > MAX_JOINTS:
        raise ModelError(f"the chain {_clip(base, 60)} -> {_clip(tip, 60)} has {len(general)} movable joints",
                         source=source, field="tip", expected=f"at most {MAX_JOINTS} (as for TOML robot files)")
    if not general:
        raise ModelError(f"no movable joint between '{_clip(base, 60)}' and '{_clip(tip, 60)}'", source=source,
                         expected="at least one revolute, continuous or prismatic joint")
    joints_ps, tool, frames = to_joints(general, tool_placement)
    rname = name or _identifier(robot_el.attrib.get("name", "urdf_robot"))
    raw_name = robot_el.attrib.get("name", rname)
    notes = [f"imported from URDF {_clip(source, 200)}: chain {_clip(base)} -> {_clip(tip)}, {len(general)} joints; "
             "link frames are the joint-axis frames C_k R_k (z along each axis); fk is the tip link's frame"] + \
            [f"snapped to k*pi/2: {s}" for s in snaps.items] + chain.notes
    return Robot(name=rname, description=f"{_clip(raw_name, MAX_NAME)} from URDF ({_clip(base)} -> {_clip(tip)})",
                 convention="paul-schaffa", gravity=options["gravity"], parameters=(), joints=joints_ps, base=None,
                 tool=None if tool.is_identity else tool, points=(), length_unit="m", source=source, text=text,
                 notes=tuple(notes), axis_frames=frames)


def _open_tree(path_or_text, source: str | None, snap_tol: float, inertia_check: str):
    """Read and parse a URDF (a chain is cut from it, or a tree kept whole): (source's name, text,
    angle snaps, element reader, <robot> element, link/joint tree)."""
    text, read_from = _read(path_or_text)
    source = source or read_from
    snaps = Snaps(snap_tol)
    rd = _Reader(source, snaps, physical=inertia_check == "physical")
    robot_el = _parse_xml(text, source)
    return source, text, snaps, rd, robot_el, _Tree.read(rd, robot_el)


def _label(path_or_text: object, source: object) -> str:
    """What errors about the options name as their source (before the file is read)."""
    if isinstance(source, str) and source:
        return source
    if isinstance(path_or_text, str) and path_or_text.lstrip().startswith("<"):
        return "<urdf string>"
    return str(_clip(str(path_or_text), 200))


def _option_error(label: str, option: str, problem: str, value: object, expected: str) -> ModelError:
    return ModelError(f"load_urdf option '{option}' {problem}", source=label, field=option, value=_clip(value),
                      expected=expected)


def _real(label: str, option: str, value: object, expected: str) -> float:
    """``value`` as a finite float (bools and strings refused), else a ModelError naming ``option``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise _option_error(label, option, "is not a number", value, expected)
    try:
        v = float(value)
    except (OverflowError, ValueError, TypeError):
        v = math.inf
    if not math.isfinite(v):
        raise _option_error(label, option, "is not finite", value, expected)
    return v


def _check_options(label: str, *, base, tip, name, snap_tol, missing_inertial, gravity, source, lock,
                   inertia_check) -> dict:
    """Every load_urdf option checked (type, finite, length, range) before anything is read; the
    names of ``base``, ``tip`` and ``lock`` are checked against the document later."""
    for option, value in (("base", base), ("tip", tip), ("source", source)):
        if value is not None and (not isinstance(value, str) or not value):
            raise _option_error(label, option, "is not a non-empty string", value, "a link name" if option != "source"
                                else "a description of where the URDF comes from")
    if name is not None:
        why = check_identifier(name) or (f"longer than {MAX_NAME} characters" if len(name) > MAX_NAME else None)
        if why:
            raise _option_error(label, "name", f"is {why}", name,
                                f"a C identifier [A-Za-z][A-Za-z0-9_]* of at most {MAX_NAME} characters, not a keyword")
    tol = _real(label, "snap_tol", snap_tol, f"a number >= 0 and < {MAX_SNAP_TOL} (rad)")
    if not 0 <= tol < MAX_SNAP_TOL:
        raise _option_error(label, "snap_tol", "is out of range", snap_tol, f"a number >= 0 and < {MAX_SNAP_TOL} (rad)")
    if not isinstance(missing_inertial, str) or missing_inertial not in ("error", "zero"):
        raise _option_error(label, "missing_inertial", "is not 'error' or 'zero'", missing_inertial, "'error' or 'zero'")
    if not isinstance(inertia_check, str) or inertia_check not in INERTIA_CHECKS:
        raise _option_error(label, "inertia_check", "is not 'physical' or 'psd'", inertia_check,
                            "'physical' (rigid bodies: the triangle inequalities) or 'psd'")
    return {"snap_tol": tol, "gravity": _gravity(label, gravity), "lock": _lock_values(label, lock)}


def _gravity(label: str, gravity: object) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """Three finite numbers as exact values (integers stay integers)."""
    expected = "3 finite numbers (m/s^2), like (0, 0, -9.81)"
    items = list(gravity) if isinstance(gravity, np.ndarray) and gravity.ndim == 1 else gravity
    if not isinstance(items, (list, tuple)) or len(items) != 3:
        raise _option_error(label, "gravity", "is not a vector of 3 numbers", gravity, expected)
    values = [_real(label, "gravity", v, expected) for v in items]
    return tuple(sp.Integer(int(v)) if v == int(v) else sp.Rational(repr(v)) for v in values)


def _lock_values(label: str, lock: object) -> dict[str, float]:
    """{joint name: finite number}; which joints may be locked is checked against the chain."""
    if lock is None:
        return {}
    if not isinstance(lock, Mapping):
        raise _option_error(label, "lock", "is not a mapping", lock, "{joint name: value (rad or m)}")
    out = {}
    for key, value in lock.items():
        if not isinstance(key, str) or not key:
            raise _option_error(label, "lock", "has a key that is not a joint name", key, "joint names as keys")
        out[key] = _real(label, "lock", value, f"a finite number (rad or m) for joint '{_clip(key, 60)}'")
    return out


def _known(links: dict, link: str, option: str, source: str) -> str:
    if link not in links:
        raise ModelError(f"no link named '{_clip(link, 60)}'", source=source, field=option, value=_clip(link),
                         expected="one of " + _listing(list(links)))
    return link


def _check_lock(chain: _Chain, source: str) -> None:
    """Only movable joints the chain carries can be locked: off the path, in a subtree hanging from
    a link the chain moves, reached from it through fixed or locked joints only. Anything else
    (unknown, fixed, on the path, above the base or on another branch, fixed to the base, below a
    joint left out) is a ModelError naming the joint and why."""
    for jn in chain.lock:
        problem = _lock_problem(chain, jn)
        if problem:
            raise ModelError(f"cannot lock joint '{_clip(jn, 60)}': {problem}", source=source, field="lock",
                             value=_clip(jn), expected=f"a movable joint off the chain {_clip(chain.base)} -> "
                             f"{_clip(chain.tip)} that hangs from a link it moves")


def _lock_problem(chain: _Chain, jn: str) -> str | None:
    """Why joint ``jn`` cannot be locked (None if it can): it is followed up the tree to the chain."""
    tree = chain.tree
    j = tree.joints.get(jn)
    if j is None:
        return "no joint of that name"
    if j.attrib["type"] not in MOVABLE:
        return f"a {_clip(j.attrib['type'], 20)} joint, not a movable one"
    if id(j) in chain.on_path:
        return f"it is a joint of the chain {_clip(chain.base)} -> {_clip(chain.tip)}"
    moving = _moving_links(chain)
    fixed = {chain.base} | {tree.child(p) for p in chain.path} - moving
    blocker, link = None, j.find("parent").attrib["link"]
    while link not in moving:
        if link in fixed:
            return f"it is in a subtree hanging from link '{_clip(link, 60)}', which is fixed to the base (not read)"
        above = tree.parent_of.get(link)
        if above is None:
            return f"it is not in a subtree hanging from the chain {_clip(chain.base)} -> {_clip(chain.tip)}"
        if above.attrib["type"] != "fixed" and above.attrib["name"] not in chain.lock:
            blocker = above.attrib["name"]
        link = above.find("parent").attrib["link"]
    if blocker is not None:
        return f"it hangs below joint '{_clip(blocker, 60)}', which is left out (lock that joint too)"
    return None


def _moving_links(chain: _Chain) -> set[str]:
    """The links of the path from the first movable joint on (those the chain moves)."""
    first = next((i for i, j in enumerate(chain.path) if j.attrib["type"] != "fixed"), len(chain.path))
    return {chain.tree.child(j) for j in chain.path[first:]}


def _float_or_none(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def _axis(rd: _Reader, j: _Element) -> tuple:
    """The joint's unit axis (URDF default x), exact; a zero axis is an error at its line."""
    ax_el = j.find("axis")
    raw_axis = rd.numbers(ax_el, "xyz", 3) if ax_el is not None else [1.0, 0.0, 0.0]
    axis = unit_axis([rd.exact(v) for v in raw_axis])
    if axis is None:
        raise rd.fail(ax_el, "zero joint axis", ax_el.attrib.get("xyz"), "a non-zero axis", field="xyz")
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


def _identifier(text: str) -> str:
    """The URDF robot name as a C identifier (it prefixes every generated function and file name):
    other characters become '_', a name not starting with a letter gets 'r_', a keyword '_robot';
    a name longer than MAX_NAME or with non-ASCII characters is clipped and given a short hash of
    the original, so distinct names stay distinct and file names stay short."""
    ident = re.sub(r"[^A-Za-z0-9_]", "_", text)
    if not ident:
        return "urdf_robot"
    if not ("a" <= ident[0].lower() <= "z"):
        ident = "r_" + ident
    if check_identifier(ident) is not None:
        ident += "_robot"
    if len(ident) > MAX_NAME or not text.isascii():
        digest = hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()[:8]
        ident = f"{ident[:MAX_NAME - 9]}_{digest}"
    return ident


def _read(path_or_text: object) -> tuple[str, str]:
    """(text, source) of URDF text given as such, or of a file read with the bounded reader."""
    if isinstance(path_or_text, str) and path_or_text.lstrip().startswith("<"):
        if len(path_or_text) > MAX_URDF_FILE:
            raise ModelError(f"URDF text is {len(path_or_text)} characters", source="<urdf string>",
                             expected=f"at most {MAX_URDF_FILE} bytes")
        return path_or_text, "<urdf string>"
    if not isinstance(path_or_text, (str, os.PathLike)):
        raise ModelError("not URDF text or a path", source="load_urdf", field="path_or_text",
                         value=_clip(repr(path_or_text)), expected="a str (URDF text or path) or an os.PathLike")
    path = os.fspath(path_or_text)
    label = os.fsdecode(path)
    return read_text_bounded(path, MAX_URDF_FILE, what="URDF file", source=label), label
