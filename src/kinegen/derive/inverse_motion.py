"""Inverse velocity and acceleration in closed form: q̇ = J⁻¹V, q̈ = J⁻¹(A − J̇q̇) (PUMA report 2.2).

No inverse is formed and no general 6x6 elimination is emitted. For a 6R arm with a spherical wrist
the Jacobian taken at the wrist centre and resolved in frame 3 is block lower triangular,

    [v_w]   [A  0] [q̇_arm  ]      A: linear velocity of the wrist centre from joints 1-3,
    [ω  ] = [B  C] [q̇_wrist],     C: the wrist axes z4, z5, z6,

so the 6x6 solve is two 3x3 solves by Cramer's rule (det A · det C = det J: the elbow/shoulder
and wrist factors of ``kinegen.singularities``). The right-hand side is moved from the tool point
to the wrist centre (v_w = v + ω × (p_w − p_t)) and resolved in frame 3; the columns are closed
forms of the joint angles in frame 3 (frame 3 is where joints 1-3 end and 4-6 begin).
"""
from __future__ import annotations

import sympy as sp

from ..ir import Builder, Kernel, Tensor
from ..model import Robot
from .analytic_ik import _inverse, structure
from .simplify import compact
from .star import Chain, Vec, acceleration_recursion, optimized_kernel, point_motion, rate_inputs, velocity_recursion
from .transforms import joint_matrix, param_subs
from ..model.types import joint_symbols


def _tool(c: Chain) -> Vec:
    link, local = c.tool_point()
    return c.global_point(link, local)


def _bias(c: Chain, qd) -> tuple[Vec, Vec]:
    """J̇ q̇ at the tool point: its acceleration with q̈ = 0, [a; α] (Rosa & Paul eq. 54)."""
    zero = [sp.Integer(0)] * c.n
    vel = velocity_recursion(c, qd)
    acc = acceleration_recursion(c, vel, qd, zero)
    _, a = point_motion(c, vel, acc, c.n, _tool(c), True)
    return a, acc[c.n - 1][0]


def jacobian_bias(robot: Robot, numeric: bool = False) -> Kernel:
    """J̇(q, q̇) q̇ at the tool point, rows [a; α] in the base frame, (6,)."""
    c = Chain(robot, numeric)
    qd = joint_symbols("qd", robot.dof)
    a, alpha = _bias(c, qd)
    return optimized_kernel("jacobian_bias", rate_inputs(robot, numeric, "qd"), [Tensor("b", (6,), tuple(a) + tuple(alpha))],
                   c.b, "Bias acceleration J̇ q̇ of the tool point, rows [a; alpha], base frame (eq. 54 with q̈ = 0).")


def _axes_in_frame3(c: Chain, robot: Robot, numeric: bool) -> list[tuple[Vec, Vec]]:
    """(z_k, p_k) of every joint axis in frame-3 coordinates, closed forms of q (angle sums folded)."""
    subs = param_subs(robot, numeric)
    out = []
    for k in range(1, 7):
        a = c.axis_index(k)
        m = sp.eye(4)
        if a < 3:
            for j in range(a + 1, 4):
                m = m * joint_matrix(robot, j, subs)
            m = _inverse(m)
        else:
            for j in range(4, a + 1):
                m = m * joint_matrix(robot, j, subs)
        m = m.applyfunc(compact)
        out.append((c.let(m[:3, 2]), c.let(m[:3, 3])))
    return out


def _cramer(b: Builder, m: sp.Matrix, rhs: Vec) -> Vec:
    """x with m x = rhs by Cramer's rule: adjugate columns, one determinant, one division."""
    cof = sp.zeros(3, 3)
    for i in range(3):
        for j in range(3):
            r = [x for x in range(3) if x != i]
            s = [y for y in range(3) if y != j]
            cof[i, j] = b.let((-1) ** (i + j) * (m[r[0], s[0]] * m[r[1], s[1]] - m[r[0], s[1]] * m[r[1], s[0]]))
    inv_det = b.let(1 / b.let(sum((m[0, j] * cof[0, j] for j in range(3)), sp.Integer(0))))
    return Vec([b.let(inv_det * sum((cof[j, i] * rhs[j] for j in range(3)), sp.Integer(0))) for i in range(3)])


def _block_solve(c: Chain, robot: Robot, numeric: bool, lin: Vec, ang: Vec) -> list[sp.Expr]:
    """J x = [lin; ang] at the tool point through the block-triangular form at the wrist centre."""
    st = structure(robot, numeric)
    r = c.let(c.T[st.wrist_frame][:3, 3] - _tool(c))
    r3 = c.T[3][:3, :3]
    lin_w = c.let(lin + ang.cross(r))
    l3, a3 = c.let(r3.T * lin_w), c.let(r3.T * ang)
    axes = _axes_in_frame3(c, robot, numeric)
    w3 = st.wrist_in_3.xreplace(param_subs(robot, numeric) or {})
    arm = sp.zeros(3, 3)
    for k in range(3):
        z, p = axes[k]
        arm[:, k] = c.let(z.cross(w3 - p))
    x = _cramer(c.b, arm, l3)
    rest = c.let(a3 - sum((axes[k][0] * x[k] for k in range(3)), sp.zeros(3, 1)))
    wrist = sp.Matrix.hstack(*(axes[k][0] for k in range(3, 6)))
    y = _cramer(c.b, wrist, rest)
    return list(x) + list(y)


def inverse_velocity(robot: Robot, numeric: bool = False) -> Kernel:
    """q̇ = J⁻¹ V for V = [v; ω] of the tool point in the base frame (PUMA report 2.2)."""
    c = Chain(robot, numeric)
    V = joint_symbols("V", 6)
    qd = _block_solve(c, robot, numeric, Vec(V[:3]), Vec(V[3:]))
    ins = rate_inputs(robot, numeric, "V")
    return optimized_kernel("inverse_velocity", ins, [Tensor("qd", (6,), tuple(qd))], c.b,
                   "Joint rates q̇ = J⁻¹ V of a tool twist V = [v; omega] (block-triangular solve at the wrist centre).")


def inverse_acceleration(robot: Robot, numeric: bool = False) -> Kernel:
    """q̈ = J⁻¹ (A − J̇ q̇) for A = [a; α] of the tool point in the base frame (PUMA report 2.2)."""
    c = Chain(robot, numeric)
    qd, A = joint_symbols("qd", 6), joint_symbols("A", 6)
    a, alpha = _bias(c, qd)
    lin, ang = c.let(Vec(A[:3]) - a), c.let(Vec(A[3:]) - alpha)
    qdd = _block_solve(c, robot, numeric, lin, ang)
    ins = rate_inputs(robot, numeric, "qd", "A")
    return optimized_kernel("inverse_acceleration", ins, [Tensor("qdd", (6,), tuple(qdd))], c.b,
                   "Joint accelerations q̈ = J⁻¹ (A − J̇ q̇) of a tool acceleration A = [a; alpha].")
