"""Tree kernels: the serial recursions run over the parent array λ(i).

Newton–Euler (:func:`kinegen.derive.dynamics.newton_euler`, :func:`~kinegen.derive.dynamics.link_motions`)
and the composite-rigid-body algorithm (:func:`~kinegen.derive.dynamics.composite_inertias`,
:func:`~kinegen.derive.dynamics.crba_columns`) are the serial derivations given ``parents`` (a chain
is the tree whose parents are k − 1); each body is a :class:`kinegen.derive.dynamics.Body` and frame
products are :func:`kinegen.derive.transforms.mat_mul` (Featherstone 2008, Tables 5.1 and 6.2;
Featherstone 2005 for the sparse factorization). Gravity enters as a base acceleration −g. A floating base is body 0 with
Pinocchio's free-flyer coordinates: rotation R(quaternion xyzw), velocity [v; ω] in the base frame,
acceleration [dv; dω] (the derivative of that body velocity, so the origin's acceleration is
dv + ω × v), and its generalized force the base wrench [f; n] in the base frame.
"""
from __future__ import annotations

import sympy as sp

from ..derive.articulated import FloatingRoot, articulated_body
from ..derive.memo import memoized
from ..derive.dynamics import Body, _u_matrix, composite_inertias, crba_columns, link_motions, newton_euler
from ..derive.spatial import skew3
from ..derive.transforms import mat_mul
from ..errors import SingularError
from ..ir import Builder, Kernel, Tensor, optimize
from ..model.types import joint_symbols
from ..opcount import cheapest
from .model import TreeRobot

Vec = sp.Matrix
ZERO3 = lambda: sp.zeros(3, 1)
EZ = Vec([0, 0, 1])


def _motion(jtype: str, q) -> sp.Matrix:
    m = sp.eye(4)
    if jtype == "R":
        m[:2, :2] = sp.Matrix([[sp.cos(q), -sp.sin(q)], [sp.sin(q), sp.cos(q)]])
    else:
        m[2, 3] = q
    return m


