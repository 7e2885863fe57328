"""DeNOC inverse dynamics of a serial chain (Saha; Khan, Krovi, Saha & Angeles 2003, Eqs. 1–16, 49–54).

Everything in the base frame, twists t_i = [ω_i; v_Ci] and wrenches [n; f] at the mass centres:
twist propagation B_{i,i−1} = [[1, 0], [−[r]×, 1]] with r = C_i − C_{i−1} (Eq. 8), twist generators
p_i = [e_i; e_i × d_i] (revolute, Eq. 9) or [0; e_i] (prismatic, Eq. 10), d_i = C_i − O_i, so
t = N_l N_d θ̇ (Eq. 51) unrolled as t_i = B_{i,i−1} t_{i−1} + p_i θ̇_i (Eq. 13), and
ṫ_i = B ṫ_{i−1} + Ḃ t_{i−1} + p_i θ̈_i + ṗ_i θ̇_i. Then τ = N_dᵀ N_lᵀ (M ṫ + W M t − w_g) (Eq. 52)
by the backward recursion ψ_i = M_i ṫ_i + W_i M_i t_i − w_g,i + B_{i+1,i}ᵀ ψ_{i+1}, τ_i = p_iᵀ ψ_i.
It equals the Newton–Euler ``rnea`` kernel (a cross-check of both) at a higher count: the
base-frame inertias R I Rᵀ cost what the link-frame recursion avoids.
"""
from __future__ import annotations

import sympy as sp

from ..ir import Builder, Kernel, Tensor, optimize
from ..model import Robot
from ..model.types import joint_symbols
from .dynamics import _ins, gravity_in_base, link_inertias
from .transforms import param_subs

Vec = sp.Matrix


def denoc(robot: Robot, numeric: bool = False) -> Kernel:
    n = robot.dof
    qd, qdd = joint_symbols("qd", n), joint_symbols("qdd", n)
    subs = param_subs(robot, numeric)
    b = Builder()
    let = b.let_matrix
    g = gravity_in_base(robot, subs)
    T = sp.eye(4)
    zero3 = sp.zeros(3, 1)
    C_prev, w_prev, v_prev = zero3, zero3, zero3
    dw_prev, dv_prev = zero3, zero3
    links = []
    for k, (A, jtype, m, h, i_o) in enumerate(link_inertias(robot, subs)):
        T = let(T * A)
        R, O = T[:3, :3], T[:3, 3]
        e = R[:, 2]
        if m != 0:
            c = h / m
            C = let(R * c + O)
            i_c = (i_o - m * (c.dot(c) * sp.eye(3) - c * c.T)).applyfunc(sp.expand)
        else:
            C, i_c = O, i_o
        I_w = let(R * i_c * R.T)
        d = let(C - O)
        r = let(C - C_prev)
        # t_i = B_{i,i-1} t_{i-1} + p_i qd_i: ω_i = ω_{i-1} + e qd, v_i = v_{i-1} + ω_{i-1} × r + (e × d) qd
        pw, pv = (e, let(e.cross(d))) if jtype == "R" else (zero3, e)
        w = let(w_prev + pw * qd[k])
        v = let(v_prev + w_prev.cross(r) + pv * qd[k])
        # ṫ_i = B ṫ_{i-1} + Ḃ t_{i-1} + p_i qdd_i + ṗ_i qd_i, Ḃ from ṙ = v_i - v_{i-1}, ė = ω_{i-1} × e, ḋ = ω_i × d
        rdot = v - v_prev
        edot = w_prev.cross(e)
        if jtype == "R":
            pdw, pdv = edot, edot.cross(d) + e.cross(w.cross(d))
        else:
            pdw, pdv = zero3, edot
        dw = let(dw_prev + pw * qdd[k] + pdw * qd[k])
        dv = let(dv_prev + dw_prev.cross(r) + w_prev.cross(rdot) + pv * qdd[k] + pdv * qd[k])
        links.append(dict(m=m, I=I_w, C=C, w=w, dw=dw, dv=dv, pw=pw, pv=pv))
        C_prev, w_prev, v_prev, dw_prev, dv_prev = C, w, v, dw, dv
    tau = [sp.Integer(0)] * n
    n_next, f_next, C_next = zero3, zero3, None
    for k in range(n - 1, -1, -1):
        L = links[k]
        f = let(L["m"] * (L["dv"] - g) + f_next)
        moment = L["I"] * L["dw"] + L["w"].cross(L["I"] * L["w"])
        carry = (C_next - L["C"]).cross(f_next) if C_next is not None else zero3
        nm = let(moment + n_next + carry)
        tau[k] = b.let(L["pw"].dot(nm) + L["pv"].dot(f))
        n_next, f_next, C_next = nm, f, L["C"]
    return optimize(Kernel("denoc", _ins(robot, numeric, "qd", "qdd"), (Tensor("tau", (n,), tuple(tau)),),
                           tuple(b.assignments),
                           doc="Inverse dynamics by the DeNOC, tau = N_d^T N_l^T (M dt + W M t - w_g), base frame "
                               "(Saha; Khan et al. 2003 Eq. 52); equals rnea."))
