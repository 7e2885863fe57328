"""Rosa & Paul serial kinematics through star matrices (seed 000, Sections 3-5).

For joint k with axis frame F (T_{k-1} in standard DH, T_k in modified DH and Paul-Schaffa form,
whose z axis is the joint axis through its origin p):

* star matrix Q*_k = T Q_k T^-1 (Eq. 36A) = [[W_k, t_k], [0, 0]] with W_k skew. Revolute: dual
  vector w_k = z, t_k = p x z (Eq. 98; the dual vector is the axis itself, already a column of F);
  prismatic: w_k = 0, t_k = z;
* differentiation matrix D_m = sum_{k<=m} Q*_k qd_k (Eq. 38): dual vector omega_m (angular velocity
  of link m) and translation d_m; velocity of a point V = D_m X (Eq. 39);
* Jacobian of a point X of link m (Eqs. 40, 51, 53): column k <= m is [w_k x X + t_k; w_k];
* star rate Qdot*_k = D_{k-1} Q*_k - Q*_k D_{k-1} (Eq. 63): dual omega_{k-1} x w_k, translation
  omega_{k-1} x t_k - w_k x d_{k-1};
* Ddot_m = Ddot_{m-1} + Qdot*_m qd_m + Q*_m qdd_m (Eqs. 55A/55B): dual alpha_m (angular
  acceleration), translation e_m; acceleration of a point A = Ddot_m X + D_m V (Eq. 54);
* statics (Section 5): outboard-to-inboard sums of the applied forces and of their moments about
  the base origin, projected on each joint's star vector (Eqs. 72-78); and by virtual work,
  tau = -sum_n J_n^T [F_n; M_n] (Eq. 89). Loads act at each link's centre of mass; tau is what the
  actuators must exert to hold them.
"""
from __future__ import annotations

import sympy as sp

from ..ir import Builder, Kernel, Tensor, optimize
from ..model import Robot
from ..model.types import joint_symbols
from ..opcount import cheapest
from .transforms import constant_frames, inputs, joint_matrix, link_recursion, param_subs
from .spatial import skew4

Vec = sp.Matrix


class Chain:
    """Named frames T_0 … T_N of one robot inside one Builder, with star vectors on demand."""

    def __init__(self, robot: Robot, numeric: bool, b: Builder | None = None):
        self.robot, self.numeric = robot, numeric
        self.b = b or Builder()
        self.subs = param_subs(robot, numeric)
        base, self.tool = constant_frames(robot, self.subs)
        self.T = [base if base is not None else sp.eye(4)] + link_recursion(self.b, robot, self.subs, base)
        self._star: dict[int, tuple[Vec, Vec]] = {}
        self._A: dict[int, sp.Matrix] = {}

    @property
    def n(self) -> int:
        return self.robot.dof

    def axis_index(self, k: int) -> int:
        """Index of the frame whose z axis (through its origin) is the axis of joint k."""
        return k - 1 if self.robot.convention == "standard" else k

    def axis(self, k: int) -> tuple[Vec, Vec]:
        f = self.T[self.axis_index(k)]
        return f[:3, 2], f[:3, 3]

    def star(self, k: int) -> tuple[Vec, Vec]:
        """(w_k, t_k): dual vector and translation column of Q*_k."""
        if k not in self._star:
            z, p = self.axis(k)
            if self.robot.joints[k - 1].type == "R":
                w, t = z, self.let(p.cross(z))
            else:
                w, t = sp.zeros(3, 1), z
            self._star[k] = (w, t)
        return self._star[k]

    def A(self, k: int) -> sp.Matrix:
        if k not in self._A:
            self._A[k] = self.b.let_matrix(joint_matrix(self.robot, k, self.subs))
        return self._A[k]

    def let(self, v: sp.Matrix) -> sp.Matrix:
        return v.applyfunc(self.b.let)

    def global_point(self, link: int, local: Vec) -> Vec:
        t = self.T[link]
        return self.let(t[:3, :3] * local + t[:3, 3])

    def local(self, x) -> Vec:
        v = Vec(list(x))
        return v.xreplace(self.subs) if self.subs else v

    def com(self, n: int) -> Vec:
        return self.local(self.robot.joints[n - 1].inertia.com)

    def tool_point(self) -> tuple[int, Vec]:
        """(link, local coordinates) of the tool point: the tool frame origin on the last link."""
        if self.tool is None:
            return self.n, Vec([0, 0, 0])
        return self.n, self.tool[:3, 3]


