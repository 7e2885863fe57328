"""Closed-form inverse kinematics of 6R arms with a spherical wrist, derived from the joint table.

PUMA report Section 1.5 (eqs. 1.1-1.10), done generically. Each joint matrix is written with the
cosine and sine of its joint angle as unknowns C_k, S_k (θ_k = q_k + offset_k); the structure the
solution needs is then found and checked symbolically, never typed in:

* wrist centre c: the point with fixed coordinates in frame 3 (c₃) and frame 6 (c₆), the origin
  of frame 4 or 5 when axes 4, 5, 6 meet there. From the target, c = base⁻¹ T tool⁻¹ c₆.
* shoulder (eq. 1.1): one coordinate of A₂A₃c₃ (along axis 2) does not depend on θ₂, θ₃, so the
  same coordinate of A₁⁻¹c, linear in C₁, S₁, is known: a C₁ + b S₁ = d, two roots.
* elbow (eq. 1.2): the squared distance of c from a point of axis 2 does not depend on θ₂: a
  second equation a C₃ + b S₃ = d, two roots.
* θ₂ (eqs. 1.3, 1.4): A₂(θ₂) w = v with w = A₃c₃ known is P₀ + C₂P₁ + S₂P₂ = v, where P₁ ⟂ P₂ and
  |P₁| = |P₂|: C₂ ∝ P₁·(v − P₀), S₂ ∝ P₂·(v − P₀).
* wrist (eqs. 1.5-1.10): R₃₆ = R₀₃ᵀR₀₆ = R₄R₅R₆ has one entry κC₅, and the rest of its column
  is S₅ times an orthogonal map of (C₄, S₄): θ₄ and θ₅, two roots (flip, no flip).
* θ₆ from the rotation that remains once θ₄ is known (eq. 1.10 in the textbook order): R₃₆ is
  an Euler-angle product P Rz(θ₄) R(±θ₅) Rz(θ₆) P', so two fixed projections of its nine entries
  are (1 + σC₅)(cos φ, sin φ) with φ = θ₄ + ε_σ θ₆ and σ = sign C₅, exactly for every θ₅ on that
  side of the wrist lock (checked symbolically, :func:`phi_projection`); then
  θ₆ = ε_σ (φ − θ₄), evaluated as the atan2 of the pair (S₅C₄, S₅S₄) rotated by φ. θ₄ + ε_σ θ₆ is
  φ to rounding however small S₅ is: the error of θ₄ (about ε/|S₅|) is cancelled by θ₆ instead of
  adding an independent one, so the pose is met to rounding down to the lock (issue #23).

a C + b S = d is solved without trigonometric calls: with r² = a² + b² and ρ = √(r² − d²),
C = (a d ∓ b ρ)/r², S = (b d ± a ρ)/r². The joint angles are atan2 of rotated (S, C) pairs, so every
angle lies in (−π, π]. One output row per branch:
``[q1 … q6, shoulder margin, elbow margin, S5, φ]``; a margin (1 − d²/r²) below zero means out of
reach (ρ is clamped at 0 there); φ is θ₄ + ε_σ θ₆, the only wrist combination defined at a wrist
lock (S5 = 0), for the caller's split (report Section 1.5, wrist lock). Only the unflipped wrist
costs atan2 calls: the flipped one is θ₄ + π, −θ₅, θ₆ + π (same C₅, so the same φ).
"""
from __future__ import annotations

from dataclasses import dataclass
import sympy as sp

from ..errors import ModelError
from ..ir import Builder, Kernel, Tensor, optimize
from ..model import Robot
from .transforms import constant_frames, param_subs, revolute_matrix

BRANCHES = tuple((shoulder, elbow, wrist) for shoulder in (1, -1) for elbow in (1, -1) for wrist in (1, -1))
COLUMNS = ("q1", "q2", "q3", "q4", "q5", "q6", "shoulder_margin", "elbow_margin", "s5", "phi")

def cs(k: int) -> tuple[sp.Symbol, sp.Symbol]:
    return sp.Symbol(f"_C{k}", real=True), sp.Symbol(f"_S{k}", real=True)


