"""General joint placements (URDF semantics) as kinegen's Paul–Schaffa chain.

A URDF joint k is a constant placement P_k (xyz, rpy) followed by a rotation about, or a
translation along, a unit axis a_k of the joint frame: C_k = C_{k-1} P_k Rot_a(q). kinegen's
derivations take joint axes along z, so each link gets the axis frame F_k = C_k R_k, R_k an exact
rotation with R_k e_z = a_k (a coordinate permutation when a_k is a coordinate axis). Then
F_k = F_{k-1} (R_{k-1}ᵀ P_k R_k) Rot_z(q): a Paul–Schaffa chain with placement R_{k-1}ᵀ P_k R_k,
link inertia R_kᵀ I R_k about the COM R_kᵀ c, and the tool R_nᵀ T_tool. The tool pose, the
Jacobians and the dynamics are those of the URDF chain; link frame k is C_k R_k.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import sympy as sp

from .types import Frame, Inertia, Joint

HALF_PI_TOL = 1e-10


@dataclass(frozen=True)
class Body:
    """Inertial data in a link frame: mass, COM, inertia (3x3) about the COM."""
    mass: sp.Expr
    com: sp.Matrix
    inertia: sp.Matrix

    @staticmethod
    def zero() -> "Body":
        return Body(sp.Integer(0), sp.zeros(3, 1), sp.zeros(3, 3))

    def moved(self, X: sp.Matrix) -> "Body":
        """The same body in the frame where X (4x4) maps this body's frame."""
        R = X[:3, :3]
        return Body(self.mass, R * self.com + X[:3, 3], R * self.inertia * R.T)

    def __add__(self, other: "Body") -> "Body":
        """Two rigidly joined bodies in one frame (parallel-axis theorem about the joint COM)."""
        m = self.mass + other.mass
        if m == 0:
            return Body.zero()
        c = (self.mass * self.com + other.mass * other.com) / m
        def shift(b: Body) -> sp.Matrix:
            d = b.com - c
            return b.inertia + b.mass * ((d.T * d)[0] * sp.eye(3) - d * d.T)
        return Body(m, c, shift(self) + shift(other))


@dataclass(frozen=True)
class GeneralJoint:
    """One movable joint: placement (4x4, exact) from the previous link frame, unit axis, body."""
    name: str
    type: str  # "R" or "P"
    placement: sp.Matrix
    axis: tuple[sp.Expr, sp.Expr, sp.Expr]
    body: Body
    limits: tuple[sp.Expr, sp.Expr] | None = None


@dataclass
class Snaps:
    """Which angles were replaced by exact multiples of π/2 (and by how much they differed)."""
    tol: float = HALF_PI_TOL
    items: list[str] = field(default_factory=list)

    def angle(self, value: float, where: str) -> sp.Expr:
        """``value`` (rad) as an exact k·π/2 when within ``tol``, else the exact decimal."""
        k = round(value / (math.pi / 2))
        if self.tol > 0 and abs(value - k * math.pi / 2) <= self.tol and (k != 0 or value != 0):
            exact = k * sp.pi / 2
            self.items.append(f"{where}: {value!r} -> {exact}")
            return exact
        return sp.Rational(repr(float(value))) if value != 0 else sp.Integer(0)


def rpy_matrix(rpy) -> sp.Matrix:
    """R = Rz(y) Ry(p) Rx(r): exact where the angles make it rational (0, ±π/2, π), else 17-digit floats."""
    r, p, y = rpy
    m = Frame((0, 0, 0), (r, p, y)).matrix()[:3, :3]
    return m.applyfunc(lambda e: e if e.is_Rational else sp.Float(e.evalf(20), 17))


def transform(xyz, rpy) -> sp.Matrix:
    out = sp.eye(4)
    out[:3, :3] = rpy_matrix(rpy)
    out[:3, 3] = sp.Matrix(xyz)
    return out


def unit_axis(axis) -> tuple[sp.Expr, sp.Expr, sp.Expr] | None:
    """The axis scaled to unit length, exactly; None for a zero axis."""
    v = sp.Matrix(axis)
    n2 = (v.T * v)[0]
    if n2 == 0:
        return None
    return tuple(sp.nsimplify(x / sp.sqrt(n2)) if n2 != 1 else x for x in v)


