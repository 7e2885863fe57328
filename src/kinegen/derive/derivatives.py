"""Exact partial derivatives of the dynamics and kinematics for optimal control (issue 17).

Every kernel here is an existing derivation (the primal) put through the tangent-mode pass of
:mod:`kinegen.ir.tangent` (Griewank & Walther, *Evaluating Derivatives*, Section 3.1), through its
reverse-mode (adjoint) pass (Section 3.2, vector form: one adjoint sweep per output entry, sharing
the partials), and, where the inlined closed form is of moderate size, through
``sympy.Matrix.jacobian`` of the inlined outputs; the cheapest after the passes is kept
(``kinegen.opcount.cheapest``; ``meta["method"]`` says which: "tangent", "adjoint" or "jacobian").

For inverse dynamics reverse mode wins: the adjoint of tau_i reaches only the forces of links
i..N (tau_i = S_i^T f_i, f_i the force of the subtree of link i), so the expensive link-force
part (N_k = I_k omegad_k + omega_k x I_k omega_k + h_k x a_k with full inertia tensors) is swept
for the N(N+1)/2 pairs k >= i, where tangent mode sweeps it for every (direction, link) pair
with k >= j over 2N directions (q and qd), about twice as many; and the tangents of the backward
recursion d f_i / d q_j run down to the base for every j, the adjoints only up to the tip. This
is the structure of Carpentier & Mansard's Algorithm 1 (the j <= i and j > i blocks handled by
different sweeps), obtained here from the straight-line program of the customized Newton–Euler
recursion instead of world-frame spatial algebra, so the zeros of the local frames survive.

* ``rnea_derivatives(q, qd, qdd)``: d tau / d q and d tau / d qd (N x N each) of the Newton–Euler
  torques, for every Newton–Euler form (d tau / d qdd = M(q) is ``mass_matrix``). These are the
  quantities of Carpentier & Mansard, "Analytical derivatives of rigid body dynamics algorithms"
  (RSS 2018), ``computeRNEADerivatives``.
* ``forward_dynamics_derivatives(q, qd, tau)``: with qdd = FD(q, qd, tau) and tau = ID(q, qd, qdd),
  differentiating ID(q, qd, FD(q, qd, tau)) = tau gives (Carpentier & Mansard 2018, Eq. 11)

      d qdd / d q = -M^-1 d ID / d q,   d qdd / d qd = -M^-1 d ID / d qd,   d qdd / d tau = M^-1,

  evaluated at qdd = FD(q, qd, tau), all from one L D L^T factorization of M (forward and back
  substitution; M^-1 is symmetric, so only its lower triangle is solved for). The tangent of the
  forward-dynamics kernel itself (the factorization differentiated) is the other candidate. Outputs
  ``dqdd_dq``, ``dqdd_dqd``, ``dqdd_dtau`` and ``qdd`` itself.
* ``jacobian_derivative(q)``: ``dJ_dq`` of shape (N, 6, N), ``dJ_dq[i] = dJ/dq_i`` of the tool-point
  Jacobian, so that Jdot = sum_i dJ_dq[i] qd_i (and Jdot qd is ``jacobian_bias``).
* ``fk_derivatives(q)``: ``dT_dq`` (N, 4, 4) and the Hessian ``d2T_dq2`` (N, N, 4, 4) of the tool
  pose, the tangent pass applied twice (forward over forward); the Hessian is symmetric in its two
  joint indices, so only i <= j is computed and the rest mirrored.
"""
from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from math import prod

import sympy as sp

from ..errors import SingularError
from ..ir import Builder, Kernel, Tensor, adjoint, inlined_size, jacobian_by_inlining, optimize, splice, tangent
from ..ir.tangent import INLINE_LIMIT
from ..model import Robot
from ..model.types import joint_symbols
from ..opcount import cheapest
from . import dynamics, star
from .memo import memoized
from .transforms import fk, inputs, param_subs