def cs_joint(robot: Robot, k: int, subs: dict | None = None) -> sp.Matrix:
    """A_k with cos θ_k, sin θ_k as the symbols C_k, S_k (θ_k = q_k + offset_k)."""
    return revolute_matrix(robot, k, *cs(k), subs)


def reduce(e: sp.Expr, ks) -> sp.Expr:
    """Expand and replace S_k² by 1 − C_k² (the only relation between the unknowns)."""
    e = sp.expand(e)
    for k in ks:
        c, s = cs(k)
        e = sp.expand(e.subs(s ** 2, 1 - c ** 2))
    return e


def _free_of(e, ks) -> bool:
    return not any(e.has(*cs(k)) for k in ks)


def _inverse(m: sp.Matrix) -> sp.Matrix:
    """Inverse of a homogeneous transform (rotation part orthonormal)."""
    r, t = m[:3, :3], m[:3, 3]
    out = sp.eye(4)
    out[:3, :3] = r.T
    out[:3, 3] = -(r.T * t)
    return out


def _fail(robot: Robot, what: str) -> ModelError:
    return ModelError(f"no closed-form inverse kinematics: {what}", source=robot.name, field="joints",
                      expected="six revolute joints, axes 2 and 3 parallel, axes 4, 5, 6 meeting in a point")


@dataclass(frozen=True)
class Structure:
    """What the derivation found in the joint table (all exact SymPy values)."""
    wrist_in_3: sp.Matrix
    wrist_in_6: sp.Matrix
    shoulder_row: int
    axis2_point: sp.Matrix
    c5_entry: tuple[int, int]
    kappa: int
    epsilon: dict  # C5 sign -> ε with φ = θ4 + ε θ6 at S5 = 0
    wrist_frame: int  # the wrist centre is the origin of frame 4 or 5


_STRUCTURES: dict[tuple, Structure] = {}


def structure(robot: Robot, numeric: bool = False) -> Structure:
    """The solution's structure, memoized by the model fingerprint; ModelError when there is none."""
    key = (robot.model_fingerprint, numeric)
    if key not in _STRUCTURES:
        _STRUCTURES[key] = _structure(robot, numeric)
    return _STRUCTURES[key]


def _structure(robot: Robot, numeric: bool) -> Structure:
    if robot.dof != 6 or any(j.type != "R" for j in robot.joints):
        raise _fail(robot, "not a six-revolute-joint arm")
    subs = param_subs(robot, numeric)
    A = {k: cs_joint(robot, k, subs) for k in range(1, 7)}
    # wrist centre: origin of frame 4 or 5, fixed in frame 3 and in frame 6
    found = None
    for last in (4, 5):
        head = A[4] if last == 4 else A[4] * A[5]
        tail = A[5] * A[6] if last == 4 else A[6]
        c3 = head[:3, 3].applyfunc(lambda e: reduce(e, (4, 5)))
        c6 = _inverse(tail)[:3, 3].applyfunc(lambda e: reduce(e, (5, 6)))
        if _free_of(c3, (4, 5, 6)) and _free_of(c6, (4, 5, 6)):
            found = (c3, c6, last)
            break
    if found is None:
        raise _fail(robot, "axes 4, 5, 6 do not meet in a point")
    c3, c6, wrist_frame = found
    # shoulder: a coordinate of A2 A3 c3 free of θ2, θ3
    w = (A[2] * A[3] * c3.col_join(sp.Matrix([1])))[:3, 0].applyfunc(lambda e: reduce(e, (2, 3)))
    rows = [i for i in range(3) if _free_of(w[i], (2, 3))]
    inv1 = _inverse(A[1])
    rows = [i for i in rows if inv1[i, :3].has(*cs(1))]
    if not rows:
        raise _fail(robot, "axes 2 and 3 are not parallel (no shoulder equation)")
    # elbow: a point of axis 2 whose distance to the wrist centre is free of θ2
    axis2 = None
    for o in (A[2][:3, 3], sp.zeros(3, 1)):
        if not _free_of(o, (2,)):
            continue
        dist = reduce(sum(((w[i] - o[i]) ** 2 for i in range(3)), sp.Integer(0)), (2, 3))
        if _free_of(dist, (2,)) and dist.has(*cs(3)):
            axis2 = o
            break
    if axis2 is None:
        raise _fail(robot, "no elbow equation (the wrist centre's distance to axis 2 depends on θ2)")
    # wrist: an entry κ C5 of R4 R5 R6
    r36 = (A[4] * A[5] * A[6])[:3, :3].applyfunc(lambda e: reduce(e, (4, 5, 6)))
    c5, s5 = cs(5)
    entry = next(((i, j) for i in range(3) for j in range(3) if r36[i, j] in (c5, -c5)), None)
    if entry is None:
        raise _fail(robot, "no entry ±cos θ5 in R36")
    kappa = 1 if r36[entry] == c5 else -1
    eps = {}
    for sign in (1, -1):
        m = r36.xreplace({c5: sign, s5: 0})
        a, b = 0.7, 0.4  # θ4, θ6: the matrix depends on θ4 + ε θ6 only
        val = lambda t4, t6: m.xreplace({cs(4)[0]: sp.cos(t4), cs(4)[1]: sp.sin(t4),
                                         cs(6)[0]: sp.cos(t6), cs(6)[1]: sp.sin(t6)}).evalf()
        here = val(a, b)
        eps[sign] = next(e for e in (1, -1) if (here - val(a + e * b, 0)).norm() < 1e-12)
    return Structure(c3, c6, rows[0], axis2, entry, kappa, eps, wrist_frame)