def optimized_kernel(name: str, ins, outputs, b: Builder, doc: str, **meta) -> Kernel:
    return optimize(Kernel(name, tuple(ins), tuple(outputs), tuple(b.assignments), doc=doc, meta=meta))


def rate_inputs(robot: Robot, numeric: bool, *names: str) -> tuple[Tensor, ...]:
    extra = tuple(Tensor(n, (robot.dof,), joint_symbols(n, robot.dof)) for n in names)
    base = inputs(robot, numeric)
    return base[:1] + extra + base[1:]


# -- star matrices ---------------------------------------------------------------------------------
def star_matrices(robot: Robot, numeric: bool = False) -> Kernel:
    """Q*_1 … Q*_N in the base frame, shape (N, 4, 4): skew 3x3 block and translation column."""
    c = Chain(robot, numeric)
    entries = []
    for k in range(1, c.n + 1):
        entries += skew4(*c.star(k))
    return optimized_kernel("star_matrices", inputs(robot, numeric),
                   [Tensor("Qs", (c.n, 4, 4), tuple(entries))], c.b,
                   "Star matrices Q*_k = T Q_k T^-1 through their dual vectors (Rosa & Paul eq. 36A, 98).")


def velocity_recursion(c: Chain, qd) -> list[tuple[Vec, Vec]]:
    """(omega_m, d_m), the dual vector and translation of D_m, for m = 1..N (Eq. 38)."""
    omega, d = sp.zeros(3, 1), sp.zeros(3, 1)
    out = []
    for k in range(1, c.n + 1):
        w, t = c.star(k)
        omega, d = c.let(omega + w * qd[k - 1]), c.let(d + t * qd[k - 1])
        out.append((omega, d))
    return out


def _star_rates(c: Chain, vel) -> list[tuple[Vec, Vec]]:
    """(u_k, s_k): dual vector and translation of Qdot*_k = D_{k-1} Q*_k - Q*_k D_{k-1} (Eq. 63)."""
    out = []
    for k in range(1, c.n + 1):
        w, t = c.star(k)
        omega, d = vel[k - 2] if k > 1 else (sp.zeros(3, 1), sp.zeros(3, 1))
        out.append((c.let(omega.cross(w)), c.let(omega.cross(t) - w.cross(d))))
    return out


def star_rates(robot: Robot, numeric: bool = False) -> Kernel:
    """Qdot*_1 … Qdot*_N in the base frame, shape (N, 4, 4)."""
    c = Chain(robot, numeric)
    qd = joint_symbols("qd", robot.dof)
    rates = _star_rates(c, velocity_recursion(c, qd))
    entries = [e for u, s in rates for e in skew4(u, s)]
    return optimized_kernel("star_rates", rate_inputs(robot, numeric, "qd"),
                   [Tensor("Qsd", (c.n, 4, 4), tuple(entries))], c.b,
                   "Star-matrix rates Qdot*_k = D_{k-1} Q*_k - Q*_k D_{k-1} (Rosa & Paul eq. 63).")


def acceleration_recursion(c: Chain, vel, qd, qdd) -> list[tuple[Vec, Vec]]:
    """(alpha_m, e_m), dual vector and translation of Ddot_m (Eqs. 55A, 55B)."""
    alpha, e = sp.zeros(3, 1), sp.zeros(3, 1)
    out = []
    for k, (u, s) in enumerate(_star_rates(c, vel), start=1):
        w, t = c.star(k)
        alpha = c.let(alpha + u * qd[k - 1] + w * qdd[k - 1])
        e = c.let(e + s * qd[k - 1] + t * qdd[k - 1])
        out.append((alpha, e))
    return out


def point_motion(c: Chain, vel, acc, link: int, x: Vec, with_acc: bool):
    """Velocity V = D_m X and acceleration A = Ddot_m X + D_m V of global point x on ``link``."""
    if link == 0:
        zero = sp.zeros(3, 1)
        return zero, zero
    omega, d = vel[link - 1]
    v = c.let(omega.cross(x) + d)
    if not with_acc:
        return v, None
    alpha, e = acc[link - 1]
    return v, c.let(alpha.cross(x) + e + omega.cross(v))


