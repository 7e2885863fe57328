"""Targeted rewrites that bring inlined kinematic expressions to the compact textbook form.

No general ``simplify``: expand, reduce sin² to 1 − cos² (Pythagoras) so that the leftovers of
orthonormality cancel, then fold sums of products into functions of angle sums (fu's TR10i).
"""
from __future__ import annotations

import sympy as sp
from sympy.simplify.fu import TR10i

from .expand import expand


def pythagoras(e: sp.Expr) -> sp.Expr:
    """Replace sin(x)**n (n >= 2) by sin(x)**(n % 2) (1 - cos(x)**2)**(n // 2) and expand."""
    def is_sin_power(x):
        return x.is_Pow and isinstance(x.base, sp.sin) and x.exp.is_Integer and x.exp >= 2

    def rewrite(x):
        n = int(x.exp)
        return x.base ** (n % 2) * (1 - sp.cos(x.base.args[0]) ** 2) ** (n // 2)

    return expand(e.replace(is_sin_power, rewrite))


def compact(e: sp.Expr) -> sp.Expr:
    """Expanded, Pythagoras-reduced, angle sums folded, common factors pulled out."""
    e = pythagoras(expand(e))
    return sp.factor_terms(TR10i(e))
