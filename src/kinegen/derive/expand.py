"""``sympy.expand`` by SymEngine's C++ core where the answer is the same expression.

Expanding a determinant or an inlined closed form multiplies out sums of products of sines and
cosines; SymPy does that in Python (the 6x6 determinant of an arm without a spherical wrist: 8.8 s),
SymEngine in C++ (0.2 s with both conversions). For polynomials in symbols and sin/cos calls with
rational coefficients the expanded polynomial is unique and its coefficients are exact, so converting
SymEngine's result back gives the very expression ``sympy.expand`` returns (tested, and compared
``==`` in ``tests/derive/test_expand.py``). With a floating-point coefficient the sums could be taken
in another order and round differently, and other functions or powers may not convert both ways:
those expressions go to SymPy. Without SymEngine installed everything goes to SymPy.
"""
from __future__ import annotations

import sympy as sp

try:
    import symengine as _se
except ImportError:  # an optional speed-up: the same results without it
    _se = None

_CALLS = (sp.sin, sp.cos)


def exact_polynomial(e: sp.Expr) -> bool:
    """Rational numbers, symbols, sin and cos of such, sums, products and non-negative integer powers
    only (a polynomial, so its expanded form is unique)."""
    for x in sp.preorder_traversal(e):
        if x.is_Symbol or x.is_Rational or x.is_Add or x.is_Mul:
            continue
        if x.is_Pow and x.exp.is_Integer and x.exp >= 0:
            continue
        if isinstance(x, _CALLS):
            continue
        return False
    return True


def expand(e: sp.Expr) -> sp.Expr:
    """``sympy.expand(e)``, computed by SymEngine when that gives the same expression."""
    e = sp.sympify(e)
    if _se is None or not exact_polynomial(e):
        return sp.expand(e)
    symbols = sorted(e.free_symbols, key=sp.default_sort_key)
    plain = {s: sp.Symbol(f"_kg_expand_{i}") for i, s in enumerate(symbols)}  # no assumptions, no Dummy clashes
    back = {v: s for s, v in plain.items()}
    return sp.sympify(_se.expand(_se.sympify(e.xreplace(plain)))).xreplace(back)