def supported(robot: Robot) -> bool:
    try:
        structure(robot)
    except ModelError:
        return False
    return True


def _linear_cs(e: sp.Expr, k: int) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """(a, b, rest) with e = a C_k + b S_k + rest."""
    c, s = cs(k)
    e = sp.expand(e)
    a, b = e.coeff(c), e.coeff(s)
    rest = sp.expand(e - a * c - b * s)
    if rest.has(c, s) or a.has(c, s) or b.has(c, s):
        raise ValueError(f"not linear in cos/sin of θ{k}: {e}")
    return a, b, rest


def _solve_cs(b: Builder, a, bb, d, sign: int):
    """Root ``sign`` of a C + b S = d: (C, S, margin 1 − d²/r²) without trig calls."""
    r2 = b.let(a * a + bb * bb)
    inv = b.let(1 / r2)
    margin = b.let(1 - d * d * inv)
    rho = b.let(sp.sqrt(sp.Max(r2 - d * d, 0)))
    return (b.let((a * d - sign * bb * rho) * inv), b.let((bb * d + sign * a * rho) * inv), margin)


class copysign(sp.Function):
    """C99 copysign(x, y): |x| with the sign of y (prints as one call; x − copysign(π, x) wraps x + π)."""
    nargs = 2


def _angle(robot: Robot, k: int, c, s) -> sp.Expr:
    """q_k = atan2(S, C) − offset_k, as atan2 of the pair rotated by −offset (in (−π, π])."""
    off = robot.joints[k - 1].offset
    co, so = sp.cos(off), sp.sin(off)
    return sp.atan2(s * co - c * so, c * co + s * so)


def _pq_split(m: sp.Matrix, k: int) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """m = P0 + C_k P1 + S_k P2 entry by entry."""
    parts = [m.applyfunc(lambda e, i=i: _linear_cs(e, k)[i]) for i in range(3)]
    return parts[2], parts[0], parts[1]


@dataclass(frozen=True)
class PhiProjection:
    """φ = θ4 + ε_σ θ6 from R36 (σ = sign C5): cos-part Σ (c0_i + σ c1_i) r_i, sin-part likewise.

    ``eps0 + σ eps1`` is ε_σ. The projections are the coefficients of C4 and S4 in R36 at the lock
    of each sign (S5 = 0, C5 = σ, θ6 = 0), split into their mean and half difference so that one
    copysign selects the side.
    """
    c0: tuple[sp.Expr, ...]
    c1: tuple[sp.Expr, ...]
    s0: tuple[sp.Expr, ...]
    s1: tuple[sp.Expr, ...]
    eps0: sp.Expr
    eps1: sp.Expr


