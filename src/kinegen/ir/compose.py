"""Splicing one kernel's program into another: the body of a kernel with its inputs bound to
expressions and every intermediate given a fresh name, so several kernels (a mass matrix, a bias
force, a derivative kernel) can feed one new straight-line program that the passes then share."""
from __future__ import annotations

from collections.abc import Mapping
from itertools import count

import sympy as sp

from .kernel import Kernel


def splice(kernel: Kernel, bindings: Mapping[sp.Symbol, sp.Expr], tag: str,
           known: dict[sp.Expr, sp.Symbol] | None = None
           ) -> tuple[list[tuple[sp.Symbol, sp.Expr]], dict[str, list[sp.Expr]]]:
    """``(assignments, outputs)``: the kernel's assignments with its input symbols replaced by
    ``bindings`` (unbound inputs stay themselves) and each left-hand side renamed ``_<tag><i>``
    (``tag`` must not start with ``s`` or ``c``, which the renaming pass keeps for sines and
    cosines); ``outputs`` maps each output tensor's name to its row-major entries.

    ``known`` (right-hand side -> symbol), shared by the splices that feed one program, numbers
    values: an assignment whose right-hand side another spliced kernel already computes reuses that
    symbol (so two kernels' ``sin(q1 + pi/6)`` stay one sine)."""
    if not tag or tag[0] in "sc" or not tag.isidentifier():
        raise ValueError(f"splice tag {tag!r}: expected an identifier not starting with 's' or 'c'")
    values: dict[sp.Symbol, sp.Expr] = {s: sp.sympify(v) for s, v in bindings.items()}
    fresh = (sp.Symbol(f"_{tag}{i}", real=True) for i in count())
    known = {} if known is None else known
    body = []
    for lhs, rhs in kernel.assignments:
        rhs = rhs.xreplace(values)
        if rhs not in known:
            known[rhs] = next(fresh)
            body.append((known[rhs], rhs))
        values[lhs] = known[rhs]
    outputs = {t.name: [e.xreplace(values) for e in t.entries] for t in kernel.outputs}
    return body, outputs
