"""Lagrangian dynamics, a third derivation beside Newton–Euler and the composite rigid body
(Handbook ch. 5 Sec. 5.3, whose equations the seed extraction lost; Murray, Li & Sastry 1994
Sec. 4.3):

* ``mass_matrix_lagrange``: M(q) = Σᵢ Jᵢᵀ 𝕄ᵢ Jᵢ (MLS Sec. 4.3), Jᵢ the body Jacobian of a frame at link
  i's centre of mass aligned with the link frame, 𝕄ᵢ = diag(mᵢ I₃, 𝓘ᵢ) its generalized inertia. The
  columns k ≤ i of Jᵢ are Ad(gᵢ⁻¹) of the current joint twists (:mod:`kinegen.derive.screws`):
  linear part Rᵢᵀ (ωₖ × cᵢ + tₖ) (Rᵢ drops out of mᵢ JᵥᵀJᵥ, which is computed unrotated), angular Rᵢᵀ ωₖ;
* ``coriolis_matrix``: C(q, q̇)ᵢⱼ = Σₖ Γᵢⱼₖ q̇ₖ with the Christoffel symbols
  Γᵢⱼₖ = ½ (∂Mᵢⱼ/∂qₖ + ∂Mᵢₖ/∂qⱼ − ∂Mⱼₖ/∂qᵢ) (MLS Sec. 4.3), i.e.
  C = ½ (Ṁ + K − Kᵀ) with Ṁᵢⱼ = Σₖ ∂Mᵢⱼ/∂qₖ q̇ₖ and Kᵢⱼ = Σₖ ∂Mᵢₖ/∂qⱼ q̇ₖ, so that C q̇ is the
  ``coriolis`` vector and Ṁ − 2C = Kᵀ − K is skew-symmetric (MLS Sec. 4.3). ∂M/∂q comes from the
  tangent or the adjoint pass (:mod:`kinegen.ir.tangent`) over the straight-line program of M — the
  composite-rigid-body kernel ``mass_matrix`` or the Lagrangian one, whichever counts cheaper;
* ``potential_energy`` V(q) = −Σᵢ mᵢ gᵀ cᵢ(q) and ``gravity_lagrange`` N(q) = ∂V/∂q (MLS Sec. 4.3),
  the gradient by the tangent or adjoint pass.

``gravity`` (a default quantity) keeps the cheaper of the Newton–Euler forms and ∂V/∂q; the other
kernels here are optional: ``mass_matrix`` keeps the composite rigid body, which counts 4-5 times
cheaper than Σ JᵢᵀMᵢJᵢ on the built-in arms (``kinegen ops ROBOT --all`` shows both).
"""
from __future__ import annotations

import sympy as sp

from ..ir import Builder, Kernel, Tensor, adjoint_body, optimize, tangent_body
from ..model import Robot
from ..model.types import joint_symbols
from ..opcount import cheapest
from . import dynamics
from .memo import memoized
from .star import Chain, rate_inputs
from .transforms import inputs


def mass_matrix_lagrange(robot: Robot, numeric: bool = False) -> Kernel:
    """M(q) = Σᵢ Jᵢᵀ 𝕄ᵢ Jᵢ over the links' centre-of-mass body Jacobians (MLS Sec. 4.3)."""
    c = Chain(robot, numeric)
    n = robot.dof
    M = sp.zeros(n, n)
    for i in range(1, n + 1):
        joint = robot.joints[i - 1]
        mass = c.local([joint.inertia.mass])[0]
        inertia = joint.inertia.matrix().xreplace(c.subs) if c.subs else joint.inertia.matrix()
        if mass == 0 and inertia == sp.zeros(3, 3):
            continue
        R = c.T[i][:3, :3]
        com = c.global_point(i, c.com(i))
        lin, ang = [], []
        for k in range(1, i + 1):
            w, t = c.star(k)
            lin.append(c.let(w.cross(com) + t))
            ang.append(c.let(R.T * w))
        for a in range(i):
            Ib = c.let(inertia * ang[a])
            for b_ in range(a + 1):
                term = mass * lin[a].dot(lin[b_]) + ang[b_].dot(Ib)
                M[a, b_] = c.b.let(M[a, b_] + term)
    for a in range(n):
        for b_ in range(a):
            M[b_, a] = M[a, b_]
    return optimize(Kernel("mass_matrix_lagrange", inputs(robot, numeric), (Tensor("M", (n, n), tuple(M)),),
                           tuple(c.b.assignments), doc="Joint-space inertia M(q) = sum J_i^T M_i J_i (Lagrange, "
                           "body Jacobians of the link centres of mass; Murray-Li-Sastry Sec. 4.3).",
                           meta={"form": "lagrange"}))


def _derivatives(primal: Kernel, mode: str):
    return (tangent_body if mode == "tangent" else adjoint_body)(primal, ["q"])


