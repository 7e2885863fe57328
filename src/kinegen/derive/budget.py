"""Derivation budgets: limits on expression size, never on time, so that the output stays
deterministic (the same robot gives the same form on every machine) and no symbolic step of an
arm without special structure runs for minutes.

A step that can blow up (compacting and factoring a determinant, compacting an inlined closed form)
first bounds the size of what it would produce — :func:`expanded_terms`, an upper bound on the
terms of the expanded expression, computed in one pass over the expression graph — and takes a
documented cheaper form when that is over budget. Each budget is a module constant, named in the
``why`` the kernel records (``kernel.meta["why"]``, printed by ``kinegen ops``):

* ``FACTOR_EXPANDED``: bound on the expanded terms of the inlined Jacobian block whose determinant
  :mod:`kinegen.derive.singular` factors (largest built-in or test arm 5 067, the 6R test arm with
  no structure 2 055 080);
* ``FACTOR_TERMS``: the terms of a block's determinant expanded as a polynomial in the sines and
  cosines of the joint angles, counted minor by minor (largest seen: 92);
* ``CLOSED_FORM_EXPANDED``: bound on the expanded terms of one entry of ``kinegen.closed_form``
  (PUMA 560 fk 30, planar 2R dynamics 200; the PUMA 560's rnea entries, up to 4 819, take about
  ten seconds each to compact, a generic arm's fk entries up to 25 632 far more).
"""
from __future__ import annotations

from collections.abc import Iterable

import sympy as sp

from ..errors import KinegenError

FACTOR_EXPANDED = 20_000
FACTOR_TERMS = 200
CLOSED_FORM_EXPANDED = 1_000


class OverBudget(KinegenError):
    """A symbolic step was not run because its input is larger than its budget."""


def expanded_terms(exprs: sp.Expr | Iterable[sp.Expr], limit: int) -> int:
    """An upper bound on the number of terms of the expanded expressions, summed (sums add,
    products multiply, positive integer powers raise; functions and atoms are one term),
    saturating at ``limit + 1``. Linear in the size of the expression graph: a subexpression
    shared by several entries or terms is bounded once."""
    memo: dict[sp.Basic, int] = {}
    cap = limit + 1

    def bound(x: sp.Basic) -> int:
        if x in memo:
            return memo[x]
        if x.is_Add:
            n = min(cap, sum(bound(a) for a in x.args))
        elif x.is_Mul:
            n = 1
            for a in x.args:
                n = min(cap, n * bound(a))
        elif x.is_Pow and x.exp.is_Integer and x.exp > 0:
            n = min(cap, bound(x.base) ** min(int(x.exp), 64))
        else:
            n = 1
        memo[x] = n
        return n

    items = [exprs] if isinstance(exprs, sp.Basic) else list(exprs)
    return min(cap, sum(bound(sp.sympify(e)) for e in items))


def within(exprs: sp.Expr | Iterable[sp.Expr], limit: int) -> bool:
    """Whether the expressions expand to at most ``limit`` terms by :func:`expanded_terms`."""
    return expanded_terms(exprs, limit) <= limit
