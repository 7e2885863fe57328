"""det J as a straight-line program, for arms whose determinant has no cheap factored form.

No elimination with pivoting (it branches) and no division (a zero pivot at some configuration
would give 0/0): the determinant is a Laplace (cofactor) expansion with shared minors, every minor
of the first k columns computed once from the minors of the first k - 1 (Laplace's expansion
along the last column of each minor; 6x6: at most 15 + 20 + 15 + 6 + 1 minors).

The matrix expanded is not the emitted Jacobian but the same determinant written where it is
sparse: det J does not change when the reference point moves (a unimodular shear) nor when the
rows are resolved in another frame (rotations have determinant 1), and not with the base or tool
frame. So J is taken at the origin of a link frame r and resolved in that frame, with the axis
frames of the other joints reached by products of joint matrices outward from r (inverses
written exactly, Rz(-θ) Rx(-α) …). There the column of the joint whose axis frame is r is the
unit column [0 0 0 0 0 1] and its neighbour's is constant; with r at a spherical wrist's centre
the wrist columns lose their linear part, so the expansion is the wrist-partitioned product of
two 3x3 determinants without being told. Every frame r and, for each, the column order that
the zero and unit pattern makes cheapest are tried; the cheapest kernel after the passes is kept.
"""
from __future__ import annotations

from itertools import combinations, permutations

import sympy as sp

from ..ir import Builder, Kernel, Tensor, optimize
from ..model import Robot
from ..opcount import cheapest
from .transforms import inputs, joint_matrix, param_subs

ZERO, UNIT, GENERAL = 0, 1, 2