def quaternion_matrix(x, y, z, w) -> sp.Matrix:
    """R of a unit quaternion (x, y, z, w) (Pinocchio's and scipy's xyzw order)."""
    return sp.Matrix([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


class Tree:
    """One derivation's symbols and bodies: q (nq), v, a, tau (nv), the joint angles, the bodies
    (``form``: Newton–Euler at each body's origin or at its centre of mass, as for serial arms)."""

    def __init__(self, robot: TreeRobot, b: Builder, form: str = "origin"):
        self.robot, self.b, self.form = robot, b, form
        self.n, self.base = robot.n_joints, 7 if robot.floating else 0
        self.q = joint_symbols("q", robot.nq)
        self.v, self.a, self.tau = (joint_symbols(s, robot.nv) for s in ("v", "a", "tau"))
        self.off = 6 if robot.floating else 0  # index of joint 1 in v
        self.angles = self.q[self.base:]
        self.parents = robot.parents
        self.lam = [p - 1 for p in robot.parents]  # 0-based over the links, −1 the base
        self.links = [Body(b, sp.Matrix(j.placement) * _motion(j.type, self.angles[k]), j.type, j.body.mass,
                           (j.body.mass * j.body.com).applyfunc(sp.expand), _origin_inertia(j.body), com=form == "com")
                      for k, j in enumerate(robot.joints)]
        self.bodies: list[Body | None] = [None] + self.links
        bb = robot.base_body
        self.base_m, self.base_h, self.base_I = bb.mass, (bb.mass * bb.com).applyfunc(sp.expand), _origin_inertia(bb)

    def base_rotation(self) -> sp.Matrix:
        return quaternion_matrix(*self.q[3:7]).applyfunc(self.b.let) if self.robot.floating else sp.eye(3)

    def vindex(self, k: int) -> int:
        return self.off + k - 1

    # -- kinematics ---------------------------------------------------------------------------
    def world(self) -> list[sp.Matrix]:
        """T_0 (base) .. T_n: each body's axis frame in the world, T_k = T_λ(k) X_k."""
        b = self.b
        T0 = sp.eye(4)
        if self.robot.floating:
            T0[:3, :3] = self.base_rotation()
            T0[:3, 3] = Vec(self.q[:3])
        out = [T0]
        for k in range(1, self.n + 1):
            body = self.bodies[k]
            X = sp.eye(4)
            X[:3, :3], X[:3, 3] = body.E.T, body.p
            parent = out[self.parents[k - 1]]
            out.append(X if parent == sp.eye(4) else mat_mul(b, parent, X))
        return out

    def tip_poses(self, T: list[sp.Matrix]) -> list[sp.Matrix]:
        out = []
        for tip in self.robot.tips:
            P = sp.Matrix(tip.placement)
            out.append(T[tip.body] if P == sp.eye(4) else mat_mul(self.b, T[tip.body], P))
        return out

    def point_jacobian(self, T: list[sp.Matrix], body: int, p: Vec) -> sp.Matrix:
        """6 x nv Jacobian of the point p (world) fixed to ``body``, rows [v; ω] in world axes
        (Pinocchio's LOCAL_WORLD_ALIGNED)."""
        b = self.b
        J = sp.zeros(6, self.robot.nv)
        for k in self.robot.ancestors(body):
            z, o = T[k][:3, 2], T[k][:3, 3]
            col = self.vindex(k)
            if self.robot.joints[k - 1].type == "R":
                J[:3, col] = z.cross(p - o).applyfunc(b.let)
                J[3:, col] = z
            else:
                J[:3, col] = z
        if self.robot.floating:
            R, d = T[0][:3, :3], (p - T[0][:3, 3]).applyfunc(b.let)
            J[:3, :3] = R
            for c in range(3):
                J[:3, 3 + c] = R[:, c].cross(d).applyfunc(b.let)
                J[3:, 3 + c] = R[:, c]
        return J

    # -- Newton–Euler over the tree -------------------------------------------------------------
    def root(self, v, a, gravity: bool = True) -> tuple:
        """(ω, dω, a, U) of the base: at rest accelerating by −g, or the free-flyer's (a = dv + ω × v − Rᵀg)."""
        b = self.b
        g = Vec([sp.sympify(x) for x in self.robot.gravity]) if gravity else ZERO3()
        if not self.robot.floating:
            return ZERO3(), ZERO3(), -g, sp.zeros(3, 3)
        w0, dw0 = Vec(v[3:6]), Vec(a[3:6])
        acc0 = b.let_vector(Vec(a[:3]) + w0.cross(Vec(v[:3])) - self.base_rotation().T * g, "a0")
        return w0, dw0, acc0, _u_matrix(b, w0, dw0)

    def motions(self, v, a, gravity: bool = True) -> dict[int, tuple]:
        """The forward pass of Newton–Euler over λ (the serial ``link_motions``): per body, in its frame,
        (ω, dω, a, U), a the classical acceleration of the origin; body 0 is the base."""
        root = self.root(v, a, gravity)
        js = slice(self.off, None)
        out = {0: root}
        for k, m in enumerate(link_motions(self.b, self.robot, self.links, None, v[js], a[js], gravity, self.lam, root)):
            out[k + 1] = m
        return out

    def rnea(self, v, a, gravity: bool = True) -> list[sp.Expr]:
        """tau = M(q) a + C(q, v) v + g(q): the serial Newton–Euler (:func:`newton_euler`) over λ; a
        floating base adds its own F = m a + U h, N = I_o dω + ω × I_o ω + h × a to what its children
        exert on it, tau[:6] = [f; n]."""
        b, robot = self.b, self.robot
        root = self.root(v, a, gravity)
        js = slice(self.off, None)
        tau, (nc, fc), _ = newton_euler(b, robot, self.links, None, v[js], a[js], gravity, self.form, self.lam, root)
        if not robot.floating:
            return list(tau)
        w0, dw0, acc0, u0 = root
        iw = (self.base_I * w0).applyfunc(b.let)
        n0 = b.let_vector(self.base_I * dw0 + w0.cross(iw) + self.base_h.cross(acc0) + nc, "n0")
        f0 = b.let_vector(self.base_m * acc0 + u0 * self.base_h + fc, "f0")
        return [*f0, *n0, *tau]

    # -- composite rigid bodies -----------------------------------------------------------------
    def mass_matrix(self) -> sp.Matrix:
        """Composite-rigid-body algorithm over λ (the serial ``crba_columns``, Featherstone 2008 Table 6.2);
        entries of joints on different branches are structural zeros, never computed. A floating base's
        columns are each F_i moved on into the base frame, its block the whole robot's inertia."""
        b, robot = self.b, self.robot
        root = (self.base_m, self.base_h, self.base_I) if robot.floating else None
        comp = composite_inertias(b, self.links, self.lam, root)
        Mj, _, top = crba_columns(b, self.links, comp, self.lam)
        off = self.off
        M = sp.zeros(robot.nv, robot.nv)
        M[off:, off:] = Mj
        if robot.floating:
            for i in range(self.n - 1, -1, -1):
                cur, fn, ff = top[i]
                fn, ff = self.links[cur].force_out(b, fn, ff)
                for r, e in enumerate((*ff, *fn)):
                    M[r, off + i] = M[off + i, r] = b.let(e)
            M[:6, :6] = base_block(*comp[-1]).applyfunc(b.let)
        return M

    def tree_parents(self) -> list[int]:
        """λ over the nv velocity coordinates (0-based, −1: none); the six base coordinates are a chain."""
        base = [-1, 0, 1, 2, 3, 4] if self.robot.floating else []
        return base + [self.vindex(p) if p else (5 if self.robot.floating else -1) for p in self.parents]

    def ltdl_solve(self, M: sp.Matrix, rhs: list[sp.Expr]) -> list[sp.Expr]:
        """x = M^-1 rhs by the sparse L^T D L factorization of Featherstone (2005), Tables 2 and 3: the fill
        of the factor stays inside the tree's sparsity pattern; one division per coordinate."""
        b, lam, nv = self.b, self.tree_parents(), self.robot.nv
        H = {(i, j): M[i, j] for i in range(nv) for j in self._ancestors(lam, i)}
        inv = [None] * nv
        for k in range(nv - 1, -1, -1):
            if H[k, k] == 0:
                raise SingularError(f"robot '{self.robot.name}', coordinate {k + 1}: the mass matrix is singular "
                                    "for every q (no inertia moves with it); forward dynamics is undefined")
            inv[k] = b.let(1 / H[k, k])
            i = lam[k]
            while i != -1:
                a = b.let(H[k, i] * inv[k])
                j = i
                while j != -1:
                    H[i, j] = b.let(H[i, j] - a * H[k, j])
                    j = lam[j]
                H[k, i] = a
                i = lam[i]
        y = list(rhs)
        for k in range(nv - 1, -1, -1):
            y[k] = b.let(y[k])
            i = lam[k]
            while i != -1:
                y[i] = y[i] - H[k, i] * y[k]
                i = lam[i]
        x = [b.let(y[k] * inv[k]) for k in range(nv)]
        for k in range(nv):
            i = lam[k]
            while i != -1:
                x[k] = x[k] - H[k, i] * x[i]
                i = lam[i]
            x[k] = b.let(x[k])
        return x

    @staticmethod
    def _ancestors(lam: list[int], i: int) -> list[int]:
        out = [i]
        while lam[out[-1]] != -1:
            out.append(lam[out[-1]])
        return out

    # -- centre of mass and centroidal momentum -----------------------------------------------
    def masses(self) -> list[sp.Expr]:
        return [self.robot.base_body.mass] + [j.body.mass for j in self.robot.joints]

    def com_world(self, T) -> tuple[sp.Expr, list[Vec], Vec]:
        """(total mass, each body's first moment m_k c_k in the world, the COM)."""
        b, robot = self.b, self.robot
        bodies = [robot.base_body] + [j.body for j in robot.joints]
        total = sum(self.masses(), sp.Integer(0))
        if total == 0:
            raise SingularError(f"robot '{robot.name}' has no mass: its centre of mass is undefined")
        moments = []
        for k, body in enumerate(bodies):
            c = (T[k][:3, :3] * body.com + T[k][:3, 3]).applyfunc(b.let)
            moments.append((body.mass * c).applyfunc(b.let))
        com = (sum(moments, ZERO3()) / total).applyfunc(b.let)
        return total, moments, com

    def subtree_moments(self, moments: list[Vec]) -> tuple[list[sp.Expr], list[Vec]]:
        """Each joint's subtree mass and world first moment (base: the whole robot)."""
        mass = self.masses()
        sub_m, sub_h = list(mass), list(moments)
        for k in range(self.n, 0, -1):
            p = self.parents[k - 1]
            sub_m[p] = sub_m[p] + sub_m[k]
            sub_h[p] = (sub_h[p] + sub_h[k]).applyfunc(self.b.let)
        return sub_m, sub_h

    def com_jacobian(self, T, total, moments, com) -> sp.Matrix:
        """J_com = sum_k m_k J_(c_k) / M, column k from the subtree of joint k: z × (h_k − m_k o_k) / M."""
        b = self.b
        sub_m, sub_h = self.subtree_moments(moments)
        J = sp.zeros(3, self.robot.nv)
        inv = sp.Integer(1) / total
        for k in range(1, self.n + 1):
            z, o = T[k][:3, 2], T[k][:3, 3]
            if self.robot.joints[k - 1].type == "R":
                col = z.cross(sub_h[k] - sub_m[k] * o) * inv
            else:
                col = z * (sub_m[k] * inv)
            J[:, self.vindex(k)] = col.applyfunc(b.let)
        if self.robot.floating:
            R, d = T[0][:3, :3], (com - T[0][:3, 3]).applyfunc(b.let)
            J[:, :3] = R
            for c in range(3):
                J[:, 3 + c] = R[:, c].cross(d).applyfunc(b.let)
        return J

    def centroidal_matrix(self, T, com) -> sp.Matrix:
        """A_G (Orin, Goswami & Lee 2013): column k is the momentum I^c_k S_k of joint k's subtree moved to
        the COM in world axes, [R f; R n + (o_k − c) × R f]; the base columns from the whole robot's I^c_0."""
        b, robot = self.b, self.robot
        root = (self.base_m, self.base_h, self.base_I) if robot.floating else None
        comp = composite_inertias(b, self.links, self.lam, root)
        _, own, _ = crba_columns(b, self.links, comp, self.lam)
        forces = {k + 1: f for k, f in own.items()}
        A = sp.zeros(6, robot.nv)

        def place(k, fn, ff, col):
            R, o = T[k][:3, :3], T[k][:3, 3]
            lin = (R * ff).applyfunc(b.let)
            ang = (R * fn + (o - com).cross(lin)).applyfunc(b.let)
            A[:3, col], A[3:, col] = lin, ang

        for k in range(1, self.n + 1):
            place(k, *forces[k], self.vindex(k))
        if robot.floating:
            m, h, inert = comp[-1]
            for c in range(3):
                e = Vec([1 if r == c else 0 for r in range(3)])
                place(0, h.cross(e), m * e, c)  # unit linear velocity: (h × e, m e)
                place(0, inert * e, -h.cross(e), 3 + c)  # unit angular velocity: (I_o e, −h × e)
        return A


def _origin_inertia(body) -> sp.Matrix:
    """I_o = I_c + m (c·c 1 − c cᵀ), the inertia about the body frame's origin."""
    c = body.com
    return (body.inertia + body.mass * ((c.T * c)[0] * sp.eye(3) - c * c.T)).applyfunc(sp.expand)


def base_block(m, h: Vec, inert: sp.Matrix) -> sp.Matrix:
    """The 6x6 spatial inertia [[m 1, −[h]x], [[h]x, I_o]] in Pinocchio's [linear; angular] order."""
    out = sp.zeros(6, 6)
    out[:3, :3] = m * sp.eye(3)
    out[:3, 3:] = -skew3(h)
    out[3:, :3] = skew3(h)
    out[3:, 3:] = inert
    return out


# -- the kernels -------------------------------------------------------------------------------------

def _q(t: Tree) -> Tensor:
    return Tensor("q", (t.robot.nq,), t.q)


def _kernel(name: str, t: Tree, ins: tuple[Tensor, ...], outs: tuple[Tensor, ...], doc: str) -> Kernel:
    return optimize(Kernel(name, ins, outs, tuple(t.b.assignments), doc=doc, meta={"form": t.form}))


def fk(robot: TreeRobot, numeric: bool = False) -> Kernel:
    t = Tree(robot, Builder())
    poses = t.tip_poses(t.world())
    return _kernel("fk", t, (_q(t),), (Tensor("T", (len(poses), 4, 4), tuple(e for m in poses for e in m)),),
                   "Pose of every tip in the world (n_tips x 4 x 4), tips in robot.tips order.")


def link_transforms(robot: TreeRobot, numeric: bool = False) -> Kernel:
    t = Tree(robot, Builder())
    T = t.world()[1:]
    return _kernel("link_transforms", t, (_q(t),), (Tensor("T", (len(T), 4, 4), tuple(e for m in T for e in m)),),
                   "Axis frame of every joint's body in the world, T_k = T_parent(k) X_k (n x 4 x 4).")


def jacobian(robot: TreeRobot, numeric: bool = False) -> Kernel:
    t = Tree(robot, Builder())
    T = t.world()
    J = [t.point_jacobian(T, tip.body, p[:3, 3]) for tip, p in zip(robot.tips, t.tip_poses(T))]
    return _kernel("jacobian", t, (_q(t),), (Tensor("J", (len(J), 6, robot.nv), tuple(e for m in J for e in m)),),
                   "Tip Jacobians (n_tips x 6 x nv), rows [v; w] in world axes at each tip (LOCAL_WORLD_ALIGNED).")


def jacobian_bias(robot: TreeRobot, numeric: bool = False) -> Kernel:
    """J̇ v of every tip: its classical acceleration at a = 0 without gravity, [R (a + U p); R dω] in
    world axes (the γ = −J̇ v of contact constraints)."""
    t = Tree(robot, Builder())
    zero = (sp.Integer(0),) * robot.nv
    T = t.world()
    state = t.motions(t.v, zero, gravity=False)
    out = []
    for tip in robot.tips:
        _, dw, acc, u = state[tip.body]
        R, p = T[tip.body][:3, :3], Vec(sp.Matrix(tip.placement)[:3, 3])
        local = (acc + u * p).applyfunc(t.b.let)
        out += [t.b.let(e) for e in (*(R * local), *(R * dw))]
    return _kernel("jacobian_bias", t, (_q(t), Tensor("v", (robot.nv,), t.v)),
                   (Tensor("Jdv", (len(robot.tips), 6), tuple(out)),),
                   "Jdot v of every tip (n_tips x 6): classical acceleration [a; alpha] in world axes at a = 0, no gravity.")


# Newton–Euler at each body's origin, Euler's equation linear in the inertia entries (it counted below
# I wd + w x Iw: Solo-12 rnea 858/738 -> 766/702, TALOS legs 948/849 -> 840/813), or at the centre of
# mass: the cheaper is kept
FORMS = ("linear", "com")


def _by_form(robot: TreeRobot, build) -> Kernel:
    """The kernel with the fewest Mu + Ad among ``build(tree)`` for each Newton–Euler form."""
    return cheapest(build(Tree(robot, Builder(), form)) for form in FORMS)


def _rnea_form(robot: TreeRobot, build) -> Kernel:
    """``build(tree)`` in the form the rnea kernel kept (one derivation instead of one per form)."""
    form = memoized(robot, "rnea", rnea, True).meta["form"]
    return build(Tree(robot, Builder(), form))


def rnea(robot: TreeRobot, numeric: bool = False) -> Kernel:
    def build(t: Tree) -> Kernel:
        return _kernel("rnea", t, (_q(t), Tensor("v", (robot.nv,), t.v), Tensor("a", (robot.nv,), t.a)),
                       (Tensor("tau", (robot.nv,), tuple(t.rnea(t.v, t.a))),),
                       "Inverse dynamics tau = M a + C v + g (Newton-Euler over the tree).")
    return _by_form(robot, build)


def gravity(robot: TreeRobot, numeric: bool = False) -> Kernel:
    zero = (sp.Integer(0),) * robot.nv
    return _by_form(robot, lambda t: _kernel("gravity", t, (_q(t),), (Tensor("g", (robot.nv,), tuple(t.rnea(zero, zero))),),
                                               "Gravity forces g(q)."))


def coriolis(robot: TreeRobot, numeric: bool = False) -> Kernel:
    zero = (sp.Integer(0),) * robot.nv
    return _rnea_form(robot, lambda t: _kernel("coriolis", t, (_q(t), Tensor("v", (robot.nv,), t.v)),
                                             (Tensor("c", (robot.nv,), tuple(t.rnea(t.v, zero, gravity=False))),),
                                             "Coriolis and centrifugal forces C(q, v) v."))


def mass_matrix(robot: TreeRobot, numeric: bool = False) -> Kernel:
    t = Tree(robot, Builder())
    M = t.mass_matrix()
    return _kernel("mass_matrix", t, (_q(t),), (Tensor("M", (robot.nv, robot.nv), tuple(M)),),
                   "Joint-space inertia M(q) by composite rigid bodies; other branches' entries are structural zeros.")


def forward_dynamics(robot: TreeRobot, numeric: bool = False) -> Kernel:
    """a = M^-1 (tau - C v - g): both candidates counted, the cheaper kept (``meta["form"]``: "aba", or
    "crba-ltdl" with the Newton–Euler form of the bias forces)."""
    return cheapest(_candidates(robot, (forward_dynamics_ltdl, forward_dynamics_aba)))


def _candidates(robot: TreeRobot, derivations) -> list[Kernel]:
    """The candidates that derive (one whose recursion meets a structural zero pivot is left out; if all
    do, the first one's error is raised)."""
    out, errors = [], []
    for derive in derivations:
        try:
            out.append(derive(robot))
        except SingularError as exc:
            errors.append(exc)
    if not out:
        raise errors[0]
    return out


def _fd_kernel(t: Tree, x: list, form: str, doc: str) -> Kernel:
    robot = t.robot
    return optimize(Kernel("forward_dynamics", (_q(t), Tensor("v", (robot.nv,), t.v), Tensor("tau", (robot.nv,), t.tau)),
                           (Tensor("a", (robot.nv,), tuple(x)),), tuple(t.b.assignments), doc=doc, meta={"form": form}))


def forward_dynamics_ltdl(robot: TreeRobot, numeric: bool = False) -> Kernel:
    """CRBA and the sparse L^T D L of Featherstone 2005, the bias forces by Newton–Euler in rnea's form."""
    zero = (sp.Integer(0),) * robot.nv

    def build(t: Tree) -> Kernel:
        bias = t.rnea(t.v, zero)
        x = t.ltdl_solve(t.mass_matrix(), [t.b.let(u - h) for u, h in zip(t.tau, bias)])
        return _fd_kernel(t, x, f"crba-ltdl, {t.form}",
                          "Forward dynamics a = M^-1 (tau - C v - g): CRBA and the sparse L^T D L of Featherstone 2005.")
    return _rnea_form(robot, build)


def forward_dynamics_aba(robot: TreeRobot, numeric: bool = False) -> Kernel:
    """The articulated-body algorithm over λ (:func:`kinegen.derive.articulated.articulated_body`,
    Featherstone 2008 Table 7.1); a floating base is its root, solved for its acceleration (Sec. 9.3)."""
    t = Tree(robot, Builder())
    b, off = t.b, t.off
    names = [repr(j.name) for j in robot.joints]
    g = Vec([sp.sympify(x) for x in robot.gravity])
    root = None
    if robot.floating:
        root = FloatingRoot(Vec(t.v[3:6]), Vec(t.v[:3]), t.base_m, t.base_h, t.base_I, Vec(t.tau[3:6]),
                            Vec(t.tau[:3]), (t.base_rotation().T * g).applyfunc(b.let))
    qdd, base = articulated_body(b, t.links, t.v[off:], t.tau[off:], t.lam, g, root, names, f"robot '{robot.name}'")
    x = [*base[1], *base[0], *qdd] if robot.floating else qdd
    return _fd_kernel(t, x, "aba", "Forward dynamics a = M^-1 (tau - C v - g): the articulated-body algorithm "
                                   "(Featherstone 2008 Table 7.1).")


def center_of_mass(robot: TreeRobot, numeric: bool = False) -> Kernel:
    t = Tree(robot, Builder())
    _, _, com = t.com_world(t.world())
    return _kernel("center_of_mass", t, (_q(t),), (Tensor("c", (3,), tuple(com)),),
                   "Centre of mass of all bodies (base included) in the world.")


def com_jacobian(robot: TreeRobot, numeric: bool = False) -> Kernel:
    t = Tree(robot, Builder())
    T = t.world()
    J = t.com_jacobian(T, *t.com_world(T))
    return _kernel("com_jacobian", t, (_q(t),), (Tensor("J", (3, robot.nv), tuple(J)),),
                   "Jacobian of the centre of mass in the world (3 x nv).")


def centroidal_momentum_matrix(robot: TreeRobot, numeric: bool = False) -> Kernel:
    t = Tree(robot, Builder())
    T = t.world()
    _, _, com = t.com_world(T)
    A = t.centroidal_matrix(T, com)
    return _kernel("centroidal_momentum_matrix", t, (_q(t),), (Tensor("A", (6, robot.nv), tuple(A)),),
                   "Centroidal momentum matrix A_G (Orin 2013): [linear; angular about the COM] = A_G v, world axes.")


def centroidal_momentum(robot: TreeRobot, numeric: bool = False) -> Kernel:
    t = Tree(robot, Builder())
    T = t.world()
    _, _, com = t.com_world(T)
    A = t.centroidal_matrix(T, com)
    hg = [t.b.let(sum((A[r, c] * t.v[c] for c in range(robot.nv)), sp.Integer(0))) for r in range(6)]
    return _kernel("centroidal_momentum", t, (_q(t), Tensor("v", (robot.nv,), t.v)), (Tensor("h", (6,), tuple(hg)),),
                   "Centroidal momentum h_G = A_G v: [linear; angular about the COM], world axes.")


DERIVATIONS = {
    "fk": fk, "link_transforms": link_transforms, "jacobian": jacobian, "jacobian_bias": jacobian_bias, "rnea": rnea, "gravity": gravity,
    "coriolis": coriolis, "mass_matrix": mass_matrix, "forward_dynamics": forward_dynamics,
    "center_of_mass": center_of_mass, "com_jacobian": com_jacobian,
    "centroidal_momentum_matrix": centroidal_momentum_matrix, "centroidal_momentum": centroidal_momentum,
}