def _christoffel_kernel(robot: Robot, numeric: bool, primal: Kernel, mode: str) -> Kernel:
    """C = ½ (Ṁ + K − Kᵀ) from ∂M/∂q of ``primal`` (its output M, (N, N) row-major)."""
    n = robot.dof
    qd = joint_symbols("qd", n)
    body, derivs = _derivatives(primal, mode)
    dM = derivs[0]  # dM[i * n + j][k] = dM_ij / dq_k (absent: exact 0)
    b = Builder("_c")
    d = lambda i, j, k: dM[i * n + j].get(k, sp.Integer(0))
    Mdot = [[b.let(sp.Add(*(d(i, j, k) * qd[k] for k in range(n)))) if j <= i else None for j in range(n)]
            for i in range(n)]
    K = [[b.let(sp.Add(*(d(i, k, j) * qd[k] for k in range(n)))) for j in range(n)] for i in range(n)]
    C = sp.zeros(n, n)
    half = sp.Rational(1, 2)
    for i in range(n):
        for j in range(n):
            sym = Mdot[i][j] if j <= i else Mdot[j][i]
            C[i, j] = b.let(half * (sym + K[i][j] - K[j][i]))
    ins = rate_inputs(robot, numeric, "qd")
    k = Kernel("coriolis_matrix", ins, (Tensor("C", (n, n), tuple(C)),), tuple(body) + tuple(b.assignments),
               doc="Coriolis matrix C(q, qd) from the Christoffel symbols of M(q): C qd = coriolis, "
                   "Mdot - 2C skew-symmetric (Murray-Li-Sastry Sec. 4.3).",
               meta={"form": primal.meta.get("form") or ("grouped" if primal.meta.get("grouped") else "crba"),
                     "method": mode})
    return optimize(k)


def coriolis_matrix(robot: Robot, numeric: bool = False) -> Kernel:
    """C(q, q̇) by Christoffel symbols: the tangent or the adjoint pass over the ``mass_matrix`` kernel
    (composite rigid body), the cheaper kept. (The Lagrangian M as the primal gave a C 1.5-3 times
    larger on the PUMA 560, UR5 and Panda, and doubled the derivation time, so it is not tried.)"""
    primal = memoized(robot, "mass_matrix", dynamics.mass_matrix, numeric)
    return cheapest(_christoffel_kernel(robot, numeric, primal, mode) for mode in ("tangent", "adjoint"))


def potential_energy(robot: Robot, numeric: bool = False) -> Kernel:
    """V(q) = −Σᵢ mᵢ gᵀ cᵢ(q), gravity and centres of mass in the base frame."""
    c = Chain(robot, numeric)
    g = c.local(robot.gravity)  # world frame, like the chain's frames (which include the base)
    V = sp.Integer(0)
    for i, joint in enumerate(robot.joints, start=1):
        mass = c.local([joint.inertia.mass])[0]
        if mass != 0:
            V = c.b.let(V - mass * g.dot(c.global_point(i, c.com(i))))
    return optimize(Kernel("potential_energy", inputs(robot, numeric), (Tensor("V", (1,), (V,)),),
                           tuple(c.b.assignments), doc="Potential energy V(q) = -sum m_i g^T c_i(q)."))


def _potential_gradient(robot: Robot, numeric: bool, name: str, doc: str) -> Kernel:
    """N(q) = ∂V/∂q (MLS Sec. 4.3) by the tangent or the adjoint pass over V, the cheaper kept."""
    V = memoized(robot, "potential_energy", potential_energy, numeric)
    out = []
    for mode in ("tangent", "adjoint"):
        body, derivs = _derivatives(V, mode)
        grad = tuple(derivs[0][0].get(k, sp.Integer(0)) for k in range(robot.dof))
        out.append(optimize(Kernel(name, V.inputs, (Tensor("g", (robot.dof,), grad),), tuple(body), doc=doc,
                                   meta={"form": "potential", "method": mode})))
    return cheapest(out)


def gravity_lagrange(robot: Robot, numeric: bool = False) -> Kernel:
    """Gravity torques as the gradient of the potential energy, always (the third derivation)."""
    return _potential_gradient(robot, numeric, "gravity_lagrange", "Gravity torques g(q) = dV/dq, the gradient of "
                               "the potential energy (Murray-Li-Sastry Sec. 4.3).")


def gravity(robot: Robot, numeric: bool = False) -> Kernel:
    """The ``gravity`` kernel: the cheapest of the Newton–Euler forms (``dynamics.gravity``) and the
    potential's gradient ∂V/∂q (reverse mode over V = −Σ mᵢ gᵀ cᵢ reads every centre of mass once,
    which beats the outward-inward recursion with zero velocities on most arms)."""
    return cheapest([dynamics.gravity(robot, numeric),
                     _potential_gradient(robot, numeric, "gravity", "Gravity torques g(q) = dV/dq, the gradient "
                                         "of the potential energy V = -sum m_i g^T c_i (Murray-Li-Sastry Sec. 4.3).")])