def phi_projection(robot: Robot, st: Structure, r36: sp.Matrix) -> PhiProjection:
    """The projections of R36 onto the wrist angle φ, checked exactly for every θ5.

    For R36 = P Rz(θ4) R(±θ5) Rz(θ6) P' (P, P' constant and orthogonal) the C4 and S4 coefficients
    L_c, L_s of R36 at the lock C5 = σ give ⟨L_c, R36⟩ = λ(1 + σC5) cos φ and ⟨L_s, R36⟩ =
    λ(1 + σC5) sin φ, φ = θ4 + ε_σ θ6 (for ZYZ angles: r11 + r22 = (1 + cos β) cos(α + γ)); the
    identity is verified here with C_k, S_k as unknowns (S_k² = 1 − C_k²), else ModelError.
    """
    c4, s4 = cs(4)
    c5, s5 = cs(5)
    c6, s6 = cs(6)
    maps = {}
    for sign in (1, -1):
        _, lc, ls = _pq_split(r36.xreplace({c5: sign, s5: 0, c6: 1, s6: 0}), 4)
        eps = st.epsilon[sign]
        scale = sum((x * x for x in lc), sp.Integer(0)) / 2
        cph = sum((lc[i] * r36[i] for i in range(9)), sp.Integer(0))
        sph = sum((ls[i] * r36[i] for i in range(9)), sp.Integer(0))
        want_c = scale * (1 + sign * c5) * (c4 * c6 - eps * s4 * s6)
        want_s = scale * (1 + sign * c5) * (s4 * c6 + eps * c4 * s6)
        if scale == 0 or reduce(cph - want_c, (4, 5, 6)) != 0 or reduce(sph - want_s, (4, 5, 6)) != 0:
            raise _fail(robot, "R36 is not of the Euler-angle form (no exact projection onto θ4 ± θ6)")
        maps[sign] = (list(lc), list(ls))
    (cp, sp_), (cm, sm) = maps[1], maps[-1]
    mean = lambda u, v: tuple((x + y) / 2 for x, y in zip(u, v))
    half_diff = lambda u, v: tuple((x - y) / 2 for x, y in zip(u, v))
    e_plus, e_minus = st.epsilon[1], st.epsilon[-1]
    return PhiProjection(mean(cp, cm), half_diff(cp, cm), mean(sp_, sm), half_diff(sp_, sm),
                         sp.Rational(e_plus + e_minus, 2), sp.Rational(e_plus - e_minus, 2))


def _wrist(b: Builder, robot: Robot, proj: PhiProjection, r36n: sp.Matrix, f4: sp.Matrix,
           c5v: sp.Expr) -> tuple[sp.Expr, sp.Expr, sp.Expr, sp.Expr, sp.Expr]:
    """(q4, q5, q6, |S5|, φ) of the unflipped wrist from the numeric R36 (eqs. 1.5-1.10).

    f4 = S5 (C4, S4) (S5 ≥ 0) gives θ4 and |S5|; φ = atan2 of the projections of ``proj`` on the
    side σ = copysign(1, C5); θ6 = ε_σ (φ − θ4) is the atan2 of (C_φ, S_φ) rotated by −θ4 through
    f4: cos(φ − θ4) ∝ C_φ f4c + S_φ f4s, sin(φ − θ4) ∝ S_φ f4c − C_φ f4s (f4's scale S5 > 0 drops out).
    """
    sigma = b.let(copysign(sp.Integer(1), c5v))
    flat = list(r36n)
    cph = b.let(sum(((proj.c0[i] + sigma * proj.c1[i]) * flat[i] for i in range(9)), sp.Integer(0)))
    sph = b.let(sum(((proj.s0[i] + sigma * proj.s1[i]) * flat[i] for i in range(9)), sp.Integer(0)))
    phi = b.let(sp.atan2(sph, cph))
    eps = proj.eps0 + sigma * proj.eps1
    cos_d = b.let(cph * f4[0] + sph * f4[1])
    sin_d = b.let(eps * b.let(sph * f4[0] - cph * f4[1]))
    s5abs = b.let(sp.sqrt(f4[0] ** 2 + f4[1] ** 2))
    q4 = b.let(_angle(robot, 4, f4[0], f4[1]))
    q5 = b.let(_angle(robot, 5, c5v, s5abs))
    q6 = b.let(_angle(robot, 6, cos_d, sin_d))
    return q4, q5, q6, s5abs, phi


