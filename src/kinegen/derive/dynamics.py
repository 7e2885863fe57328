"""Serial-arm dynamics as customized symbolic recursions (Newton–Euler, composite rigid body).

Spatial vectors are kept as pairs of 3-vectors in each link's own frame (Featherstone's notation):
motion [omega; v] at the frame origin, force [n; f]. Joint k's motion subspace S_k is constant in
frame k: modified DH and Paul–Schaffa [e_z; 0] (R) or [0; e_z] (P); standard DH, whose joint axis is
z_(k-1) through the origin of frame k-1, u = (0, sin a, cos a) and S = [u; r x u] with
r = -(a, d sin a, d cos a) (R) or [0; u] (P), as in Luh, Walker and Paul. Zeros and ones of the
table and of the inertial data vanish in the passes, which is what makes the model customized.

* ``rnea``: tau = M(q) qdd + C(q, qd) qd + g(q) by the recursive Newton–Euler algorithm (gravity as
  a base acceleration -g);
* ``gravity`` g(q), ``coriolis`` C(q, qd) qd: the same recursion with qd = qdd = 0, resp. qdd = 0
  and no gravity;
* ``mass_matrix`` M(q) by the composite-rigid-body algorithm (symmetric by construction);
* ``kinetic_energy``: 1/2 sum v_k^T I_k v_k;
* ``forward_dynamics``: qdd = M^-1 (tau - C qd - g) by an LDL^T factorization, no inverse.
"""
from __future__ import annotations

from collections.abc import Iterator

import sympy as sp

from ..errors import SingularError
from ..ir import Builder, Kernel, Tensor, optimize
from ..model import Robot
from ..model.types import joint_symbols
from ..opcount import cheapest
from .articulated import articulated_body
from .transforms import constant_frames, inputs, joint_matrix, param_subs
from .spatial import skew3, skew4

Vec = sp.Matrix
ZERO3 = lambda: sp.zeros(3, 1)


class Body:
    """Link k in its proximal frame F_k (z along joint k's axis, origin on it): the transform from
    F_(k-1) (E = R^T, p), the motion subspace [e_z; 0] (R) or [0; e_z] (P), and the spatial inertia
    at the origin (m, h = m c, I_o = I_c + m (c.c 1 - c c^T)); ``com`` also gives c and I_c (the
    centre-of-mass form of Newton–Euler)."""

    def __init__(self, b: Builder, transform: sp.Matrix, jtype: str, m, h: Vec, i_o: sp.Matrix,
                 com: bool = False):
        a = transform.applyfunc(b.let)
        self.E = a[:3, :3].T
        self.p = a[:3, 3]
        ez = Vec([0, 0, 1])
        self.s_w, self.s_v = (ez, ZERO3()) if jtype == "R" else (ZERO3(), ez)
        self.m = m
        self.h = h.applyfunc(sp.expand).applyfunc(b.let)
        self.I = i_o.applyfunc(sp.expand).applyfunc(b.let)
        # at the centre of mass (only when the mass is not zero): c = h / m, I_c = I_o - m (c.c 1 - c c^T)
        # (only for the centre-of-mass form: h = m c expanded, so cancelling m is exact and cheap, and
        # I_c is a polynomial once c is: expand, not simplify, which stalls on generic geometry)
        self.c = (h / m).applyfunc(sp.cancel) if m != 0 and com else None
        self.Ic = (i_o - m * (self.c.dot(self.c) * sp.eye(3) - self.c * self.c.T)).applyfunc(sp.expand) \
            if self.c is not None else None

    def motion_in(self, b: Builder, w: Vec, v: Vec) -> tuple[Vec, Vec]:
        """^kX_(k-1) [w; v]: from frame k-1 to frame k."""
        return (self.E * w).applyfunc(b.let), (self.E * (v + w.cross(self.p))).applyfunc(b.let)

    def force_out(self, b: Builder, n: Vec, f: Vec) -> tuple[Vec, Vec]:
        """^(k-1)X_k^* [n; f]: from frame k to frame k-1."""
        f1 = (self.E.T * f).applyfunc(b.let)
        return (self.E.T * n + self.p.cross(f1)).applyfunc(b.let), f1

    def inertia_times(self, w: Vec, v: Vec) -> tuple[Vec, Vec]:
        """I_k [w; v] = [I_o w + h x v; m v - h x w]."""
        return self.I * w + self.h.cross(v), self.m * v - self.h.cross(w)

    def torque(self, n: Vec, f: Vec) -> sp.Expr:
        return self.s_w.dot(n) + self.s_v.dot(f)


def _rz(theta) -> sp.Matrix:
    m = sp.eye(4)
    m[:2, :2] = sp.Matrix([[sp.cos(theta), -sp.sin(theta)], [sp.sin(theta), sp.cos(theta)]])
    return m


def _tz(d) -> sp.Matrix:
    m = sp.eye(4)
    m[2, 3] = d
    return m