def axis_frame(axis) -> sp.Matrix:
    """An exact rotation R with R e_z = axis: columns (e1, axis × e1, axis), e1 ⟂ axis built from
    the coordinate axis least aligned with it (so ±x, ±y, ±z give signed permutations)."""
    a = sp.Matrix(axis)
    if list(a) == [0, 0, 1]:
        return sp.eye(3)
    ref = sp.Matrix([1, 0, 0]) if abs(float(a[0])) <= min(abs(float(a[1])), abs(float(a[2]))) + 1e-12 else \
        (sp.Matrix([0, 1, 0]) if abs(float(a[1])) <= abs(float(a[2])) + 1e-12 else sp.Matrix([0, 0, 1]))
    e1 = ref - (ref.T * a)[0] * a
    e1 = (e1 / sp.sqrt((e1.T * e1)[0])).applyfunc(sp.nsimplify)
    e2 = a.cross(e1).applyfunc(sp.simplify)
    return sp.Matrix.hstack(e1, e2, a)


def _six(I: sp.Matrix) -> tuple[sp.Expr, ...]:
    return (I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])


def clean(e: sp.Expr) -> sp.Expr:
    """Exact zeros stay exact; tiny float residue of products (|e| < 1e-15 relative) becomes 0."""
    e = sp.expand(e)
    if e.is_Float and abs(float(e)) < 1e-16:
        return sp.Integer(0)
    return e


def to_joints(joints: list[GeneralJoint], tool: sp.Matrix) -> tuple[tuple[Joint, ...], Frame, tuple[sp.Matrix, ...]]:
    """Paul–Schaffa joints, tool frame and the axis frames R_k of a general chain."""
    out, frames = [], []
    prev = sp.eye(3)
    for i, j in enumerate(joints, start=1):
        R = axis_frame(j.axis)
        lift = sp.eye(4)
        lift[:3, :3] = R
        down = sp.eye(4)
        down[:3, :3] = prev.T
        K = (down * j.placement * lift).applyfunc(clean)
        body = j.body.moved(_rot4(R.T))
        inertia = Inertia(clean(body.mass), tuple(clean(v) for v in body.com),
                          tuple(clean(v) for v in _six(body.inertia)))
        out.append(Joint(index=i, type=j.type, alpha=sp.Integer(0), a=sp.Integer(0), d=sp.Integer(0),
                         theta=sp.Integer(0), offset=sp.Integer(0), name=j.name, inertia=inertia,
                         limits=j.limits, placement=_frame(K)))
        frames.append(R)
        prev = R
    down = sp.eye(4)
    down[:3, :3] = prev.T
    return tuple(out), _frame((down * tool).applyfunc(clean)), tuple(frames)


def _rot4(R: sp.Matrix) -> sp.Matrix:
    m = sp.eye(4)
    m[:3, :3] = R
    return m


def _frame(m: sp.Matrix) -> Frame:
    """A Frame of a 4x4 transform: rpy zero and ``rotation`` set unless the rotation is I."""
    xyz = tuple(m[:3, 3])
    if m[:3, :3] == sp.eye(3):
        return Frame(xyz, (sp.Integer(0),) * 3)
    return Frame(xyz, (sp.Integer(0),) * 3, tuple(m[:3, :3]))


def convert(joints: tuple[Joint, ...], axes: list, tool: Frame | None, points: tuple) -> tuple:
    """The ``urdf`` robot-file convention: joints with ``placement`` Frame(xyz, rpy), inertial data
    in the URDF link frame and an ``axis`` each, tool and points in URDF link frames -> Paul–Schaffa
    joints (drives and limits kept), tool, points and the axis frames."""
    from dataclasses import replace
    from .types import Point
    general = [GeneralJoint(j.name, j.type, j.placement.matrix(), a,
                            Body(j.inertia.mass, sp.Matrix(j.inertia.com), j.inertia.matrix()), j.limits)
               for j, a in zip(joints, axes)]
    ps, tool_frame, frames = to_joints(general, sp.eye(4) if tool is None else tool.matrix())
    ps = tuple(replace(new, drive=old.drive, offset=old.offset) for new, old in zip(ps, joints))
    moved = []
    for pt in points:
        R = frames[pt.link - 1] if pt.link else sp.eye(3)
        moved.append(Point(pt.name, pt.link, tuple(clean(v) for v in R.T * sp.Matrix(pt.xyz))))
    return ps, (None if tool_frame.is_identity else tool_frame), tuple(moved), frames
