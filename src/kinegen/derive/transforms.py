"""Forward kinematics as recursions with named intermediates.

* ``A_k``: the DH matrix of joint k, standard (Paul) ``Rz(θ) Tz(d) Tx(a) Rx(α)`` or modified (Craig)
  ``Rx(α) Tx(a) Rz(θ) Tz(d)``; exact values stay exact, so zeros and ones vanish.
* Runs of revolute joints with parallel axes (twist α ≡ 0 mod π between them) are multiplied out in
  closed form first and rewritten with the angle-sum identities (``cos(q2 + q3)``): one addition and
  one sin/cos pair replace a 2x2 rotation product.
* ``T_k = T_{k-1} A_k`` entry by entry (link transforms); for the tool pose every split of the chain
  into a left-to-right prefix and a right-to-left suffix is tried, with one rotation column optionally
  completed as the cross product of the other two, and the cheapest kernel after the passes is kept.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy.simplify.fu import TR10i

from ..ir import Builder, Kernel, Tensor, optimize
from ..model import Robot
from ..opcount import cheapest


@dataclass(frozen=True)
class Segment:
    """The product A_first … A_last (1-based joint indices; 0/-1 mark the base/tool frames)."""
    first: int
    last: int
    matrix: sp.Matrix


def dh_matrix(convention: str, theta: sp.Expr, d: sp.Expr, a: sp.Expr, alpha: sp.Expr) -> sp.Matrix:
    ct, st, ca, sa = sp.cos(theta), sp.sin(theta), sp.cos(alpha), sp.sin(alpha)
    if convention == "standard":
        return sp.Matrix([[ct, -st * ca, st * sa, a * ct],
                          [st, ct * ca, -ct * sa, a * st],
                          [0, sa, ca, d],
                          [0, 0, 0, 1]])
    return sp.Matrix([[ct, -st, 0, a],
                      [st * ca, ct * ca, -sa, -sa * d],
                      [st * sa, ct * sa, ca, ca * d],
                      [0, 0, 0, 1]])


def joint_matrix(robot: Robot, k: int, subs: dict | None = None) -> sp.Matrix:
    """A_k for joint k (1-based) with q_k free; ``subs`` bakes parameter values in."""
    j = robot.joints[k - 1]
    q = robot.q[k - 1]
    if j.type == "R":
        return revolute_matrix(robot, k, sp.cos(q + j.offset), sp.sin(q + j.offset), subs)
    if robot.convention == "paul-schaffa":
        motion = sp.eye(4)
        motion[2, 3] = q + j.offset
        m = j.placement.matrix() * motion
    else:
        m = dh_matrix(robot.convention, j.theta, q + j.offset, j.a, j.alpha)
    return m.xreplace(subs) if subs else m


def revolute_matrix(robot: Robot, k: int, c: sp.Expr, s: sp.Expr, subs: dict | None = None) -> sp.Matrix:
    """A_k of revolute joint k with cos θ_k = c and sin θ_k = s given (θ_k = q_k + offset_k)."""
    j = robot.joints[k - 1]
    if robot.convention == "paul-schaffa":
        motion = sp.eye(4)
        motion[:2, :2] = sp.Matrix([[c, -s], [s, c]])
        m = j.placement.matrix() * motion
    else:
        m = dh_matrix(robot.convention, _THETA, j.d, j.a, j.alpha).xreplace({sp.cos(_THETA): c, sp.sin(_THETA): s})
    return m.xreplace(subs) if subs else m


_THETA = sp.Symbol("_theta", real=True)


def axis_rotation(robot: Robot, k: int, subs: dict | None = None) -> sp.Matrix:
    """The constant rotation from the axis frame of joint k to that of joint k+1."""
    if robot.convention == "paul-schaffa":
        m = robot.joints[k].placement.matrix()[:3, :3]
    else:
        twist = robot.joints[k - 1].alpha if robot.convention == "standard" else robot.joints[k].alpha
        c, s = sp.cos(twist), sp.sin(twist)
        m = sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])
    return m.xreplace(subs) if subs else m


def parallel_to_next(robot: Robot, k: int, subs: dict | None = None) -> bool:
    """Whether revolute joints k and k+1 have parallel (or antiparallel) axes, exactly."""
    if k >= robot.dof or robot.joints[k - 1].type != "R" or robot.joints[k].type != "R":
        return False
    return abs(axis_rotation(robot, k, subs)[2, 2]) == 1


def runs(robot: Robot, subs: dict | None = None) -> list[list[int]]:
    """Maximal groups of consecutive joints whose rotations compose by angle sums."""
    groups: list[list[int]] = [[1]]
    for k in range(1, robot.dof):
        if parallel_to_next(robot, k, subs):
            groups[-1].append(k + 1)
        else:
            groups.append([k + 1])
    return groups


def run_product(robot: Robot, joints: list[int], subs: dict | None = None) -> sp.Matrix:
    """A_first … A_last multiplied out and folded with the angle-sum identities (fu's TR10i)."""
    m = joint_matrix(robot, joints[0], subs)
    for k in joints[1:]:
        m = m * joint_matrix(robot, k, subs)
    if len(joints) == 1:
        return m
    return m.applyfunc(lambda e: TR10i(sp.expand(e)))


def constant_frames(robot: Robot, subs: dict | None = None) -> tuple[sp.Matrix | None, sp.Matrix | None]:
    """Base and tool transforms, None when absent or the identity."""
    def mat(frame):
        if frame is None or frame.is_identity:
            return None
        m = frame.matrix()
        return m.xreplace(subs) if subs else m
    return mat(robot.base), mat(robot.tool)


def segments(robot: Robot, subs: dict | None = None) -> list[Segment]:
    """The chain base · runs · tool as a list of constant or closed-form segments."""
    base, tool = constant_frames(robot, subs)
    out = [Segment(0, 0, base)] if base is not None else []
    out += [Segment(g[0], g[-1], run_product(robot, g, subs)) for g in runs(robot, subs)]
    if tool is not None:
        out.append(Segment(-1, -1, tool))
    return out


def mat_mul(b: Builder, left: sp.Matrix, right: sp.Matrix, rows=range(3), cols=range(4)) -> sp.Matrix:
    """Homogeneous product entry by entry; the fourth row [0 0 0 1] is known and never computed."""
    out = sp.zeros(4, 4)
    out[3, :] = sp.Matrix([[0, 0, 0, 1]])
    for i in rows:
        for j in cols:
            out[i, j] = b.let(sum((left[i, l] * right[l, j] for l in range(4)), sp.Integer(0)))
    return out


def complete_rotation(b: Builder, m: sp.Matrix, column: int) -> sp.Matrix:
    """Replace one rotation column by the cross product of the other two (orthonormal, det +1)."""
    out = m.copy()
    i, j = (column + 1) % 3, (column + 2) % 3
    ci, cj = m[:3, i], m[:3, j]
    cross = ci.cross(cj)
    for r in range(3):
        out[r, column] = b.let(cross[r])
    return out


def inputs(robot: Robot, numeric: bool) -> tuple[Tensor, ...]:
    ins = [Tensor("q", (robot.dof,), robot.q)]
    if not numeric and robot.parameters:
        ins.append(Tensor("params", (len(robot.parameters),), robot.param_symbols))
    return tuple(ins)


def param_subs(robot: Robot, numeric: bool) -> dict | None:
    return robot.param_values if numeric else None


def _pose_tensor(name: str, m: sp.Matrix) -> Tensor:
    return Tensor(name, (4, 4), tuple(m))


def link_transforms(robot: Robot, numeric: bool = False) -> Kernel:
    """T_1 … T_N in the base frame (``base`` included), shape (N, 4, 4)."""
    b = Builder()
    subs = param_subs(robot, numeric)
    base, _ = constant_frames(robot, subs)
    transforms = link_recursion(b, robot, subs, base)
    entries = tuple(e for t in transforms for e in t)
    out = Tensor("T", (robot.dof, 4, 4), entries)
    k = Kernel("link_transforms", inputs(robot, numeric), (out,), tuple(b.assignments),
               doc="All link transforms T_k = T_{k-1} A_k, k = 1..N, in the base frame.")
    return optimize(k)


def link_recursion(b: Builder, robot: Robot, subs, base: sp.Matrix | None) -> list[sp.Matrix]:
    """T_k for every link; inside a parallel run T_k = T_{start-1} (A_start … A_k) in closed form."""
    transforms: list[sp.Matrix] = []
    previous = base
    for group in runs(robot, subs):
        start = previous
        for n in range(1, len(group) + 1):
            part = b.let_matrix(run_product(robot, group[:n], subs))
            transforms.append(part if start is None else mat_mul(b, start, part))
        previous = transforms[-1]
    return transforms


def points(robot: Robot, numeric: bool = False) -> Kernel:
    """Positions of the points of interest in the base frame, shape (npoints, 3)."""
    b = Builder()
    subs = param_subs(robot, numeric)
    base, _ = constant_frames(robot, subs)
    transforms = link_recursion(b, robot, subs, base)
    entries = []
    for p in robot.points:
        x = sp.Matrix(list(p.xyz) + [1])
        x = x.xreplace(subs) if subs else x
        t = sp.eye(4) if p.link == 0 and base is None else (base if p.link == 0 else transforms[p.link - 1])
        entries += [b.let(sum((t[i, l] * x[l] for l in range(4)), sp.Integer(0))) for i in range(3)]
    out = Tensor("p", (len(robot.points), 3), tuple(entries))
    k = Kernel("points", inputs(robot, numeric), (out,), tuple(b.assignments),
               doc="Points of interest X_m in the base frame: T_link X.")
    return optimize(k)


def fk(robot: Robot, numeric: bool = False) -> Kernel:
    """The tool pose base · A_1 … A_N · tool, shape (4, 4); cheapest of the candidate schemes."""
    subs = param_subs(robot, numeric)
    segs = segments(robot, subs)
    return cheapest(_fk_candidate(robot, numeric, segs, split, column)
                    for split in range(len(segs) + 1) for column in (None, 0, 1, 2))


def _fk_candidate(robot: Robot, numeric: bool, segs: list[Segment], split: int, column: int | None) -> Kernel:
    b = Builder()
    mats = [b.let_matrix(s.matrix) for s in segs]
    left = None
    for m in mats[:split]:
        left = m if left is None else mat_mul(b, left, m)
    right = None
    for m in reversed(mats[split:]):
        right = m if right is None else mat_mul(b, m, right)
    pose = left if right is None else (right if left is None else mat_mul(b, left, right))
    if column is not None:
        pose = complete_rotation(b, pose, column)
    k = Kernel("fk", inputs(robot, numeric), (_pose_tensor("T", pose),), tuple(b.assignments),
               doc="Tool pose T = base A_1 ... A_N tool (4x4 homogeneous).",
               meta={"scheme": {"split": split, "cross_column": column}})
    return optimize(k)