def _motion_kernel(robot: Robot, numeric: bool, name: str, what: str, accel: bool) -> Kernel:
    c = Chain(robot, numeric)
    qd, qdd = joint_symbols("qd", robot.dof), joint_symbols("qdd", robot.dof)
    vel = velocity_recursion(c, qd)
    acc = acceleration_recursion(c, vel, qd, qdd) if accel else None
    entries = []
    if what == "links":
        for m in range(1, c.n + 1):
            v, a = point_motion(c, vel, acc, m, c.T[m][:3, 3], accel)
            entries += list(a) + list(acc[m - 1][0]) if accel else list(v) + list(vel[m - 1][0])
        out = Tensor("va" if accel else "v", (c.n, 6), tuple(entries))
    else:
        for p in robot.points:
            x = c.global_point(p.link, c.local(p.xyz))
            v, a = point_motion(c, vel, acc, p.link, x, accel)
            entries += list(a if accel else v)
        out = Tensor("a" if accel else "v", (len(robot.points), 3), tuple(entries))
    names = ("qd", "qdd") if accel else ("qd",)
    docs = {
        ("links", False): "Link frame velocities [v of the origin; omega] in the base frame, (N, 6) (eq. 39).",
        ("links", True): "Link frame accelerations [a of the origin; alpha] in the base frame, (N, 6) (eq. 54).",
        ("points", False): "Velocities V = D_m X of the points of interest, (npoints, 3) (eq. 39).",
        ("points", True): "Accelerations A = Ddot_m X + D_m V of the points of interest (eq. 54).",
    }
    return optimized_kernel(name, rate_inputs(robot, numeric, *names), [out], c.b, docs[what, accel])


def link_velocities(robot: Robot, numeric: bool = False) -> Kernel:
    return _motion_kernel(robot, numeric, "link_velocities", "links", False)


def link_accelerations(robot: Robot, numeric: bool = False) -> Kernel:
    return _motion_kernel(robot, numeric, "link_accelerations", "links", True)


def point_velocities(robot: Robot, numeric: bool = False) -> Kernel:
    return _motion_kernel(robot, numeric, "point_velocities", "points", False)


def point_accelerations(robot: Robot, numeric: bool = False) -> Kernel:
    return _motion_kernel(robot, numeric, "point_accelerations", "points", True)


# -- Jacobians ------------------------------------------------------------------------------------
def _columns_star(c: Chain, link: int, local: Vec) -> list[Vec]:
    """Scheme A (the paper's): column k = [w_k x X + t_k; w_k] with X global (eqs. 40, 51)."""
    x = c.global_point(link, local)
    cols = []
    for k in range(1, c.n + 1):
        if k > link:
            cols.append(sp.zeros(6, 1))
            continue
        w, t = c.star(k)
        cols.append(Vec.vstack(c.let(w.cross(x) + t), w))
    return cols


def _columns_local(c: Chain, link: int, local: Vec) -> list[Vec]:
    """Scheme B: the point in each axis frame by the inward recursion X_{k-1} = A_k X_k; then
    column k = [R (e_z x X_axis); z] for a revolute (R of the axis frame), [z; 0] for a prismatic.
    Zeros of the local coordinates (wrist centres, intersecting axes) then vanish exactly."""
    loc = {link: local}
    for k in range(link, 0, -1):
        a = c.A(k)
        loc[k - 1] = c.let(a[:3, :3] * loc[k] + a[:3, 3])
    cols = []
    for k in range(1, c.n + 1):
        if k > link:
            cols.append(sp.zeros(6, 1))
            continue
        f = c.T[c.axis_index(k)]
        if c.robot.joints[k - 1].type == "R":
            lx = loc[c.axis_index(k)]
            v = c.let(f[:3, 1] * lx[0] - f[:3, 0] * lx[1])
            cols.append(Vec.vstack(v, f[:3, 2]))
        else:
            cols.append(Vec.vstack(f[:3, 2], sp.zeros(3, 1)))
    return cols


SCHEMES = {"star": _columns_star, "local": _columns_local}


def _jacobian_kernel(robot: Robot, numeric: bool, name: str, targets, doc: str) -> Kernel:
    """Cheapest scheme after the passes; ``targets(chain)`` lists (link, local point) pairs."""
    def build(scheme: str) -> Kernel:
        c = Chain(robot, numeric)
        entries = []
        tlist = targets(c)
        for link, local in tlist:
            cols = SCHEMES[scheme](c, link, local)
            entries += [cols[k][r] for r in range(6) for k in range(c.n)]
        shape = (6, c.n) if name == "jacobian" else (len(tlist), 6, c.n)
        return optimized_kernel(name, inputs(robot, numeric), [Tensor("J", shape, tuple(entries))], c.b, doc, scheme=scheme)
    return cheapest(build(s) for s in SCHEMES)


