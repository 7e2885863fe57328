"""The DeNOC kernel of a planar 3-RRR manipulator (Khan, Krovi, Saha & Angeles 2003).

Planar twists t = [ω; v] at a link's mass centre, wrenches w = [n; f]; E = [[0, −1], [1, 0]].
Twist propagation B(r) = [[1, 0ᵀ], [E r, 1]] (Eq. 14: t_i = B_{i,i−1} t_{i−1} + p_i θ̇_i, Eq. 13) and
twist generators p_i = [1; E d_i] (Eq. 15), d_i from joint i to C_i. Each leg is cut at the platform
and carries a third of it (mass, inertia about P, gravity, working wrench) with its reference
point at P, so t_3 = t_P. For leg j the twist generators at P are g_k = B_Pk p_k = [1; E(P − O_k)],
and Eq. 21 reads t_P = g_1 θ̇_1 + g_2 θ̇_2 + g_3 θ̇_3.

Velocities (Eqs. 22–30): Φ_3 = 1 − g_3 g_3ᵀ/δ_3, p̃_2 = Φ_3 g_2, δ_2 = p̃_2ᵀ p̃_2,
Φ_2 = Φ_3 − p̃_2 p̃_2ᵀ/δ_2 annihilate the passive joints: Φ_2 t_P = Φ_2 g_1 θ̇_1, so
K t_P = Σ_j Φ_2ʲ g_1ʲ θ̇_1ʲ with K = Σ_j Φ_2ʲ (Eq. 30); then θ̇_2 = p̃_2ᵀ(t_P − g_1 θ̇_1)/δ_2 (Eq. 25)
and θ̇_3 = g_3ᵀ(t_P − g_1 θ̇_1 − g_2 θ̇_2)/δ_3 (Eq. 22).
Accelerations: Eq. 21 differentiated, ṫ_P = Σ_k g_k θ̈_k + c, c = Σ_k ġ_k θ̇_k,
ġ_k = [0; E(v_P − v_Ok)]; the same projections give K ṫ_P = Σ_j Φ_2ʲ (g_1ʲ θ̈_1ʲ + cʲ) and the
passive accelerations (in place of the expanded Eqs. 36–48, whose extraction is partly lost).
Link twist rates: ṫ_i = B_{i,i−1} ṫ_{i−1} + Ḃ_{i,i−1} t_{i−1} + p_i θ̈_i + ṗ_i θ̇_i.
Inverse dynamics (summary, step 1): ψ_3 = M_3 ṫ_3 − w_3, ψ_i = M_i ṫ_i − w_i + B_{i+1,i}ᵀ ψ_{i+1},
τ̃_i = p_iᵀ ψ_i (the open leg's joint torques, τ̃ = N_dᵀ N_lᵀ (M ṫ − w), Eq. 52; planar: W M t = 0).
Projection (Eqs. 55–58, steps 2–3): τ_a = Jᵀ τ̃ with J = ∂θ̇/∂θ̇_a the loop-closure orthogonal
complement; per leg θ̇_2 = u_2ᵀ(t_P − g_1 θ̇_1), θ̇_3 = u_3ᵀ(t_P − g_1 θ̇_1) with u_2 = p̃_2/δ_2,
u_3 = (g_3 − (g_3ᵀ g_2) u_2)/δ_3, so with ρʲ = τ̃_2 u_2 + τ̃_3 u_3:
τ_a,j = τ̃_1ʲ − ρʲᵀ g_1ʲ + g_1ʲᵀ Φ_2ʲ K⁻ᵀ Σ_i ρⁱ.
"""
from __future__ import annotations

import sympy as sp

from ..ir import Builder, Kernel, Tensor, optimize
from .model import PlanarParallel

X_SYMS = sp.symbols("th1 th2 th3 xP yP phi thd1 thd2 thd3 thdd1 thdd2 thdd3 nW fWx fWy", real=True)
E = sp.Matrix([[0, -1], [1, 0]])