def differentiate(primals: Iterable[Kernel], wrt: Sequence[str], name: str, doc: str, keep_primal: bool = False,
                  limit: int = INLINE_LIMIT, arrange: Callable[[Kernel], tuple[Tensor, ...]] | None = None,
                  modes: Sequence[str] = ("tangent", "adjoint")) -> Kernel:
    """The cheapest, over the ``primals`` (candidate forms of one quantity), of the tangent-mode
    kernel, the reverse-mode (adjoint) kernel (``modes``: which of the two) and, where the inlined
    outputs have at most ``limit`` nodes, the inlined Jacobian.
    ``arrange(kernel) -> outputs`` reorders or reshapes the outputs before the final passes."""
    candidates = []
    passes = {"tangent": tangent, "adjoint": adjoint}
    for p in primals:
        ways = [passes[m](p, wrt, name, keep_primal, doc, run_optimize=arrange is None) for m in modes]
        if inlined_size(p, limit) <= limit:
            ways.append(jacobian_by_inlining(p, wrt, name, keep_primal, doc))
        for k in ways:
            candidates.append(optimize(k.with_body(k.assignments, arrange(k))) if arrange is not None else k)
    return cheapest(candidates)


def _rnea_primal(robot: Robot, numeric: bool, form: str) -> Kernel:
    """The ``rnea`` kernel of one Newton–Euler form (``dynamics.rnea`` keeps the cheapest of them)."""
    b = Builder()
    n = robot.dof
    tau = dynamics.rnea_torques(b, robot, param_subs(robot, numeric), joint_symbols("qd", n),
                                joint_symbols("qdd", n), form=form)
    return optimize(Kernel("rnea", star.rate_inputs(robot, numeric, "qd", "qdd"), (Tensor("tau", (n,), tuple(tau)),),
                           tuple(b.assignments), meta={"form": form}))


# Above this many joints a candidate that loses by its structure is not derived (each costs as much
# generation time as the kernel kept). Tangent mode over Newton–Euler sweeps the link forces 2N^2 times
# against the adjoint's N(N+1)/2; differentiating the L D L^T factorization of forward dynamics is
# O(N^4) against the solves' O(N^3). Measured (Mu + Ad, symbolic geometry): the adjoint is 17-31 %
# cheaper than the tangent for planar2r, the PUMA 560, the UR5 and the Panda, the solves 20 % (2 joints)
# to 39-48 % (6 and 7 joints) cheaper than the differentiated factorization.
STRUCTURAL_LOSERS_UP_TO = 3


def rnea_derivatives(robot: Robot, numeric: bool = False) -> Kernel:
    """d tau / d q and d tau / d qd of inverse dynamics (Carpentier & Mansard 2018), (N, N) each:
    ``dtau_dq[i, j] = d tau_i / d q_j``; the adjoint pass (and, up to ``STRUCTURAL_LOSERS_UP_TO``
    joints, the tangent pass) over every Newton–Euler form, the cheapest kept (``meta["form"]``,
    ``meta["method"]``)."""
    modes = ("tangent", "adjoint") if robot.dof <= STRUCTURAL_LOSERS_UP_TO else ("adjoint",)
    return differentiate((_rnea_primal(robot, numeric, f) for f in dynamics.FORMS), ["q", "qd"],
                         "rnea_derivatives",
                         "Partial derivatives of inverse dynamics: dtau_dq, dtau_dqd "
                         "(tangent or reverse mode over Newton-Euler).", modes=modes)


def ldlt(b: Builder, M: sp.Matrix, robot: Robot):
    """L D L^T of the symmetric ``M`` (unit lower L, D and 1/D named in ``b``); returns
    ``solve(rhs, first=0)``, which gives x = M^-1 rhs by forward and back substitution, only the
    entries x_i with i >= ``first`` (the rest are not needed for a lower triangle of M^-1)."""
    n = M.shape[0]
    L = sp.eye(n)
    D, inv = [sp.Integer(0)] * n, [sp.Integer(0)] * n
    for j in range(n):
        D[j] = b.let(M[j, j] - sum((L[j, k] ** 2 * D[k] for k in range(j)), sp.Integer(0)))
        if D[j] == 0:
            raise SingularError(f"robot '{robot.name}', joint {j + 1}: the mass matrix is singular for every q; "
                                "forward dynamics and its derivatives are undefined")
        inv[j] = b.let(1 / D[j])
        for i in range(j + 1, n):
            L[i, j] = b.let((M[i, j] - sum((L[i, k] * L[j, k] * D[k] for k in range(j)), sp.Integer(0))) * inv[j])

    def solve(rhs: Sequence[sp.Expr], first: int = 0) -> list[sp.Expr]:
        y = [sp.Integer(0)] * n
        for i in range(n):
            y[i] = b.let(rhs[i] - sum((L[i, k] * y[k] for k in range(i)), sp.Integer(0)))
        x = [sp.Integer(0)] * n
        for i in range(n - 1, first - 1, -1):
            x[i] = b.let(y[i] * inv[i] - sum((L[k, i] * x[k] for k in range(i + 1, n)), sp.Integer(0)))
        return x

    return solve