def analytic_ik(robot: Robot, numeric: bool = False) -> Kernel:
    """All eight branches of the inverse position problem, rows (shoulder ±, elbow ±, wrist ±)."""
    st = structure(robot, numeric)
    subs = param_subs(robot, numeric)
    A = {k: cs_joint(robot, k, subs) for k in range(1, 7)}
    b = Builder()
    t_syms = tuple(sp.Symbol(f"T_{i}_{j}", real=True) for i in range(4) for j in range(4))
    T = sp.Matrix(4, 4, t_syms)
    base, tool = constant_frames(robot, subs)
    # wrist centre and R06 of the target: base⁻¹ T tool⁻¹
    c_tool = (_inverse(tool) if tool is not None else sp.eye(4)) * st.wrist_in_6.col_join(sp.Matrix([1]))
    r_tool_t = tool[:3, :3].T if tool is not None else sp.eye(3)
    pc = (T * c_tool).applyfunc(b.let)
    r06 = (T[:3, :3] * r_tool_t).applyfunc(b.let)
    if base is not None:
        binv = _inverse(base)
        pc = (binv * pc).applyfunc(b.let)
        r06 = (binv[:3, :3] * r06).applyfunc(b.let)
    pc = pc[:3, 0]
    # shoulder: row k of A1⁻¹ pc equals row k of A2 A3 c3
    c3h = st.wrist_in_3.col_join(sp.Matrix([1]))
    w = (A[2] * A[3] * c3h)[:3, 0].applyfunc(lambda e: reduce(e, (2, 3)))
    inv1 = _inverse(A[1])
    k = st.shoulder_row
    a1, b1, e1 = _linear_cs((inv1[:3, :3] * pc + inv1[:3, 3])[k], 1)
    d1 = b.let(w[k] - e1)
    a1, b1 = b.let(a1), b.let(b1)
    # elbow: |w - o|² = a C3 + b S3 + rest
    o = st.axis2_point
    dist = reduce(sum(((w[i] - o[i]) ** 2 for i in range(3)), sp.Integer(0)), (2, 3))
    a3, b3, e3 = (b.let(x) for x in _linear_cs(dist, 3))
    # θ2: A2 (A3 c3) = v; P0 + C2 P1 + S2 P2 with w3 = A3 c3 as symbols
    w3s = sp.Matrix(sp.symbols("_w0:3", real=True))
    p0, p1, p2 = _pq_split((A[2] * w3s.col_join(sp.Matrix([1])))[:3, 0], 2)
    # wrist: R36 entries and the maps of (C4, S4), (C6, S6)
    r36 = (A[4] * A[5] * A[6])[:3, :3].applyfunc(lambda e: reduce(e, (4, 5, 6)))
    i5, j5 = st.c5_entry
    c5s, s5s = cs(5)
    row_idx = [j for j in range(3) if j != j5]
    col_idx = [i for i in range(3) if i != i5]

    def wrist_map(entries, k):
        """entries = S5 * M (C_k, S_k): M (orthogonal, exact)."""
        ck, sk = cs(k)
        m = sp.Matrix([[sp.expand(e).coeff(s5s).coeff(ck), sp.expand(e).coeff(s5s).coeff(sk)] for e in entries])
        check = sp.expand(sp.Matrix(entries) - s5s * m * sp.Matrix([ck, sk]))
        if check != sp.zeros(2, 1) or sp.simplify(m.T * m) != sp.eye(2):
            raise _fail(robot, "R36 is not of the Euler-angle form")
        return m.T  # the inverse
    wrist_map([r36[i5, j] for j in row_idx], 6)  # the row: checked to be of the Euler-angle form too
    m4 = wrist_map([r36[i, j5] for i in col_idx], 4)
    proj = phi_projection(robot, st, r36)

    rows = []
    cache: dict = {}
    for shoulder, elbow, wrist in BRANCHES:
        if shoulder not in cache:
            C1, S1, m1 = _solve_cs(b, a1, b1, d1, shoulder)
            v = (inv1[:3, :3] * pc + inv1[:3, 3]).xreplace({cs(1)[0]: C1, cs(1)[1]: S1}).applyfunc(b.let)
            vo = (v - o).applyfunc(b.let)
            d3 = b.let(sum((x * x for x in vo), sp.Integer(0)) - e3)
            cache[shoulder] = (C1, S1, m1, v, d3)
        C1, S1, m1, v, d3 = cache[shoulder]
        if (shoulder, elbow) not in cache:
            C3, S3, m3 = _solve_cs(b, a3, b3, d3, elbow)
            w3 = (A[3] * c3h)[:3, 0].xreplace({cs(3)[0]: C3, cs(3)[1]: S3}).applyfunc(b.let)
            sub = dict(zip(w3s, w3))
            rel = (v - p0.xreplace(sub)).applyfunc(b.let)
            P1, P2 = p1.xreplace(sub), p2.xreplace(sub)
            cn = b.let(sum((P1[i] * rel[i] for i in range(3)), sp.Integer(0)))
            sn = b.let(sum((P2[i] * rel[i] for i in range(3)), sp.Integer(0)))
            inv2 = b.let(1 / sum((x * x for x in P1), sp.Integer(0)))
            C2, S2 = b.let(cn * inv2), b.let(sn * inv2)
            vals = {cs(1)[0]: C1, cs(1)[1]: S1, cs(2)[0]: C2, cs(2)[1]: S2, cs(3)[0]: C3, cs(3)[1]: S3}
            r03 = (A[1] * A[2] * A[3])[:3, :3]
            r03 = r03.applyfunc(lambda e: b.let(sp.expand(e).xreplace(vals)))
            r36n = (r03.T * r06).applyfunc(b.let)
            f4 = (m4 * sp.Matrix([r36n[i, j5] for i in col_idx])).applyfunc(b.let)
            c5v = b.let(st.kappa * r36n[i5, j5])
            q123 = [b.let(_angle(robot, 1, C1, S1)), b.let(_angle(robot, 2, C2, S2)), b.let(_angle(robot, 3, C3, S3))]
            q4, q5, q6, s5abs, phi = _wrist(b, robot, proj, r36n, f4, c5v)
            # the flipped wrist: θ4 + π, −θ5, θ6 + π
            q5f = -q5 if robot.joints[4].offset == 0 else b.let(_angle(robot, 5, c5v, -s5abs))
            flipped = (b.let(q4 - copysign(sp.pi, q4)), q5f, b.let(q6 - copysign(sp.pi, q6)))
            cache[(shoulder, elbow)] = (q123, m3, (q4, q5, q6), flipped, s5abs, phi)
        q123, m3, plain, flipped, s5abs, phi = cache[(shoulder, elbow)]
        wrist_q = plain if wrist == 1 else flipped
        rows += [*q123, *wrist_q, m1, m3, wrist * s5abs, phi]
    ins = [Tensor("T", (4, 4), t_syms)]
    if not numeric and robot.parameters:
        ins.append(Tensor("params", (len(robot.parameters),), robot.param_symbols))
    out = Tensor("ik", (len(BRANCHES), len(COLUMNS)), tuple(rows))
    return optimize(Kernel("analytic_ik", tuple(ins), (out,), tuple(b.assignments),
                           doc="Inverse kinematics, all 8 branches: rows [q1..q6, shoulder margin, elbow "
                               "margin, s5, phi] (PUMA report Section 1.5).",
                           meta={"structure": st}))