def B(r: sp.Matrix) -> sp.Matrix:
    """Twist propagation from a point to one displaced by r (Eq. 14)."""
    m = sp.eye(3)
    m[1:, 0] = E * r
    return m


def gen(d: sp.Matrix) -> sp.Matrix:
    """Twist generator of a revolute joint, d from the joint axis to the reference point (Eq. 15)."""
    return sp.Matrix([1, *(E * d)])


def inverse_dynamics(p: PlanarParallel) -> Kernel:
    """x = [θ_1..3 (actuated, absolute), x_P, y_P, φ, θ̇_1..3, θ̈_1..3, working wrench n, f_x, f_y at P]
    -> named outputs tau (τ_a), passive_d, passive_dd ((3, 2): [elbow, platform joint] of each leg),
    twist (t_P), twist_rate (ṫ_P), detK (det K) and s_elbow (sin of the three elbow angles)."""
    th, (xP, yP, phi), thd, thdd = X_SYMS[0:3], X_SYMS[3:6], X_SYMS[6:9], X_SYMS[9:12]
    wW = sp.Matrix(X_SYMS[12:15])
    b = Builder()
    let = b.let_matrix
    P = sp.Matrix([xP, yP])
    L1, L2 = p.proximal.length, p.distal.length
    r = p.side / sp.sqrt(3)
    g_acc = sp.Matrix(p.gravity)
    cphi, sphi = b.let(sp.cos(phi)), b.let(sp.sin(phi))
    legs = []
    for j in range(3):
        A = sp.Matrix(p.base[j])
        u1 = sp.Matrix([b.let(sp.cos(th[j])), b.let(sp.sin(th[j]))])
        Ej = let(A + L1 * u1)
        ca, sa = sp.cos(p.attach[j]), sp.sin(p.attach[j])
        V = let(P + r * sp.Matrix([cphi * ca - sphi * sa, sphi * ca + cphi * sa]))
        u2 = let((V - Ej) / L2)
        g1, g2, g3 = (let(gen(P - O)) for O in (A, Ej, V))
        d3 = b.let(g3.dot(g3))
        Phi3 = let(sp.eye(3) - g3 * g3.T / d3)
        pt2 = let(Phi3 * g2)
        d2 = b.let(pt2.dot(pt2))
        Phi2 = let(Phi3 - pt2 * pt2.T / d2)
        legs.append(dict(A=A, u1=u1, E=Ej, V=V, u2=u2, g=(g1, g2, g3), d2=d2, d3=d3, Phi2=Phi2, pt2=pt2,
                         s_elbow=b.let(u1[0] * u2[1] - u1[1] * u2[0])))
    K = let(sum((leg["Phi2"] for leg in legs), sp.zeros(3, 3)))
    detK = b.let(K.det(method="berkowitz"))
    Kinv = let(K.adjugate() / detK)
    tP = let(Kinv * sum((leg["Phi2"] * leg["g"][0] * thd[j] for j, leg in enumerate(legs)), sp.zeros(3, 1)))
    # passive rates, then the bias c = Σ ġ_k θ̇_k of every leg
    for j, leg in enumerate(legs):
        g1, g2, g3 = leg["g"]
        res1 = let(tP - g1 * thd[j])
        qd2 = b.let(leg["pt2"].dot(res1) / leg["d2"])
        qd3 = b.let(g3.dot(res1 - g2 * qd2) / leg["d3"])
        w1, w2 = thd[j], b.let(thd[j] + qd2)
        vE = let(w1 * E * (leg["E"] - leg["A"]))
        vP = sp.Matrix(tP[1:])
        vV = let(vP + tP[0] * E * (leg["V"] - P))
        gdot = lambda v: sp.Matrix([0, *(E * v)])
        c = let(gdot(vP) * thd[j] + gdot(vP - vE) * qd2 + gdot(vP - vV) * qd3)
        leg.update(qd=(qd2, qd3), w=(w1, w2), vE=vE, c=c)
    dtP = let(Kinv * sum((leg["Phi2"] * (leg["g"][0] * thdd[j] + leg["c"]) for j, leg in enumerate(legs)),
                         sp.zeros(3, 1)))
    rho_sum = sp.zeros(3, 1)
    M = lambda I, m: sp.diag(I, m, m)
    for j, leg in enumerate(legs):
        g1, g2, g3 = leg["g"]
        res = let(dtP - g1 * thdd[j] - leg["c"])
        qdd2 = b.let(leg["pt2"].dot(res) / leg["d2"])
        qdd3 = b.let(g3.dot(res - g2 * qdd2) / leg["d3"])
        A, Ej, V, u1, u2 = leg["A"], leg["E"], leg["V"], leg["u1"], leg["u2"]
        w1, w2 = leg["w"]
        a1 = thdd[j]
        C1, C2 = let(A + L1 / 2 * u1), let(Ej + L2 / 2 * u2)
        p1, p2, p3 = gen(C1 - A), gen(C2 - Ej), gen(P - V)
        B21, B32 = B(C2 - C1), B(P - C2)
        t1 = let(p1 * w1)
        t2 = let(B21 * t1 + p2 * leg["qd"][0])
        # ṫ_i = B ṫ_{i-1} + Ḃ t_{i-1} + p θ̈ + ṗ θ̇ with Ḃ(r) from ṙ and ṗ = [0; E ḋ], ḋ = ω E d
        dt1 = let(p1 * a1 + sp.Matrix([0, *(E * (w1 * E * (C1 - A)))]) * w1)
        B21dot = sp.zeros(3, 3)
        B21dot[1:, 0] = E * (sp.Matrix(t2[1:]) - sp.Matrix(t1[1:]))
        dt2 = let(B21 * dt1 + B21dot * t1 + p2 * qdd2 + sp.Matrix([0, *(E * (w2 * E * (C2 - Ej)))]) * leg["qd"][0])
        # step 1: the open leg's joint torques by the backward recursion
        m1, m2 = p.proximal.mass, p.distal.mass
        mp3, Ip3 = p.platform_mass / 3, p.platform_inertia / 3
        w3 = sp.Matrix([0, *(mp3 * g_acc)]) + wW / 3
        psi3 = let(M(Ip3, mp3) * dtP - w3)
        psi2 = let(M(p.distal.inertia, m2) * dt2 - sp.Matrix([0, *(m2 * g_acc)]) + B32.T * psi3)
        psi1 = let(M(p.proximal.inertia, m1) * dt1 - sp.Matrix([0, *(m1 * g_acc)]) + B21.T * psi2)
        tau = [b.let(pk.dot(psi)) for pk, psi in ((p1, psi1), (p2, psi2), (p3, psi3))]
        # steps 2-3: projection through the loop-closure orthogonal complement
        u2v = let(leg["pt2"] / leg["d2"])
        u3v = let((g3 - g3.dot(g2) * u2v) / leg["d3"])
        rho = let(tau[1] * u2v + tau[2] * u3v)
        rho_sum += rho
        leg.update(qdd=(qdd2, qdd3), tau=tau, rho=rho)
    rho_sum = let(rho_sum)
    lam = let(Kinv.T * rho_sum)
    tau_a = [b.let(leg["tau"][0] - leg["rho"].dot(leg["g"][0]) + (leg["Phi2"] * leg["g"][0]).dot(lam)) for leg in legs]
    outputs = (Tensor("tau", (3,), tau_a),
               Tensor("passive_d", (3, 2), [q for leg in legs for q in leg["qd"]]),
               Tensor("passive_dd", (3, 2), [q for leg in legs for q in leg["qdd"]]),
               Tensor("twist", (3,), list(tP)), Tensor("twist_rate", (3,), list(dtP)),
               Tensor("detK", (1,), [detK]), Tensor("s_elbow", (3,), [leg["s_elbow"] for leg in legs]))
    return optimize(Kernel("inverse_dynamics", (Tensor("x", (15,), X_SYMS),), outputs, tuple(b.assignments),
                           doc="DeNOC inverse dynamics of the planar 3-RRR (Khan et al. 2003): tau_a, the passive "
                               "rates and accelerations [elbow, platform joint] per leg, t_P, dt_P, det K and the "
                               "sines of the elbow angles of x = [theta_a, x_P, y_P, phi, thetad_a, thetadd_a, "
                               "working wrench at P]."))