FD_DOC = ("Partial derivatives of forward dynamics at qdd = FD(q, qd, tau): dqdd_dq = -M^-1 dtau_dq, "
          "dqdd_dqd = -M^-1 dtau_dqd, dqdd_dtau = M^-1 (one L D L^T), and qdd.")


def _fd_outputs(n: int, dq, dqd, minv, qdd) -> tuple[Tensor, ...]:
    return (Tensor("dqdd_dq", (n, n), tuple(dq)), Tensor("dqdd_dqd", (n, n), tuple(dqd)),
            Tensor("dqdd_dtau", (n, n), tuple(minv)), Tensor("qdd", (n,), tuple(qdd)))


def _fd_by_solves(robot: Robot, numeric: bool) -> Kernel:
    """The cheap way: M (composite rigid body), the bias rnea(q, qd, 0), one L D L^T, qdd; then the
    rnea derivatives at that qdd and 3N solves with the same factors (N of them for the lower
    triangle of M^-1 alone)."""
    n = robot.dof
    qd, qdd, tau = joint_symbols("qd", n), joint_symbols("qdd", n), joint_symbols("tau", n)
    mass = memoized(robot, "mass_matrix", dynamics.mass_matrix, numeric)
    rnea = memoized(robot, "rnea", dynamics.rnea, numeric)
    drnea = memoized(robot, "rnea_derivatives", rnea_derivatives, numeric)
    known: dict = {}
    body_m, out_m = splice(mass, {}, "m", known)
    body_b, out_b = splice(rnea, {s: sp.Integer(0) for s in qdd}, "b", known)
    b = Builder(prefix="_f")
    solve = ldlt(b, sp.Matrix(n, n, out_m["M"]), robot)
    acc = solve([t - bias for t, bias in zip(tau, out_b["tau"])])
    body_f = list(b.assignments)
    body_r, out_r = splice(drnea, dict(zip(qdd, acc)), "r", known)
    b.assignments = []
    cols = lambda flat, j: [-flat[i * n + j] for i in range(n)]
    dq = [solve(cols(out_r["dtau_dq"], j)) for j in range(n)]
    dqd = [solve(cols(out_r["dtau_dqd"], j)) for j in range(n)]
    lower = [solve([sp.Integer(int(i == j)) for i in range(n)], first=j) for j in range(n)]
    minv = [lower[min(i, j)][max(i, j)] for i in range(n) for j in range(n)]
    by_rows = lambda columns: [columns[j][i] for i in range(n) for j in range(n)]
    ins = inputs(robot, numeric)
    tensors = ins[:1] + (Tensor("qd", (n,), qd), Tensor("tau", (n,), tau)) + ins[1:]
    return optimize(Kernel("forward_dynamics_derivatives", tensors, _fd_outputs(n, by_rows(dq), by_rows(dqd), minv, acc),
                           tuple(body_m + body_b + body_f + body_r + b.assignments), doc=FD_DOC,
                           meta={"form": drnea.meta.get("form"), "scheme": "solves", "method": drnea.meta["method"]}))