def jacobian(robot: Robot, numeric: bool = False) -> Kernel:
    """Manipulator Jacobian J_F at the tool point, rows [v; omega] in the base frame, (6, N) (eq. 53)."""
    return _jacobian_kernel(robot, numeric, "jacobian", lambda c: [c.tool_point()],
                            "Manipulator Jacobian at the tool point, rows [v; omega], base frame (eq. 53).")


def link_jacobians(robot: Robot, numeric: bool = False) -> Kernel:
    """Member Jacobians J_m = [U_m; W_m] of every link frame origin, (N, 6, N) (eqs. 40, 51, 53)."""
    return _jacobian_kernel(robot, numeric, "link_jacobians",
                            lambda c: [(m, Vec([0, 0, 0])) for m in range(1, c.n + 1)],
                            "Member Jacobians [U_m; W_m] of each link frame origin (eqs. 40, 51, 53).")


def point_jacobians(robot: Robot, numeric: bool = False) -> Kernel:
    """Jacobians of the points of interest, (npoints, 6, N)."""
    return _jacobian_kernel(robot, numeric, "point_jacobians",
                            lambda c: [(p.link, c.local(p.xyz)) for p in robot.points],
                            "Jacobians [U; W] of the points of interest (eqs. 40, 51).")


# -- statics --------------------------------------------------------------------------------------
def _wrench_input(robot: Robot) -> tuple[Tensor, list[tuple[Vec, Vec]]]:
    syms = tuple(sp.Symbol(f"w{n}_{i}", real=True) for n in range(1, robot.dof + 1) for i in range(6))
    loads = [(Vec(syms[6 * n:6 * n + 3]), Vec(syms[6 * n + 3:6 * n + 6])) for n in range(robot.dof)]
    return Tensor("w", (robot.dof, 6), syms), loads


def statics(robot: Robot, numeric: bool = False) -> Kernel:
    """Actuator torques/forces holding forces F_n and moments M_n applied at each link's COM
    (base frame), by the outboard-to-inboard recursion (Rosa & Paul eqs. 72-78)."""
    c = Chain(robot, numeric)
    w_in, loads = _wrench_input(robot)
    force, moment = sp.zeros(3, 1), sp.zeros(3, 1)  # sums over links n..N; moment about the origin
    tau = [None] * c.n
    for n in range(c.n, 0, -1):
        f, m = loads[n - 1]
        com = c.global_point(n, c.com(n))
        force = c.let(force + f)
        moment = c.let(moment + m + com.cross(f))
        w, t = c.star(n)
        tau[n - 1] = c.b.let(-(w.dot(moment) + t.dot(force)))
    ins = inputs(robot, numeric)
    return optimized_kernel("statics", ins[:1] + (w_in,) + ins[1:], [Tensor("tau", (c.n,), tuple(tau))],
                   c.b, "Static actuator torques for wrenches [F; M] at each link COM (eqs. 72-78).")


def statics_virtual_work(robot: Robot, numeric: bool = False) -> Kernel:
    """The same torques by virtual work: tau = -sum_n J_n(COM_n)^T [F_n; M_n] (eq. 89)."""
    def build(scheme: str) -> Kernel:
        c = Chain(robot, numeric)
        w_in, loads = _wrench_input(robot)
        tau = [sp.Integer(0)] * c.n
        for n in range(1, c.n + 1):
            f, m = loads[n - 1]
            wrench = Vec.vstack(f, m)
            for k, col in enumerate(SCHEMES[scheme](c, n, c.com(n))):
                tau[k] = tau[k] - col.dot(wrench)
        ins = inputs(robot, numeric)
        return optimized_kernel("statics_virtual_work", ins[:1] + (w_in,) + ins[1:],
                       [Tensor("tau", (c.n,), tuple(c.b.let(t) for t in tau))], c.b,
                       "Static actuator torques by virtual work, -sum J_n^T [F_n; M_n] (eq. 89).", scheme=scheme)
    return cheapest(build(s) for s in SCHEMES)