def _rz(c: sp.Expr, s: sp.Expr) -> sp.Matrix:
    return sp.Matrix([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def _rx(c: sp.Expr, s: sp.Expr) -> sp.Matrix:
    return sp.Matrix([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def _shift(x=0, y=0, z=0) -> sp.Matrix:
    m = sp.eye(4)
    m[0, 3], m[1, 3], m[2, 3] = x, y, z
    return m


def rigid_inverse(m: sp.Matrix) -> sp.Matrix:
    """[R p; 0 1]^-1 = [R^T -R^T p; 0 1]."""
    out = sp.eye(4)
    out[:3, :3] = m[:3, :3].T
    out[:3, 3] = -(m[:3, :3].T * m[:3, 3])
    return out


def inverse_joint_matrix(robot: Robot, k: int, subs: dict | None = None) -> sp.Matrix:
    """A_k^-1, exact: the DH factors inverted in reverse order (standard Rz(θ) Tz(d) Tx(a) Rx(α),
    modified Rx(α) Tx(a) Rz(θ) Tz(d)); Paul–Schaffa: Rz(-θ) or Tz(-q) times the placement's inverse."""
    j = robot.joints[k - 1]
    q = robot.q[k - 1]
    theta, d = (q + j.offset, j.d) if j.type == "R" else (j.theta, q + j.offset)
    if robot.convention == "paul-schaffa":
        motion = _rz(sp.cos(theta), -sp.sin(theta)) if j.type == "R" else _shift(z=-(q + j.offset))
        m = motion * rigid_inverse(j.placement.matrix())
    else:
        rz, rx = _rz(sp.cos(theta), -sp.sin(theta)), _rx(sp.cos(j.alpha), -sp.sin(j.alpha))
        if robot.convention == "standard":
            m = rx * _shift(x=-j.a) * _shift(z=-d) * rz
        else:
            m = _shift(z=-d) * rz * _shift(x=-j.a) * rx
    return m.xreplace(subs) if subs else m


def axis_frame(robot: Robot, k: int) -> int:
    """Index of the link frame whose z axis, through its origin, is the axis of joint k."""
    return k - 1 if robot.convention == "standard" else k


def local_jacobian(b: Builder, robot: Robot, r: int, subs: dict | None) -> sp.Matrix:
    """J at the origin of link frame r, rows [v; w] resolved in frame r (base and tool left out:
    neither changes det J)."""
    n = robot.dof
    frames: dict[int, sp.Matrix] = {r: sp.eye(4)}
    for i in range(r + 1, n + 1):
        frames[i] = _product(b, frames[i - 1], joint_matrix(robot, i, subs))
    for i in range(r - 1, -1, -1):
        frames[i] = _product(b, frames[i + 1], inverse_joint_matrix(robot, i + 1, subs))
    out = sp.zeros(6, n)
    for k in range(1, n + 1):
        f = frames[axis_frame(robot, k)]
        z, p = f[:3, 2], f[:3, 3]
        if robot.joints[k - 1].type == "R":
            out[:3, k - 1] = p.cross(z).applyfunc(b.let)
            out[3:, k - 1] = z
        else:
            out[:3, k - 1] = z
    return out


def _product(b: Builder, left: sp.Matrix, right: sp.Matrix) -> sp.Matrix:
    out = sp.eye(4)
    for i in range(3):
        for j in range(4):
            out[i, j] = b.let(sum((left[i, l] * right[l, j] for l in range(4)), sp.Integer(0)))
    return out


def pattern(m: sp.Matrix) -> tuple[tuple[int, ...], ...]:
    """ZERO, UNIT (±1: a product with it is free) or GENERAL for every entry."""
    kind = lambda e: ZERO if e == 0 else UNIT if e in (1, -1) else GENERAL
    return tuple(tuple(kind(m[i, j]) for j in range(m.cols)) for i in range(m.rows))


def expansion_cost(pat, order: tuple[int, ...]) -> int:
    """Mu + Ad of the shared-minor expansion over columns in ``order``, counting only minors that
    are not structurally zero and that the full determinant needs (what the passes keep)."""
    n = len(order)
    nonzero: list[dict[tuple, list]] = [{}]
    nonzero.append({(r,): [] for r in range(n) if pat[r][order[0]] != ZERO})
    for k in range(2, n + 1):
        col = order[k - 1]
        level = {}
        for rows in combinations(range(n), k):
            terms = [(i, rows[:i] + rows[i + 1:]) for i, r in enumerate(rows)
                     if pat[r][col] != ZERO and rows[:i] + rows[i + 1:] in nonzero[k - 1]]
            if terms:
                level[rows] = terms
        nonzero.append(level)
    full = tuple(range(n))
    if full not in nonzero[n]:
        return 0
    need, cost = {full}, 0
    for k in range(n, 1, -1):
        col = order[k - 1]
        below = set()
        for rows in need:
            terms = nonzero[k][rows]
            cost += len(terms) - 1 + sum(1 for i, sub in terms if pat[rows[i]][col] == GENERAL)
            below.update(sub for _, sub in terms)
        need = below
    return cost


def best_order(pat) -> tuple[int, ...]:
    """The column order with the cheapest expansion (ties: the first in lexicographic order)."""
    n = len(pat)
    return min(permutations(range(n)), key=lambda order: expansion_cost(pat, order))


def laplace(b: Builder, m: sp.Matrix, order: tuple[int, ...]) -> sp.Expr:
    """det m by cofactor expansion with shared minors over the columns taken in ``order``."""
    n = m.rows
    minors = {(r,): m[r, order[0]] for r in range(n)}
    for k in range(2, n + 1):
        col = order[k - 1]
        level = {}
        for rows in combinations(range(n), k):
            total = sp.Integer(0)
            for i, r in enumerate(rows):
                term = m[r, col] * minors[rows[:i] + rows[i + 1:]]
                total += term if (i + 1 + k) % 2 == 0 else -term  # (-1)^(row + column), 1-based
            level[rows] = b.let(total)
        minors = level
    return parity(order) * minors[tuple(range(n))]


def parity(order: tuple[int, ...]) -> int:
    """+1 for an even permutation, -1 for an odd one (the expansion is of the permuted matrix)."""
    inversions = sum(1 for i, j in combinations(range(len(order)), 2) if order[i] > order[j])
    return -1 if inversions % 2 else 1


def straight_line(robot: Robot, numeric: bool = False) -> Kernel:
    """det J by shared-minor Laplace expansion of J in the link frame that makes it cheapest."""
    subs = param_subs(robot, numeric)
    candidates = []
    for r in range(robot.dof + 1):
        b = Builder()
        m = local_jacobian(b, robot, r, subs)
        order = best_order(pattern(m))
        det = b.let(laplace(b, m, order))
        candidates.append(optimize(Kernel(
            "jacobian_det", inputs(robot, numeric), (Tensor("det", (1,), (det,)),), tuple(b.assignments),
            doc="Determinant of the manipulator Jacobian: Laplace expansion with shared minors of J at the "
                f"origin of frame {r}, resolved there.",
            meta={"frame": r, "order": order})))
    return cheapest(candidates)
