"""Spatial and body manipulator Jacobians from the joint twists (Handbook ch. 5, Sec. 5.2).

For the home twists ξₖ = (vₖ, ωₖ) of :func:`kinegen.model.poe.screws` (space frame at q = 0, exact,
any serial robot) and the tool's home pose M:

* the exponential of a zero-pitch twist in closed form (Rodrigues; Handbook eq. 5.3, Murray, Li &
  Sastry 1994 Secs. 2.2-2.3): revolute exp(ξ̂θ) = [[R, (I − R) p], [0, 1]] with
  R = cos θ I + sin θ ω̂ + (1 − cos θ) ω ωᵀ (p on the axis: (I − R)(ω × v) = (I − R) p), prismatic
  exp(ξ̂θ) = [[I, v θ], [0, 1]];
* the spatial Jacobian (Handbook Sec. 5.2, the formula before eq. 5.8; MLS Sec. 3.4): column j = Ad(exp(ξ̂₁q₁) … exp(ξ̂ⱼ₋₁qⱼ₋₁)) ξⱼ,
  Ad(g) = [[R, p̂ R], [0, R]] (MLS Sec. 2.4). Rows [v; ω]: ω the angular velocity, v the velocity of the
  point of the tool body that is at the space (base) origin, V^s = ġ g⁻¹ — not the velocity of the
  tool point (``jacobian`` is that: J_v = v + ω × p_tool);
* the body Jacobian (Handbook eq. 5.9; MLS Sec. 3.4): column j = Ad(exp(ξ̂ⱼ₊₁qⱼ₊₁) … exp(ξ̂ₙqₙ) M)⁻¹ ξⱼ
  = Ad(exp(−B̂ₙqₙ) … exp(−B̂ⱼ₊₁qⱼ₊₁)) Bⱼ with the body twists Bⱼ = Ad(M⁻¹) ξⱼ; V^b = g⁻¹ ġ, the tool's
  twist in the tool frame, J^b = Ad(g⁻¹) J^s. (The Handbook's product starts at exp(ξ̂ⱼqⱼ); the same
  column, since a twist is fixed by its own exponential: Ad(exp(ξ̂ⱼqⱼ)) ξⱼ = ξⱼ.)

Each is also computed from the joint frames of the DH (or Paul–Schaffa) recursion — the spatial
columns are Rosa & Paul's star vectors [p × z; z] (the current twists), the body ones their Ad(g⁻¹) —
and the cheaper kernel after the passes is kept (``meta["form"]``: "screws" or "frames").
"""
from __future__ import annotations

import sympy as sp

from ..ir import Builder, Kernel, Tensor, optimize
from ..model import Robot
from ..model.poe import Screw, screws
from ..opcount import cheapest
from .star import Chain
from .transforms import inputs, mat_mul, param_subs