def forward_dynamics_derivatives(robot: Robot, numeric: bool = False) -> Kernel:
    """d qdd / d (q, qd, tau) and qdd (Carpentier & Mansard 2018, Eq. 11): the cheaper of the
    solves with one L D L^T and (up to ``STRUCTURAL_LOSERS_UP_TO`` joints) the tangent of the
    forward-dynamics kernel (its factorization differentiated); outputs ``dqdd_dq``, ``dqdd_dqd``,
    ``dqdd_dtau`` (N, N) and ``qdd`` (N,)."""
    solves = _fd_by_solves(robot, numeric)
    if robot.dof > STRUCTURAL_LOSERS_UP_TO:
        return solves
    fd = memoized(robot, "forward_dynamics", dynamics.forward_dynamics, numeric)

    def arrange(k: Kernel) -> tuple[Tensor, ...]:  # the tangent's order (qdd, dqdd_dq, ...) as the solves'
        t = {o.name: o for o in k.outputs}
        return tuple(t[name] for name in ("dqdd_dq", "dqdd_dqd", "dqdd_dtau", "qdd"))

    through = differentiate([fd], ["q", "qd", "tau"], "forward_dynamics_derivatives", FD_DOC, keep_primal=True,
                            arrange=arrange)
    through = Kernel(through.name, through.inputs, through.outputs, through.assignments, FD_DOC,
                     {**through.meta, "scheme": "factorization differentiated"})
    return cheapest([solves, through])


def _jacobian_primal(robot: Robot, numeric: bool, scheme: str) -> Kernel:
    """The tool-point Jacobian of one column scheme (``star.jacobian`` keeps the cheapest)."""
    c = star.Chain(robot, numeric)
    link, local = c.tool_point()
    cols = star.SCHEMES[scheme](c, link, local)
    entries = [cols[k][r] for r in range(6) for k in range(c.n)]
    return star.optimized_kernel("jacobian", inputs(robot, numeric), [Tensor("J", (6, c.n), tuple(entries))], c.b,
                                 "", scheme=scheme)


def _joint_axis_first(t: Tensor, name: str, axes: int = 1) -> Tensor:
    """``t`` of shape S + (N,) * axes as (N,) * axes + S (the derivative indices first)."""
    lead, tail = t.shape[:len(t.shape) - axes], t.shape[len(t.shape) - axes:]
    size_lead, size_tail = prod(lead), prod(tail)
    entries = [t.entries[s * size_tail + d] for d in range(size_tail) for s in range(size_lead)]
    return Tensor(name, tail + lead, tuple(entries))


def jacobian_derivative(robot: Robot, numeric: bool = False) -> Kernel:
    """dJ/dq of the tool-point Jacobian, (N, 6, N): ``dJ_dq[i] = dJ/dq_i`` (Jdot = sum_i dJ_dq[i] qd_i)."""
    doc = "Derivative of the tool-point Jacobian: dJ_dq[i] = dJ/dq_i, (N, 6, N); Jdot = sum_i dJ_dq[i] qd_i."
    arrange = lambda k: (_joint_axis_first(k.outputs[0], "dJ_dq"),)
    return differentiate((_jacobian_primal(robot, numeric, s) for s in star.SCHEMES), ["q"], "jacobian_derivative",
                         doc, arrange=arrange)


def fk_derivatives(robot: Robot, numeric: bool = False) -> Kernel:
    """dT/dq (N, 4, 4) and the Hessian d2T/dq2 (N, N, 4, 4) of the tool pose, forward over forward
    (Griewank & Walther, Section 3.1, applied twice); ``d2T_dq2[i, j] = d2T / dq_i dq_j``."""
    n = robot.dof
    doc = "Tool pose derivatives: dT_dq[i] = dT/dq_i (N, 4, 4), Hessian d2T_dq2[i, j] (N, N, 4, 4)."
    first = tangent(memoized(robot, "fk", fk, numeric), ["q"], "fk_derivatives", doc=doc)
    second = tangent(first, ["q"], "fk_derivatives", keep_primal=True, doc=doc, run_optimize=False)
    d1, d2 = second.outputs  # (4, 4, N) and (4, 4, N, N): [r, c, i, j]
    hess = _joint_axis_first(d2, "d2T_dq2", axes=2)  # [i, j, r, c]
    per = 16
    mirrored = [hess.entries[(min(i, j) * n + max(i, j)) * per + e] for i in range(n) for j in range(n) for e in range(per)]
    outputs = (_joint_axis_first(d1, "dT_dq"), Tensor("d2T_dq2", hess.shape, tuple(mirrored)))
    return optimize(second.with_body(second.assignments, outputs))

