"""The report's three rest-to-rest profiles as exact shapes s(λ), λ = t/T, s(0) = 0, s(1) = 1
(PUMA report Section 3), and the constants of their minimum durations derived from them.

q(t) = q_in + Δ s(t/T), so q̇ = Δ s'/T and q̈ = Δ s''/T²: with c_v = max|s'| and c_a = max|s''|,
T_v,min = c_v |Δ| / V_max and T_a,min = √(c_a |Δ| / A_max). The maxima are found here, by solving
s'' = 0 and s''' = 0 on [0, 1] (and on each piece of the piecewise profile), not typed in.

* Peisekah (eq. 3.1-3.4): s = 126λ⁵ − 420λ⁶ + 540λ⁷ − 315λ⁸ + 70λ⁹; c_v = 315/128 and
  c_a = 8505/(343√7) at λ = (7 ± √7)/14. The report prints 341√7: a misprint (343 = 7³).
* Gutman (eq. 3.5-3.8): s = λ − 15/(32π) sin 2πλ − 1/(96π) sin 6πλ; c_v = 2, c_a = 2π√(2/3) at
  tan πλ = √(2 ∓ √3), so T_a,min = √(2π√(2/3) |Δ| / A_max) = (2/3)^¼ √(2π|Δ|/A_max). The report, as
  extracted, prints √(2π|Δ|/A_max)·√(2/3): the √(2/3) belongs under the root.
* Piecewise constant acceleration with Λ = Δt₁/T = 1/3 (the minimum of the peak specific power
  P_m = Δ²/(T³Λ(1 − Λ)²)): c_v = 3/2, c_a = 9/2.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

LAM = sp.Symbol("lambda", real=True)
PROFILES = ("peisekah", "gutman", "const-accel")
THIRD = sp.Rational(1, 3)


def pieces(name: str) -> list[tuple[sp.Expr, sp.Expr, sp.Expr]]:
    """[(s(λ), λ_start, λ_end)]: the shape, one smooth piece at a time."""
    if name == "peisekah":
        return [(126 * LAM ** 5 - 420 * LAM ** 6 + 540 * LAM ** 7 - 315 * LAM ** 8 + 70 * LAM ** 9, 0, 1)]
    if name == "gutman":
        pi = sp.pi
        return [(LAM - sp.Rational(15, 32) / pi * sp.sin(2 * pi * LAM) - sp.Rational(1, 96) / pi * sp.sin(6 * pi * LAM), 0, 1)]
    if name == "const-accel":  # the report's A..H with Λ = 1/3 (Section 3.3)
        return [(sp.Rational(9, 4) * LAM ** 2, 0, THIRD),
                (sp.Rational(3, 2) * (LAM - THIRD) + sp.Rational(1, 4), THIRD, 2 * THIRD),
                (-sp.Rational(9, 4) * (LAM - 2 * THIRD) ** 2 + sp.Rational(3, 2) * (LAM - 2 * THIRD) + sp.Rational(3, 4),
                 2 * THIRD, 1)]
    raise ValueError(f"profile must be one of {', '.join(PROFILES)}; got {name!r}")


def shape(name: str) -> sp.Expr:
    """s(λ) as one SymPy expression (a Piecewise for the piecewise profile)."""
    ps = pieces(name)
    if len(ps) == 1:
        return ps[0][0]
    return sp.Piecewise(*[(s, LAM < b) for s, _, b in ps[:-1]], (ps[-1][0], True))


@dataclass(frozen=True)
class Constants:
    """c_v = max|s'|, c_a = max|s''| (exact) and where they are reached (λ values)."""
    cv: sp.Expr
    ca: sp.Expr
    at_v: tuple[sp.Expr, ...]
    at_a: tuple[sp.Expr, ...]


def _identify(x: sp.Expr) -> sp.Expr:
    """A closed form of the constant x: simplified, or recognised as a rational or quadratic
    irrational times 1 or π and checked to 50 digits (solveset leaves trig of atan in the Gutman
    roots); a 30-digit Float when neither works."""
    s = sp.simplify(x)
    if not s.has(sp.atan, sp.acos, sp.asin, sp.log, sp.I, sp.sin, sp.cos):
        return s
    for base in (sp.Integer(1), sp.pi):
        guess = sp.nsimplify(sp.re(sp.N(x / base, 60)))
        simple = all(abs(r.q) < 10 ** 6 for r in guess.atoms(sp.Rational))
        if simple and abs(sp.N(guess * base - x, 60)) < 1e-45:
            return guess * base
    return sp.Float(sp.N(sp.re(x), 30), 30)


def _maximum(f: sp.Expr, a, b) -> tuple[sp.Expr, tuple[sp.Expr, ...]]:
    """max |f| on [a, b]: over the roots of f' there and the ends; (value, arguments)."""
    if sp.diff(f, LAM) == 0:  # constant on the piece
        return sp.Abs(f), (sp.sympify(a), sp.sympify(b))
    roots = sp.solveset(sp.diff(f, LAM), LAM, sp.Interval(a, b))
    parts = roots.args if isinstance(roots, sp.Union) else (roots,)
    found = [x for part in parts if part.is_finite_set for x in part]
    if any(not part.is_finite_set for part in parts):
        raise ValueError(f"cannot list the critical points of {f} on [{a}, {b}]")
    candidates = [sp.sympify(x) for x in found] + [sp.sympify(a), sp.sympify(b)]
    values = [(sp.N(abs(f.subs(LAM, x)), 40), x) for x in candidates]
    best = max(v for v, _ in values)
    where = tuple(sorted({_identify(x) for v, x in values if abs(v - best) < 1e-30}, key=lambda x: float(x)))
    return _identify(abs(f.subs(LAM, where[0]))), where


def _larger(best: tuple, new: tuple) -> tuple:
    """The larger of two (value, arguments) maxima; the arguments of both when they tie."""
    gap = sp.N(new[0] - best[0])
    if gap > 1e-30:
        return new
    if abs(gap) <= 1e-30:
        return best[0], tuple(sorted(set(best[1] + new[1]), key=float))
    return best


@lru_cache(maxsize=None)
def constants(name: str) -> Constants:
    """c_v and c_a of a profile, derived from its shape."""
    best_v, best_a = (sp.Integer(0), ()), (sp.Integer(0), ())
    for s, a, b in pieces(name):
        best_v = _larger(best_v, _maximum(sp.diff(s, LAM), a, b))
        best_a = _larger(best_a, _maximum(sp.diff(s, LAM, 2), a, b))
    return Constants(best_v[0], best_a[0], best_v[1], best_a[1])


#: the report's printed constants (Section 3) as c_v, c_a: Peisekah T_a = √(8505|Δ|/(341√7 A)),
#: Gutman T_a = √(2π|Δ|/A)·√(2/3) (c_a = 4π/3), as the extraction lays them out
PRINTED = {
    "peisekah": {"cv": sp.Rational(315, 128), "ca": sp.Rational(8505, 341) / sp.sqrt(7)},
    "gutman": {"cv": sp.Integer(2), "ca": 4 * sp.pi / 3},
    "const-accel": {"cv": sp.Rational(3, 2), "ca": sp.Rational(9, 2)},
}