def skew(w: sp.Matrix) -> sp.Matrix:
    return sp.Matrix([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def exp_twist(b: Builder, screw: Screw, angle: sp.Expr, sign: int = 1) -> sp.Matrix:
    """exp(ξ̂ · sign·angle) in closed form (Rodrigues, Handbook eq. 5.3), entries named in ``b``."""
    out = sp.eye(4)
    a = sp.Matrix(screw.axis)
    if screw.type == "P":
        out[:3, 3] = a * (sign * angle)
        return b.let_matrix(out)
    c, s = sp.cos(angle), sign * sp.sin(angle)
    R = (c * sp.eye(3) + s * skew(a) + (1 - c) * a * a.T).applyfunc(sp.expand)
    R = R.applyfunc(b.let)
    out[:3, :3] = R
    out[:3, 3] = ((sp.eye(3) - R) * sp.Matrix(screw.point)).applyfunc(b.let)
    return out


def adjoint(b: Builder, g: sp.Matrix | None, twist: sp.Matrix) -> sp.Matrix:
    """Ad(g) ξ = [R v + p × (R ω); R ω] (MLS Sec. 2.4); g None is the identity."""
    if g is None:
        return twist
    R, p = g[:3, :3], g[:3, 3]
    w = (R * twist[3:, 0]).applyfunc(b.let)
    v = (R * twist[:3, 0] + p.cross(w)).applyfunc(b.let)
    return sp.Matrix.vstack(v, w)


def _home(robot: Robot, subs) -> tuple[list[Screw], sp.Matrix]:
    """Home screws and tool pose, parameter values baked in when ``subs``."""
    found, _, tool = screws(robot)
    if not subs:
        return found, tool
    moved = [Screw(s.type, tuple(sp.sympify(e).xreplace(subs) for e in s.axis),
                   tuple(sp.sympify(e).xreplace(subs) for e in s.point)) for s in found]
    return moved, tool.xreplace(subs)


def _kernel(robot: Robot, numeric: bool, name: str, b: Builder, cols: list[sp.Matrix], doc: str, form: str) -> Kernel:
    J = sp.Matrix.hstack(*cols)
    out = Tensor(name_of(name), (6, robot.dof), tuple(J))
    return optimize(Kernel(name, inputs(robot, numeric), (out,), tuple(b.assignments), doc=doc, meta={"form": form}))


def name_of(quantity: str) -> str:
    return {"spatial_jacobian": "Js", "body_jacobian": "Jb"}[quantity]


SPATIAL_DOC = ("Spatial manipulator Jacobian J^s (6 x N, rows [v; w], base frame): V^s = [v; w] = J^s qd, "
               "v the velocity of the body point at the base origin (Handbook Sec. 5.2).")
BODY_DOC = "Body manipulator Jacobian J^b (6 x N, rows [v; w], tool frame): V^b = J^b qd (Handbook eq. 5.9)."


def _spatial_screws(robot: Robot, numeric: bool) -> Kernel:
    b = Builder()
    found, _ = _home(robot, param_subs(robot, numeric))
    g, cols = None, []
    for k, (screw, q) in enumerate(zip(found, robot.q)):
        cols.append(adjoint(b, g, screw.twist()))
        if k < robot.dof - 1:
            e = exp_twist(b, screw, q)
            g = e if g is None else mat_mul(b, g, e)
    return _kernel(robot, numeric, "spatial_jacobian", b, cols, SPATIAL_DOC, "screws")


def _spatial_frames(robot: Robot, numeric: bool) -> Kernel:
    c = Chain(robot, numeric)
    cols = []
    for k in range(1, robot.dof + 1):
        w, t = c.star(k)
        cols.append(sp.Matrix.vstack(t, w))
    return _kernel(robot, numeric, "spatial_jacobian", c.b, cols, SPATIAL_DOC, "frames")


def spatial_jacobian(robot: Robot, numeric: bool = False) -> Kernel:
    """J^s, the cheaper of the product of exponentials and the joint-frame recursion."""
    return cheapest([_spatial_screws(robot, numeric), _spatial_frames(robot, numeric)])


def _body_screws(robot: Robot, numeric: bool) -> Kernel:
    b = Builder()
    found, home = _home(robot, param_subs(robot, numeric))
    Rt, p = home[:3, :3].T, home[:3, 3]
    body = [Screw(s.type, tuple((Rt * sp.Matrix(s.axis)).applyfunc(sp.expand)),
                  tuple((Rt * (sp.Matrix(s.point) - p)).applyfunc(sp.expand)) if s.type == "R" else s.point)
            for s in found]  # B = Ad(M^-1) S: axis and point in the tool frame at home
    hinv, cols = None, [None] * robot.dof
    for k in range(robot.dof - 1, -1, -1):
        cols[k] = adjoint(b, hinv, body[k].twist())
        if k > 0:
            e = exp_twist(b, body[k], robot.q[k], sign=-1)
            hinv = e if hinv is None else mat_mul(b, hinv, e)
    return _kernel(robot, numeric, "body_jacobian", b, cols, BODY_DOC, "screws")


def _body_frames(robot: Robot, numeric: bool) -> Kernel:
    c = Chain(robot, numeric)
    g = c.T[-1] if c.tool is None else mat_mul(c.b, c.T[-1], c.b.let_matrix(c.tool))
    Rt, p = g[:3, :3].T, g[:3, 3]
    cols = []
    for k in range(1, robot.dof + 1):
        w, t = c.star(k)  # Ad(g^-1) [t; w] = [R^T (t + w x p); R^T w]
        cols.append(sp.Matrix.vstack(c.let(Rt * (t + w.cross(p))), c.let(Rt * w)))
    return _kernel(robot, numeric, "body_jacobian", c.b, cols, BODY_DOC, "frames")


def body_jacobian(robot: Robot, numeric: bool = False) -> Kernel:
    """J^b, the cheaper of the product of exponentials and the joint-frame recursion."""
    return cheapest([_body_screws(robot, numeric), _body_frames(robot, numeric)])