LEG_SYMS = sp.symbols("q1 q2 q3 qd1 qd2 qd3 alpha", real=True)


def leg_dynamics(p: PlanarParallel) -> Kernel:
    """One open leg with its third of the platform: the DeNOC generalized inertia
    I = N_dᵀ N_lᵀ M N_l N_d and Coriolis matrix C = N_dᵀ N_lᵀ M (Ṅ_l N_d + N_l Ṅ_d) (Eq. 54; planar,
    so W M = 0). Column k of N_l N_d holds, for every link i ≥ k, B_ik p_k = [1; E(C_i − O_k)], the
    twist of link i at its mass centre for a unit rate of joint k; its rate is [0; E(v_Ci − v_Ok)].
    x = [θ_1 (absolute), θ_2, θ_3 (relative), θ̇_1..3, α (the leg's platform-vertex angle)] -> I (3, 3), C (3, 3)."""
    q, qd, alpha = LEG_SYMS[0:3], LEG_SYMS[3:6], LEG_SYMS[6]
    b = Builder()
    let = b.let_matrix
    L1, L2 = p.proximal.length, p.distal.length
    r = p.side / sp.sqrt(3)
    a1, a2 = q[0], q[0] + q[1]
    phi = q[0] + q[1] + q[2]     # φ = θ_1 + θ_2 + θ_3 with the relative angles of kinegen.planar
    u1 = sp.Matrix([b.let(sp.cos(a1)), b.let(sp.sin(a1))])
    u2 = sp.Matrix([b.let(sp.cos(a2)), b.let(sp.sin(a2))])
    u3 = sp.Matrix([b.let(sp.cos(phi + alpha)), b.let(sp.sin(phi + alpha))])
    O = [sp.zeros(2, 1), let(L1 * u1), None]
    O[2] = let(O[1] + L2 * u2)
    C = [let(L1 / 2 * u1), let(O[1] + L2 / 2 * u2), let(O[2] - r * u3)]
    N = sp.zeros(9, 3)
    for k in range(3):
        for i in range(k, 3):
            N[3 * i:3 * i + 3, k] = let(gen(C[i] - O[k]))
    t = let(N * sp.Matrix(qd))
    v_link = [sp.Matrix(t[3 * i + 1:3 * i + 3]) for i in range(3)]
    w_link = [t[3 * i] for i in range(3)]
    v_joint = [sp.zeros(2, 1)] + [let(v_link[k - 1] + w_link[k - 1] * E * (O[k] - C[k - 1])) for k in (1, 2)]
    Ndot = sp.zeros(9, 3)
    for k in range(3):
        for i in range(k, 3):
            Ndot[3 * i + 1:3 * i + 3, k] = let(E * (v_link[i] - v_joint[k]))
    M = sp.diag(p.proximal.inertia, p.proximal.mass, p.proximal.mass, p.distal.inertia, p.distal.mass,
                p.distal.mass, p.platform_inertia / 3, p.platform_mass / 3, p.platform_mass / 3)
    MN = let(M * N)
    I = N.T * MN
    Cm = MN.T * Ndot
    outputs = (Tensor("I", (3, 3), [b.let(e) for e in I]), Tensor("C", (3, 3), [b.let(e) for e in Cm]))
    return optimize(Kernel("leg_dynamics", (Tensor("x", (7,), LEG_SYMS),), outputs, tuple(b.assignments),
                           doc="One open leg with a third of the platform: generalized inertia I = Nd^T Nl^T M Nl Nd "
                               "and Coriolis matrix C (Khan et al. Eq. 54) of x = [theta1..3, thetad1..3, alpha]."))