def _distal_constant(j) -> sp.Matrix:
    """The part of a standard DH matrix after the joint motion: Tz(d) Tx(a) Rx(alpha) for a revolute,
    Tx(a) Rx(alpha) for a prismatic joint (whose d is the motion)."""
    m = sp.eye(4)
    ca, sa = sp.cos(j.alpha), sp.sin(j.alpha)
    m[:3, :3] = sp.Matrix([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    m[0, 3] = j.a
    if j.type == "R":
        m[2, 3] = j.d
    return m


def link_frames(robot: Robot, subs) -> list[tuple[sp.Matrix, sp.Matrix | None]]:
    """(transform F_(k-1) -> F_k, K_k) of every link: the motion between proximal frames and, for a
    standard DH link, the constant K_k = Tz(d)Tx(a)Rx(alpha) that places the robot file's frame k
    in F_k (None where frame k is F_k: modified DH, Paul–Schaffa)."""
    val = (lambda e: sp.sympify(e).xreplace(subs)) if subs else sp.sympify
    out = []
    previous = sp.eye(4)
    for k, j in enumerate(robot.joints, start=1):
        if robot.convention == "standard":
            q = robot.q[k - 1]
            motion = _rz(q + j.offset) if j.type == "R" else _rz(j.theta) * _tz(q + j.offset)
            transform = (previous * motion).applyfunc(val)
            previous = _distal_constant(j)
            out.append((transform, previous.applyfunc(val)))
        else:
            out.append((joint_matrix(robot, k, subs), None))
    return out


def link_inertias(robot: Robot, subs) -> list[tuple[sp.Matrix, str, sp.Expr, Vec, sp.Matrix]]:
    """(transform F_(k-1) -> F_k, joint type, m, h, I_o) of every link in its proximal frame F_k.

    Modified DH and Paul–Schaffa frames already are proximal; a standard DH link k is re-expressed
    in F_k = T_(k-1) J_k (J the joint motion), so that F_(k-1) -> F_k is the constant Tz(d)Tx(a)Rx(alpha)
    of row k-1 followed by J_k, and link k's inertial data (given in frame k = F_k K_k) are moved by
    the constant K_k, exactly, once, at derivation time."""
    val = (lambda e: sp.sympify(e).xreplace(subs)) if subs else sp.sympify
    out = []
    for j, (transform, kk) in zip(robot.joints, link_frames(robot, subs)):
        m = val(j.inertia.mass)
        com = Vec([val(x) for x in j.inertia.com])
        inertia = j.inertia.matrix().applyfunc(val)
        if kk is not None:
            rot = kk[:3, :3]
            com = rot * com + kk[:3, 3]
            inertia = (rot * inertia * rot.T).applyfunc(sp.expand)
        i_o = (inertia + m * (com.dot(com) * sp.eye(3) - com * com.T)).applyfunc(sp.expand)
        out.append((transform, j.type, m, (m * com).applyfunc(sp.expand), i_o))
    return out


def shift_parameters(rot: sp.Matrix, t: Vec, m, h: Vec, i_o: sp.Matrix) -> tuple[sp.Expr, Vec, sp.Matrix]:
    """A body's (m, h, I_o) about a frame's origin re-expressed in a frame in which that frame has
    rotation ``rot`` and origin ``t``: (m, R h + m t, R I_o R^T - m [t]x[t]x - [t]x[R h]x - [R h]x[t]x),
    the parallel-axis theorem for first moments (linear in the parameters)."""
    hr = rot * h
    st, sh = skew3(t), skew3(hr)
    moved = (rot * i_o * rot.T - m * st * st - st * sh - sh * st).applyfunc(sp.expand)
    return m, (hr + m * t).applyfunc(sp.expand), moved


def group_parameters(robot: Robot, links, prismatic: bool = False):
    """Regroup the inertial parameters without changing any joint torque (base parameters).

    For a revolute joint k the part of link k's inertia that is invariant under rotation about its
    axis, m, h = (0, 0, h_z) and I_o = diag(I_yy, I_yy, 0), moves onto link k-1 through the constant
    transform of F_k in F_(k-1) (for k = 1 onto the fixed base, where it drops out); link k keeps
    I_xx - I_yy, I_xy, I_xz, I_yz, I_zz, h_x, h_y and no mass. Torques, the mass matrix and the total
    kinetic energy are unchanged (the moved part's energy and moments about the axis do not depend
    on the joint angle); operations on the zeros vanish. Applied from the tip to the base.

    ``prismatic``: for a prismatic joint k, link k's rotation relative to link k-1 is constant and
    its whole I_o moves onto link k-1 (the energy term 1/2 w^T I_o w is the same), keeping m and h
    (Khalil & Dombre 2002, Sec. 9.5.2)."""
    links = [list(x) for x in links]
    for k in range(len(links) - 1, -1, -1):
        transform, jtype, m, h, i_o = links[k]
        if prismatic and jtype == "P" and any(e != 0 for e in i_o):
            links[k][4] = sp.zeros(3, 3)
            if k:
                rot = transform.xreplace({robot.q[k]: 0})[:3, :3]
                links[k - 1][4] = (links[k - 1][4] + rot * i_o * rot.T).applyfunc(sp.expand)
            continue
        if jtype != "R" or (m == 0 and h[2] == 0 and i_o[1, 1] == 0):
            continue
        sym_h = Vec([0, 0, h[2]])
        sym_i = sp.diag(i_o[1, 1], i_o[1, 1], 0)
        links[k][2:] = [sp.Integer(0), Vec([h[0], h[1], 0]), (i_o - sym_i).applyfunc(sp.expand)]
        if k == 0:
            continue
        fixed = transform.xreplace({robot.q[k]: 0})
        m, moved_h, moved_i = shift_parameters(fixed[:3, :3], fixed[:3, 3], m, sym_h, sym_i)
        parent = links[k - 1]
        parent[2] = parent[2] + m
        parent[3] = (parent[3] + moved_h).applyfunc(sp.expand)
        parent[4] = (parent[4] + moved_i).applyfunc(sp.expand)
    return [tuple(x) for x in links]


def bodies(b: Builder, robot: Robot, subs, grouped: bool = False) -> list[Body]:
    """The links as Bodies in their proximal frames; ``grouped`` regroups the inertial parameters."""
    links = link_inertias(robot, subs)
    if grouped:
        links = group_parameters(robot, links)
    return [Body(b, *link) for link in links]


def gravity_in_base(robot: Robot, subs) -> Vec:
    g = Vec([sp.sympify(x) for x in robot.gravity])
    base, _ = constant_frames(robot, subs)
    g = base[:3, :3].T * g if base is not None else g
    return g.xreplace(subs) if subs else g


def rnea_torques(b: Builder, robot: Robot, subs, qd, qdd, with_gravity: bool = True,
                 form: str = "origin") -> list[sp.Expr]:
    """Newton–Euler in proximal link frames with the first moments h = m c and the inertia I_o
    about each frame origin (Luh, Walker & Paul; Khalil & Kleinfinger's customized form):

        omega_k = E omega_(k-1) + e_z qd_k                       (revolute)
        omegad_k = E omegad_(k-1) + e_z qdd_k + (E omega_(k-1)) x e_z qd_k
        U_k = [omegad_k]x + [omega_k]x [omega_k]x
        a_k = E (a_(k-1) + U_(k-1) p_k) (+ e_z qdd_k + 2 omega_k x e_z qd_k for a prismatic joint)
        F_k = m a_k + U_k h,   N_k = I_o omegad_k + omega_k x (I_o omega_k) + h x a_k
        f_k = F_k + E^T f_(k+1),   n_k = N_k + E^T n_(k+1) + p_(k+1) x (E^T f_(k+1))
        tau_k = n_k . e_z (revolute) or f_k . e_z (prismatic)

    Gravity enters as an acceleration -g of the base. ``form='com'`` writes the link's force and
    moment at its centre of mass instead (F = m (a + U c), N = I_c omegad + omega x I_c omega + c x F),
    which is cheaper when the inertia about the COM is diagonal; ``'grouped'`` regroups the inertial
    parameters first (:func:`group_parameters`), ``'linear'`` / ``'grouped-linear'`` write Euler's
    equation linear in the inertia entries (:func:`euler_linear`); derivations try ``FORMS``."""
    links = link_inertias(robot, subs)
    if form.startswith("grouped"):
        links = group_parameters(robot, links)
    return rnea_from_links(b, robot, subs, links, qd, qdd, with_gravity, form)


def rnea_from_links(b: Builder, robot: Robot, subs, link_data: list[tuple], qd, qdd, with_gravity: bool = True,
                    form: str = "origin") -> list[sp.Expr]:
    """The Newton–Euler recursion of :func:`rnea_torques` over given link data (transform, joint type,
    m, h, I_o) per link in its proximal frame (the robot file's, regrouped, or base parameters)."""
    links = [Body(b, *link, com=form == "com") for link in link_data]
    return newton_euler(b, robot, links, subs, qd, qdd, with_gravity, form)[0]


def newton_euler(b: Builder, robot, links: list[Body], subs, qd, qdd, with_gravity: bool = True,
                 form: str = "origin", parents=None, root=None) -> tuple[list[sp.Expr], tuple[Vec, Vec], dict]:
    """Newton–Euler over the links of a chain or, with ``parents`` (λ(k) of link k, 0-based, −1 the base),
    of a tree (Featherstone 2008 Table 5.1): the forward pass by :func:`link_motions`, each link's force
    and moment at its origin, and the backward pass summing every link's children into it. Returns the
    joint torques, the wrench (n, f) the links hanging from the base exert on it (in the base frame)
    and the links' motions {k: (ω, dω, a, U)}; ``root`` gives the base's motion (a floating base)."""
    let = lambda v: v.applyfunc(b.let)
    named = lambda v, name: b.let_vector(v, name)  # the equations' names survive into the C: w2_x, F3_z
    forces, motions = [], {}
    for k, (body, motion) in enumerate(zip(links, link_motions(b, robot, links, subs, qd, qdd, with_gravity,
                                                                parents, root))):
        i = k + 1
        w, dw, a, u = motions[k] = motion
        if form in LINEAR_FORMS:  # Euler's equation linear in the inertia entries (Khalil's K form)
            force = named(body.m * a + u * body.h, f"F{i}")
            moment = named(euler_linear(body.I, w, dw, b.let) + body.h.cross(a), f"N{i}")
        elif form != "com" or body.c is None:  # first moments and inertia about the frame origin
            force = named(body.m * a + u * body.h, f"F{i}")
            iw = let(body.I * w)
            moment = named(body.I * dw + w.cross(iw) + body.h.cross(a), f"N{i}")
        else:  # at the centre of mass (cheaper when I_c is diagonal and c sparse), moved to the origin
            force = named(body.m * (a + u * body.c), f"F{i}")
            iw = let(body.Ic * w)
            moment = named(body.Ic * dw + w.cross(iw) + body.c.cross(force), f"N{i}")
        forces.append((moment, force))
    n_links = len(links)
    tau = [None] * n_links
    child: dict[int, tuple[Vec, Vec]] = {}  # the wrench of link k's children, in frame k (the base: -1)
    for k in range(n_links - 1, -1, -1):
        n, f = forces[k]
        n_child, f_child = child.get(k, (ZERO3(), ZERO3()))
        n, f = named(n + n_child, f"n{k + 1}"), named(f + f_child, f"f{k + 1}")
        tau[k] = b.let(n[2] if robot.joints[k].type == "R" else f[2])
        parent = k - 1 if parents is None else parents[k]
        if parent >= 0 or root is not None:
            pn, pf = links[k].force_out(b, n, f)
            if parent in child:
                pn, pf = child[parent][0] + pn, child[parent][1] + pf
            child[parent] = (pn, pf)
    return tau, child.get(-1, (ZERO3(), ZERO3())), motions


def link_motions(b: Builder, robot, links: list[Body], subs, qd, qdd, with_gravity: bool = True,
                 parents=None, root=None) -> Iterator[tuple[Vec, Vec, Vec, sp.Matrix]]:
    """The forward recursion of Newton–Euler (Khalil & Kleinfinger): per link, in its proximal frame,
    (omega_k, omegad_k, a_k, U_k) with a_k the acceleration of the frame origin (gravity as a base
    acceleration -g) and U_k = [omegad_k]x + [omega_k]x [omega_k]x; yielded link by link, so a
    caller's per-link work is emitted beside that link's motion. ``parents`` (λ(k), 0-based, −1 the
    base; default k − 1) makes it a tree's; ``root`` = (omega, omegad, a, U) of a moving base (default:
    at rest, accelerating by −g)."""
    let = lambda v: v.applyfunc(b.let)
    named = lambda v, name: b.let_vector(v, name)
    ez = Vec([0, 0, 1])
    if root is None:
        root = (ZERO3(), ZERO3(), -gravity_in_base(robot, subs) if with_gravity else ZERO3(), sp.zeros(3, 3))
    state = {-1: root}
    for k, body in enumerate(links):
        i, revolute = k + 1, robot.joints[k].type == "R"
        w, dw, a, u_prev = state[k - 1 if parents is None else parents[k]]
        a = body.E * (a + u_prev * body.p)
        a = named(a, f"a{i}") if revolute else let(a)
        ew, edw = let(body.E * w), let(body.E * dw)
        if revolute:
            w = named(ew + ez * qd[k], f"w{i}")
            dw = named(edw + ez * qdd[k] + ew.cross(ez) * qd[k], f"wd{i}")
        else:
            w, dw = ew, edw
            a = named(a + ez * qdd[k] + 2 * w.cross(ez) * qd[k], f"a{i}")
        state[k] = (w, dw, a, _u_matrix(b, w, dw))
        yield state[k]


def euler_linear(inertia: sp.Matrix, w: Vec, dw: Vec, let=lambda e: e) -> Vec:
    """I dw + w x (I w) written linear in the six entries of I, over the products p_ij = w_i w_j that
    U already holds (Khalil & Dombre 2002, Sec. 9.3.3, the K vector):

        x: XX wd_x + XY (wd_y - p_xz) + XZ (wd_z + p_xy) + YZ (p_yy - p_zz) + (ZZ - YY) p_yz
        y: YY wd_y + XY (wd_x + p_yz) + YZ (wd_z - p_xy) + XZ (p_zz - p_xx) + (XX - ZZ) p_xz
        z: ZZ wd_z + XZ (wd_x - p_yz) + YZ (wd_y + p_xz) + XY (p_xx - p_yy) + (YY - XX) p_xy

    five products per component instead of I w, I dw and a cross product (seven). ``let`` names each
    bracket, so that a numeric inertia entry multiplies it once (SymPy distributes a number over a
    sum: 0.3 (a - b) would print as 0.3 a - 0.3 b) and the brackets that are entries of U are shared."""
    xx, xy, xz, yy, yz, zz = (inertia[0, 0], inertia[0, 1], inertia[0, 2], inertia[1, 1], inertia[1, 2],
                              inertia[2, 2])
    p = lambda i, j: w[i] * w[j]
    term = lambda coefficient, bracket: coefficient * let(bracket) if coefficient != 0 else sp.Integer(0)
    return Vec([xx * dw[0] + term(xy, dw[1] - p(0, 2)) + term(xz, dw[2] + p(0, 1)) + term(yz, p(1, 1) - p(2, 2))
                + (zz - yy) * p(1, 2),
                yy * dw[1] + term(xy, dw[0] + p(1, 2)) + term(yz, dw[2] - p(0, 1)) + term(xz, p(2, 2) - p(0, 0))
                + (xx - zz) * p(0, 2),
                zz * dw[2] + term(xz, dw[0] - p(1, 2)) + term(yz, dw[1] + p(0, 2)) + term(xy, p(0, 0) - p(1, 1))
                + (yy - xx) * p(0, 1)])


def _u_matrix(b: Builder, w: Vec, dw: Vec) -> sp.Matrix:
    """U = [dw]x + [w]x [w]x (Khalil): its nine entries from six products of w."""
    xx, yy, zz = b.let(w[0] * w[0]), b.let(w[1] * w[1]), b.let(w[2] * w[2])
    xy, xz, yz = b.let(w[0] * w[1]), b.let(w[0] * w[2]), b.let(w[1] * w[2])
    u = sp.Matrix([[-(yy + zz), xy - dw[2], xz + dw[1]],
                   [xy + dw[2], -(xx + zz), yz - dw[0]],
                   [xz - dw[1], yz + dw[0], -(xx + yy)]])
    return u.applyfunc(b.let)


def _zeros(n: int) -> tuple[sp.Integer, ...]:
    return (sp.Integer(0),) * n


def _ins(robot: Robot, numeric: bool, *names: str) -> tuple[Tensor, ...]:
    base = inputs(robot, numeric)
    extra = tuple(Tensor(n, (robot.dof,), joint_symbols(n, robot.dof)) for n in names)
    return base[:1] + extra + base[1:]


# grouped-linear: regrouped parameters and Euler's equation linear in them; with the brackets named
# (euler_linear) it counted below "grouped" (I wd + w x I w) on every arm tried: PUMA 560 numeric
# 199/151 -> 182/149, Panda 360/288 -> 314/291, UR5 185/133 -> 172/127, so it replaced it
FORMS = ("origin", "com", "grouped-linear")
LINEAR_FORMS = ("linear", "grouped-linear")  # Euler's equation by euler_linear


def cheapest_form(build) -> Kernel:
    """The kernel with the fewest Mu + Ad among ``build(form)`` for every Newton–Euler form."""
    return cheapest(build(form) for form in FORMS)


def rnea(robot: Robot, numeric: bool = False) -> Kernel:
    def build(form):
        b = Builder()
        tau = rnea_torques(b, robot, param_subs(robot, numeric), joint_symbols("qd", robot.dof),
                           joint_symbols("qdd", robot.dof), form=form)
        return optimize(Kernel("rnea", _ins(robot, numeric, "qd", "qdd"), (Tensor("tau", (robot.dof,), tuple(tau)),),
                               tuple(b.assignments), doc="Inverse dynamics tau = M qdd + C qd + g (Newton-Euler).",
                               meta={"form": form}))
    return cheapest_form(build)


def gravity(robot: Robot, numeric: bool = False) -> Kernel:
    def build(form):
        b = Builder()
        tau = rnea_torques(b, robot, param_subs(robot, numeric), _zeros(robot.dof), _zeros(robot.dof), form=form)
        return optimize(Kernel("gravity", inputs(robot, numeric), (Tensor("g", (robot.dof,), tuple(tau)),),
                               tuple(b.assignments), doc="Gravity torques g(q).", meta={"form": form}))
    return cheapest_form(build)


def coriolis(robot: Robot, numeric: bool = False) -> Kernel:
    def build(form):
        b = Builder()
        tau = rnea_torques(b, robot, param_subs(robot, numeric), joint_symbols("qd", robot.dof), _zeros(robot.dof),
                           with_gravity=False, form=form)
        return optimize(Kernel("coriolis", _ins(robot, numeric, "qd"), (Tensor("c", (robot.dof,), tuple(tau)),),
                               tuple(b.assignments), doc="Coriolis and centrifugal torques C(q, qd) qd.",
                               meta={"form": form}))
    return cheapest_form(build)


def mass_matrix_entries(b: Builder, robot: Robot, subs, grouped: bool = False) -> sp.Matrix:
    """Composite-rigid-body algorithm: M_ij = S_i^T (composite force of link j's subtree)."""
    links = bodies(b, robot, subs, grouped=grouped)
    return crba_columns(b, links, composite_inertias(b, links))[0]


def composite_inertias(b: Builder, links: list[Body], parents=None, root=None) -> dict[int, tuple]:
    """(m, h, I_o) of every link's subtree in its own frame, each link's moved into its parent's
    (λ(k) of ``parents``, default k − 1) by the parallel-axis theorem for first moments; with ``root``
    (the base's m, h, I_o) the whole robot's lands at index −1 (a floating base)."""
    let = lambda v: v.applyfunc(b.let)
    comp = {k: (body.m, body.h, body.I) for k, body in enumerate(links)}  # composite inertia, frame k
    if root is not None:
        comp[-1] = root
    for k in range(len(links) - 1, -1, -1):
        parent = k - 1 if parents is None else parents[k]
        if parent not in comp:
            continue
        m, h, inert = comp[k]
        body = links[k]
        et = body.E.T
        hr = let(et * h)
        p = body.p
        sp_, sh = skew3(p), skew3(hr)
        moved = (et * inert * body.E - m * sp_ * sp_ - sp_ * sh - sh * sp_).applyfunc(sp.expand)
        pm, ph, pi = comp[parent]
        comp[parent] = (pm + m, let(ph + hr + m * p), let(pi + moved))
    return comp


def crba_columns(b: Builder, links: list[Body], comp: dict[int, tuple], parents=None):
    """M from the composite inertias (Featherstone 2008 Table 6.2): F_i = I^c_i S_i, moved up the
    ancestors j of i only, M_ij = S_j^T F_i; entries of links on other branches are structural zeros,
    never computed. Returns M, {i: F_i in frame i} and {i: (the first link of i's branch, F_i there)}."""
    let = lambda v: v.applyfunc(b.let)
    n = len(links)
    M = sp.zeros(n, n)
    own, top = {}, {}
    for i in range(n - 1, -1, -1):
        m, h, inert = comp[i]
        body = links[i]
        fn = let(inert * body.s_w + h.cross(body.s_v))
        ff = let(m * body.s_v - h.cross(body.s_w))
        own[i] = (fn, ff)
        M[i, i] = b.let(body.torque(fn, ff))
        cur, j = i, i - 1 if parents is None else parents[i]
        while j >= 0:
            fn, ff = links[cur].force_out(b, fn, ff)
            M[i, j] = M[j, i] = b.let(links[j].torque(fn, ff))
            cur, j = j, j - 1 if parents is None else parents[j]
        top[i] = (cur, fn, ff)
    return M, own, top


def mass_matrix(robot: Robot, numeric: bool = False) -> Kernel:
    def build(grouped: bool) -> Kernel:
        b = Builder()
        M = mass_matrix_entries(b, robot, param_subs(robot, numeric), grouped)
        return optimize(Kernel("mass_matrix", inputs(robot, numeric), (Tensor("M", (robot.dof, robot.dof), tuple(M)),),
                               tuple(b.assignments), doc="Joint-space inertia matrix M(q) (composite rigid body).",
                               meta={"grouped": grouped}))
    return cheapest(build(g) for g in (False, True))


def kinetic_energy(robot: Robot, numeric: bool = False) -> Kernel:
    """T = 1/2 sum_k v_k^T I_k v_k over the links' spatial velocities (regrouped parameters allowed:
    the total energy does not change)."""
    def build(grouped: bool) -> Kernel:
        b = Builder()
        qd = joint_symbols("qd", robot.dof)
        w, v = ZERO3(), ZERO3()
        total = sp.Integer(0)
        for k, body in enumerate(bodies(b, robot, param_subs(robot, numeric), grouped=grouped)):
            w, v = body.motion_in(b, w, v)
            w, v = (w + body.s_w * qd[k]).applyfunc(b.let), (v + body.s_v * qd[k]).applyfunc(b.let)
            iw, iv = body.inertia_times(w, v)
            total = b.let(total + (w.dot(iw) + v.dot(iv)) / 2)
        return optimize(Kernel("kinetic_energy", _ins(robot, numeric, "qd"), (Tensor("T", (1,), (total,)),),
                               tuple(b.assignments), doc="Kinetic energy 1/2 sum v_k^T I_k v_k.",
                               meta={"grouped": grouped}))
    return cheapest(build(g) for g in (False, True))


def forward_dynamics(robot: Robot, numeric: bool = False) -> Kernel:
    """qdd = M^-1 (tau - C qd - g): M = L D L^T, forward and back substitution (no inverse)."""
    return cheapest_form(lambda form: _forward_dynamics(robot, numeric, form))


def forward_dynamics_aba(robot: Robot, numeric: bool = False, grouped: bool = False) -> Kernel:
    """qdd by the articulated-body algorithm over the chain (:func:`kinegen.derive.articulated.articulated_body`,
    Featherstone 2008 Table 7.1), the links in their proximal frames (``grouped``: regrouped parameters,
    which leave the equations of motion unchanged)."""
    b = Builder()
    subs = param_subs(robot, numeric)
    n = robot.dof
    qd, tau = joint_symbols("qd", n), joint_symbols("tau", n)
    qdd, _ = articulated_body(b, bodies(b, robot, subs, grouped=grouped), qd, tau, gravity=gravity_in_base(robot, subs),
                              robot=f"robot '{robot.name}'")
    ins = inputs(robot, numeric)
    tensors = ins[:1] + (Tensor("qd", (n,), qd), Tensor("tau", (n,), tau)) + ins[1:]
    return optimize(Kernel("forward_dynamics", tensors, (Tensor("qdd", (n,), tuple(qdd)),), tuple(b.assignments),
                           doc="Forward dynamics qdd = M^-1 (tau - C qd - g) by the articulated-body algorithm.",
                           meta={"form": "aba", "grouped": grouped}))


def _forward_dynamics(robot: Robot, numeric: bool, form: str) -> Kernel:
    b = Builder()
    subs = param_subs(robot, numeric)
    n = robot.dof
    qd, tau = joint_symbols("qd", n), joint_symbols("tau", n)
    bias = rnea_torques(b, robot, subs, qd, _zeros(n), form=form)
    M = mass_matrix_entries(b, robot, subs, grouped=form.startswith("grouped"))
    L = sp.eye(n)
    D, inv = [None] * n, [None] * n
    for j in range(n):
        D[j] = b.let(M[j, j] - sum((L[j, k] ** 2 * D[k] for k in range(j)), sp.Integer(0)))
        if D[j] == 0:
            raise SingularError(f"robot '{robot.name}', joint {j + 1}: the mass matrix is singular for every "
                                f"q (the links moved by joint {j + 1} carry no inertia about it); forward "
                                "dynamics is undefined")
        inv[j] = b.let(1 / D[j])
        for i in range(j + 1, n):
            L[i, j] = b.let((M[i, j] - sum((L[i, k] * L[j, k] * D[k] for k in range(j)), sp.Integer(0))) * inv[j])
    y = [None] * n
    for i in range(n):
        y[i] = b.let(tau[i] - bias[i] - sum((L[i, k] * y[k] for k in range(i)), sp.Integer(0)))
    x = [None] * n
    for i in range(n - 1, -1, -1):
        x[i] = b.let(y[i] * inv[i] - sum((L[k, i] * x[k] for k in range(i + 1, n)), sp.Integer(0)))
    ins = inputs(robot, numeric)
    tensors = ins[:1] + (Tensor("qd", (n,), qd), Tensor("tau", (n,), tau)) + ins[1:]
    return optimize(Kernel("forward_dynamics", tensors, (Tensor("qdd", (n,), tuple(x)),), tuple(b.assignments),
                           doc="Forward dynamics qdd = M^-1 (tau - C qd - g) by L D L^T (no inverse).",
                           meta={"form": form}))


def drive_terms(robot: Robot, subs, qd, qdd) -> list[sp.Expr]:
    """Actuator-side torques of each joint with drive data, referred to the joint through the gear
    ratio G: rotor inertia G^2 Jm qdd, viscous friction G^2 B qd and Coulomb friction G Tc, with
    Tc = Tc+ when the motor turns forwards (G qd > 0), Tc- backwards, 0 at rest:
    G Tc = G ((Tc+ - Tc-)/2 s + (Tc+ + Tc-)/2 s^2), s = sign(G qd)."""
    val = (lambda e: sp.sympify(e).xreplace(subs)) if subs else sp.sympify
    out = []
    for k, j in enumerate(robot.joints):
        if j.drive is None:
            out.append(sp.Integer(0))
            continue
        g, jm, bv = val(j.drive.gear_ratio), val(j.drive.motor_inertia), val(j.drive.viscous)
        pos, neg = (val(x) for x in j.drive.coulomb)
        s = sp.sign(g * qd[k])
        out.append(g * g * jm * qdd[k] + g * g * bv * qd[k] + g * ((pos - neg) / 2 * s + (pos + neg) / 2 * s * s))
    return out


def has_drives(robot: Robot) -> bool:
    return any(j.drive is not None for j in robot.joints)


def drive_torques(robot: Robot, numeric: bool = False) -> Kernel:
    """Drive torques alone: rotor inertia, viscous and Coulomb friction (robot file drive data)."""
    n = robot.dof
    qd, qdd = joint_symbols("qd", n), joint_symbols("qdd", n)
    b = Builder()
    tau = [b.let(t) for t in drive_terms(robot, param_subs(robot, numeric), qd, qdd)]
    ins = tuple(t for t in _ins(robot, numeric, "qd", "qdd") if t.name != "q")
    return optimize(Kernel("drive_torques", ins, (Tensor("tau", (n,), tuple(tau)),), tuple(b.assignments),
                           doc="Drive torques G^2 Jm qdd + G^2 B qd + G Tc(sign(G qd))."))


def actuator_torques(robot: Robot, numeric: bool = False) -> Kernel:
    """rnea plus the drive terms: what the actuators must deliver, referred to the joints."""
    def build(form):
        b = Builder()
        subs = param_subs(robot, numeric)
        qd, qdd = joint_symbols("qd", robot.dof), joint_symbols("qdd", robot.dof)
        rigid = rnea_torques(b, robot, subs, qd, qdd, form=form)
        tau = [b.let(r + d) for r, d in zip(rigid, drive_terms(robot, subs, qd, qdd))]
        return optimize(Kernel("actuator_torques", _ins(robot, numeric, "qd", "qdd"),
                               (Tensor("tau", (robot.dof,), tuple(tau)),), tuple(b.assignments),
                               doc="Inverse dynamics with drive terms: rnea + rotor inertia + friction.",
                               meta={"form": form}))
    return cheapest_form(build)


def equivalent_inertia(robot: Robot, numeric: bool = False) -> Kernel:
    """Equivalent joint inertia (PUMA report Section 4.1): the axial inertia of links i..N about
    joint i's axis, sum_j (I_xx,j + I_yy,j) in frame i-1, which is the diagonal of M (for a
    prismatic joint, the mass it moves)."""
    b = Builder()
    M = mass_matrix_entries(b, robot, param_subs(robot, numeric), grouped=True)
    diag = tuple(M[i, i] for i in range(robot.dof))
    return optimize(Kernel("equivalent_inertia", inputs(robot, numeric), (Tensor("J", (robot.dof,), diag),),
                           tuple(b.assignments), doc="Equivalent joint inertia: axial inertia of links i..N (diag M)."))


def link_kinetic_energy(robot: Robot, numeric: bool = False) -> Kernel:
    """Kinetic energy of each link, 1/2 trace(W I W^T) = 1/2 v_k^T I_k v_k (PUMA report Section 4.1)."""
    b = Builder()
    qd = joint_symbols("qd", robot.dof)
    w, v = ZERO3(), ZERO3()
    energies = []
    for k, body in enumerate(bodies(b, robot, param_subs(robot, numeric))):
        w, v = body.motion_in(b, w, v)
        w, v = (w + body.s_w * qd[k]).applyfunc(b.let), (v + body.s_v * qd[k]).applyfunc(b.let)
        iw, iv = body.inertia_times(w, v)
        energies.append(b.let((w.dot(iw) + v.dot(iv)) / 2))
    return optimize(Kernel("link_kinetic_energy", _ins(robot, numeric, "qd"), (Tensor("T", (robot.dof,), tuple(energies)),),
                           tuple(b.assignments), doc="Kinetic energy of every link, 1/2 v_k^T I_k v_k."))


def rnea_action(robot: Robot, numeric: bool = False) -> Kernel:
    """Inverse dynamics by Legnani's action matrices (PUMA report Section 4.1), a second derivation:

        Phi*_i = sum_{j>=i} skew{(H_g - H_0j) I_j},   phi_i = -Phi*_i o L_i

    with skew{A} = A - A^T, I_j the 4x4 pseudo-inertia of link j in the base frame, H_0j = Ddot_j +
    D_j D_j its acceleration matrix from Rosa & Paul's D matrices, H_g holding gravity in its last
    column, and the pseudo-scalar product with the joint's star matrix L_i = Q*_i = [[w]x, t] giving
    phi_i = -(w . M + t . F) for Phi* = [[[M]x, F], [-F^T, 0]]."""
    from . import star
    n = robot.dof
    c = star.Chain(robot, numeric)
    b, subs = c.b, c.subs
    let = lambda m: m.applyfunc(b.let)
    qd, qdd = joint_symbols("qd", n), joint_symbols("qdd", n)
    vel = star.velocity_recursion(c, qd)
    acc = star.acceleration_recursion(c, vel, qd, qdd)
    g = Vec([sp.sympify(x) for x in robot.gravity])
    g = g.xreplace(subs) if subs else g
    h_g = sp.zeros(4, 4)
    h_g[:3, 3] = g
    val = (lambda e: sp.sympify(e).xreplace(subs)) if subs else sp.sympify
    total = sp.zeros(4, 4)
    tau = [None] * n
    for k in range(n, 0, -1):
        j = robot.joints[k - 1]
        (om, d), (al, e) = vel[k - 1], acc[k - 1]
        D = skew4(om, d)
        H = let(skew4(al, e) + D * D)
        pseudo = let(c.T[k] * _pseudo_inertia(j, val) * c.T[k].T)
        a = let((h_g - H) * pseudo)
        total = let(total + a - a.T)
        w, t = c.star(k)
        moment = Vec([total[2, 1], total[0, 2], total[1, 0]])
        force = total[:3, 3]
        tau[k - 1] = b.let(-(w.dot(moment) + t.dot(force)))
    return optimize(Kernel("rnea_action", star.rate_inputs(robot, numeric, "qd", "qdd"),
                           (Tensor("tau", (n,), tuple(tau)),), tuple(b.assignments),
                           doc="Inverse dynamics by action matrices (Legnani; PUMA report Section 4.1)."))


def _pseudo_inertia(joint, val) -> sp.Matrix:
    """J = [[sum x x^T dm, m c], [m c^T, m]] in the link frame, from I_c, c and m."""
    m = val(joint.inertia.mass)
    c = Vec([val(x) for x in joint.inertia.com])
    i_o = joint.inertia.matrix().applyfunc(val) + m * (c.dot(c) * sp.eye(3) - c * c.T)
    second = (i_o.trace() / 2) * sp.eye(3) - i_o
    out = sp.zeros(4, 4)
    out[:3, :3] = second.applyfunc(sp.expand)
    out[:3, 3] = m * c
    out[3, :3] = (m * c).T
    out[3, 3] = m
    return out


def rnea_tool(robot: Robot, numeric: bool = False) -> Kernel:
    """Inverse dynamics with a wrench f = [F; M] that the tool exerts on its environment (base frame,
    at the tool point): tau = rnea(q, qd, qdd) + J(q)^T f, J the manipulator Jacobian at the tool."""
    from . import star

    def build(form_scheme):
        form, scheme = form_scheme
        c = star.Chain(robot, numeric)
        n = robot.dof
        qd, qdd = joint_symbols("qd", n), joint_symbols("qdd", n)
        wrench = joint_symbols("f", 6)
        rigid = rnea_torques(c.b, robot, c.subs, qd, qdd, form=form)
        link, local = c.tool_point()
        cols = star.SCHEMES[scheme](c, link, local)
        tau = [c.b.let(r + cols[k].dot(Vec(wrench))) for k, r in enumerate(rigid)]
        ins = star.rate_inputs(robot, numeric, "qd", "qdd")
        ins = ins[:3] + (Tensor("f", (6,), wrench),) + ins[3:]
        return optimize(Kernel("rnea_tool", ins, (Tensor("tau", (n,), tuple(tau)),), tuple(c.b.assignments),
                               doc="Inverse dynamics plus the tool wrench: rnea + J^T [F; M] (base frame).",
                               meta={"form": form, "scheme": scheme}))
    return cheapest(build((f, s)) for f in FORMS for s in star.SCHEMES)
