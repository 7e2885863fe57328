"""Forward-mode (tangent) differentiation of a kernel's straight-line program.

For a program v_k = phi_k(v_1, …, v_(k-1), x) and directions x_1 … x_D, tangent mode (Griewank &
Walther, *Evaluating Derivatives*, 2nd ed., Section 3.1, Table 3.4) carries beside every v_k its
tangents

    vdot_k^(j) = sum_(i used by phi_k) (d phi_k / d v_i) vdot_i^(j),      vdot_(x_j)^(j) = 1,

so each right-hand side is differentiated *alone* with respect to the few symbols it reads (SymPy
``diff`` of one assignment), and the partials d phi_k / d v_i are named once and shared by every
direction. The primal assignments stay as they are; the tangents reuse them, so nothing is inlined
and the program grows linearly in the number of directions. Tangents are stored sparsely: a
tangent that is structurally zero (the assignment reads nothing that depends on x_j) is never
created, so the exact zero structure of the primal (d tau_1 / d q_1 = 0 for a vertical first axis)
survives into the derivative kernel. The result goes through the usual :func:`~kinegen.ir.optimize`.

:func:`adjoint` gives the same outputs by reverse mode (Griewank & Walther, Section 3.2): one
adjoint per (active intermediate, output entry), so its cost grows with the number of outputs
instead of the number of directions, and an output that reads only part of the program (tau_i of
Newton–Euler reads the links i..N) sweeps only that part. :func:`jacobian_by_inlining` is the third
way, ``sympy.Matrix.jacobian`` of the inlined outputs, worth trying only where :func:`inlined_size`
is moderate; ``kinegen.derive.derivatives.differentiate`` keeps whichever counts cheapest
(``kernel.meta["method"]`` says which).
"""
from __future__ import annotations

from collections.abc import Sequence
from itertools import count

import sympy as sp

from .kernel import Kernel, Tensor, is_trivial
from .passes import optimize

Direction = Tensor | str
INLINE_LIMIT = 6000  # expression-tree nodes of the inlined outputs beyond which the Jacobian is not tried


def _directions(kernel: Kernel, wrt: Sequence[Direction]) -> list[Tensor]:
    by_name = {t.name: t for t in kernel.inputs}
    out = []
    for w in wrt:
        name = w if isinstance(w, str) else w.name
        if name not in by_name:
            raise ValueError(f"kernel {kernel.name}: no input named {name!r} to differentiate by "
                             f"(inputs: {', '.join(by_name)})")
        out.append(by_name[name])
    return out


def derivative_name(output: str, wrt: str) -> str:
    """``dtau_dq``: the name of d output / d wrt."""
    return f"d{output}_d{wrt}"


def _trig_names(kernel: Kernel) -> dict[sp.Expr, sp.Symbol]:
    """sin(q1) -> s1, cos(q1) -> c1 for the primal's shared sines and cosines (d s1/d q1 = c1)."""
    return {rhs: lhs for lhs, rhs in kernel.assignments if rhs.func in (sp.sin, sp.cos)}


def _partial(rhs: sp.Expr, s: sp.Symbol, trig: dict) -> sp.Expr:
    d = sp.diff(rhs, s)
    if d.has(sp.Derivative, sp.Subs):
        raise ValueError(f"cannot differentiate {rhs} with respect to {s}: not a differentiable elementary function")
    return d.xreplace(trig) if trig else d


def tangent_body(kernel: Kernel, wrt: Sequence[Direction], prefix: str = "_d"):
    """The primal assignments interleaved with their tangents, and the tangents of every output entry.

    Returns ``(assignments, tangents)``: ``tangents[o][e]`` maps the index ``j`` of a direction (the
    entries of the ``wrt`` tensors, in order) to d output_o[e] / d x_j; an absent ``j`` is an exact zero.
    """
    xs = [s for t in _directions(kernel, wrt) for s in t.entries]
    if len(set(xs)) != len(xs):
        raise ValueError(f"kernel {kernel.name}: a direction is named twice")
    tan: dict[sp.Symbol, dict[int, sp.Expr]] = {x: {j: sp.Integer(1)} for j, x in enumerate(xs)}
    trig = _trig_names(kernel)
    fresh = (sp.Symbol(f"{prefix}{i}", real=True) for i in count())
    body: list[tuple[sp.Symbol, sp.Expr]] = []

    def let(e: sp.Expr) -> sp.Expr:
        if is_trivial(e):
            return e
        sym = next(fresh)
        body.append((sym, e))
        return sym

    def tangents_of(rhs: sp.Expr) -> dict[int, sp.Expr]:
        used = sorted(rhs.free_symbols & tan.keys(), key=sp.default_sort_key)
        if not used:
            return {}
        partials = {s: let(_partial(rhs, s, trig)) for s in used}
        out: dict[int, sp.Expr] = {}
        for j in sorted({j for s in used for j in tan[s]}):
            e = sp.Add(*(partials[s] * tan[s][j] for s in used if j in tan[s]))
            if e != 0:
                out[j] = let(e)
        return out

    for lhs, rhs in kernel.assignments:
        body.append((lhs, rhs))
        t = tangents_of(rhs)
        if t:
            tan[lhs] = t
    outputs = [[tangents_of(e) for e in o.entries] for o in kernel.outputs]
    return body, outputs


def tangent(kernel: Kernel, wrt: Sequence[Direction], name: str | None = None, keep_primal: bool = False,
            doc: str | None = None, run_optimize: bool = True) -> Kernel:
    """A kernel of the derivatives of ``kernel``'s outputs with respect to the inputs ``wrt`` by
    tangent mode (Griewank & Walther, Section 3.1): one output ``d<out>_d<x>`` of shape
    ``out.shape + x.shape`` per output and direction tensor (``[..., j]`` is d out / d x_j), after
    the primal outputs when ``keep_primal``; inputs are the primal's."""
    directions = _directions(kernel, wrt)
    body, tangents = tangent_body(kernel, directions)
    k = _derivative_kernel(kernel, directions, body, tangents, keep_primal, name or f"{kernel.name}_tangent",
                           doc or f"Derivatives of {kernel.name} by tangent mode.", "tangent")
    return optimize(k) if run_optimize else k


def _derivative_kernel(kernel: Kernel, directions: list[Tensor], body, derivatives, keep_primal: bool, name: str,
                       doc: str, method: str) -> Kernel:
    """The outputs ``d<out>_d<x>`` (shape out.shape + x.shape) from sparse per-entry derivatives
    ({direction index: value}, absent = exact zero), after the primal outputs when ``keep_primal``."""
    outs: list[Tensor] = list(kernel.outputs) if keep_primal else []
    starts = [sum(d.size for d in directions[:i]) for i in range(len(directions))]
    for o, per_entry in zip(kernel.outputs, derivatives):
        for d, start in zip(directions, starts):
            entries = [per_entry[e].get(start + j, sp.Integer(0)) for e in range(o.size) for j in range(d.size)]
            outs.append(Tensor(derivative_name(o.name, d.name), o.shape + d.shape, tuple(entries)))
    return Kernel(name, kernel.inputs, tuple(outs), tuple(body), doc=doc, meta={**kernel.meta, "method": method})


def inlined_size(kernel: Kernel, limit: int = INLINE_LIMIT) -> int:
    """Nodes of the expression trees of the outputs with every intermediate substituted back,
    computed without inlining (each symbol counts as the size of its definition); stops counting
    past ``limit`` (returns a number > limit then)."""
    size: dict[sp.Symbol, int] = {}

    def tree(e: sp.Expr) -> int:
        if e.is_Symbol:
            return size.get(e, 1)
        if not e.args:
            return 1
        return 1 + sum(min(tree(a), limit + 1) for a in e.args)

    for lhs, rhs in kernel.assignments:
        size[lhs] = min(tree(rhs), limit + 1)
    total = 0
    for t in kernel.outputs:
        for e in t.entries:
            total += tree(e)
            if total > limit:
                return total
    return total


def jacobian_by_inlining(kernel: Kernel, wrt: Sequence[Direction], name: str | None = None,
                         keep_primal: bool = False, doc: str | None = None) -> Kernel:
    """The same outputs as :func:`tangent` by ``sympy.Matrix.jacobian`` of the inlined outputs,
    then the usual passes (the derivation every other closed form gets)."""
    directions = _directions(kernel, wrt)
    inlined = kernel.inlined()
    outs: list[Tensor] = []
    if keep_primal:
        outs += [Tensor(o.name, o.shape, tuple(m)) for o, m in zip(kernel.outputs, inlined)]
    for o, m in zip(kernel.outputs, inlined):
        flat = sp.Matrix(list(m))
        for d in directions:
            jac = flat.jacobian(list(d.entries))
            outs.append(Tensor(derivative_name(o.name, d.name), o.shape + d.shape, tuple(jac)))
    k = Kernel(name or f"{kernel.name}_jacobian", kernel.inputs, tuple(outs), (),
               doc=doc or f"Derivatives of {kernel.name} by sympy.Matrix.jacobian.",
               meta={**kernel.meta, "method": "jacobian"})
    return optimize(k)


def adjoint_body(kernel: Kernel, wrt: Sequence[Direction], prefix: str = "_r"):
    """The primal assignments followed by the vector reverse sweep, and the derivatives of every output entry.

    Reverse (adjoint) mode (Griewank & Walther, Section 3.2, Table 3.5, vector form of Section 3.3):
    with every output entry y_e given an adjoint seed ybar_e = e_e, a backward sweep over the program
    accumulates

        vbar_i^(e) = sum_(k: phi_k uses v_i) (d phi_k / d v_i) vbar_k^(e),

    one adjoint per (intermediate, output entry) pair, and d y_e / d x_j = xbar_j^(e). The partials
    d phi_k / d v_i are named once and shared by every output, as in :func:`tangent_body`. Only
    *active* intermediates (those depending on a direction) get adjoints, and an adjoint that no
    output reaches is never created, so structural zeros stay exact zeros. The cost grows with the
    number of output entries instead of the number of directions: for inverse dynamics the adjoint
    of tau_i only runs over the links i..N of the backward recursion, where each tangent d/dq_j
    runs over all of them.

    Shared sines and cosines of a direction (s = sin(q), c = cos(q)) get no adjoints of their own:
    an assignment that reads them is differentiated with respect to q itself, by the chain rule
    d phi / d q = (d phi / d s) c - (d phi / d c) s, named once for every output. For a rotated
    component y_1 = c x_1 + s x_2 that partial is -s x_1 + c x_2, the other rotated component
    y_2 the primal already holds, so it is reused (a partial equal to a primal right-hand side, or
    to its negative, is that symbol): each output then pays one product per rotated component
    instead of two products into sbar and cbar.

    Returns ``(assignments, derivatives)`` shaped like :func:`tangent_body`'s: ``derivatives[o][e]``
    maps a direction index ``j`` to d output_o[e] / d x_j (absent: an exact zero).
    """
    xs = [s for t in _directions(kernel, wrt) for s in t.entries]
    if len(set(xs)) != len(xs):
        raise ValueError(f"kernel {kernel.name}: a direction is named twice")
    index = {x: j for j, x in enumerate(xs)}
    active: set[sp.Symbol] = set(xs)
    for lhs, rhs in kernel.assignments:
        if rhs.free_symbols & active:
            active.add(lhs)
    trig = _trig_names(kernel)
    # s = sin(arg), c = cos(arg) of an angle that depends on the directions: read through, to arg's symbols
    through = {lhs: rhs for lhs, rhs in kernel.assignments if rhs.func in (sp.sin, sp.cos) and lhs in active}
    known: dict[sp.Expr, sp.Symbol] = {rhs: lhs for lhs, rhs in kernel.assignments}
    fresh = (sp.Symbol(f"{prefix}{i}", real=True) for i in count())
    body: list[tuple[sp.Symbol, sp.Expr]] = list(kernel.assignments)

    def let(e: sp.Expr) -> sp.Expr:
        if is_trivial(e):
            return e
        if e in known:
            return known[e]
        if -e in known:
            return -known[-e]
        sym = next(fresh)
        body.append((sym, e))
        known[e] = sym
        return sym

    # contributions[s][e]: the terms (d phi_k / d s) vbar_k^(e) collected from the users of s
    contributions: dict[sp.Symbol, dict[int, list[sp.Expr]]] = {}
    entries = [(o, i, e) for o, t in enumerate(kernel.outputs) for i, e in enumerate(t.entries)]

    def partials(rhs: sp.Expr) -> dict[sp.Symbol, sp.Expr]:
        used = rhs.free_symbols & active
        out: dict[sp.Symbol, sp.Expr] = {}
        for s in sorted(used - through.keys(), key=sp.default_sort_key):
            out[s] = _partial(rhs, s, trig)
        for t in sorted(used & through.keys(), key=sp.default_sort_key):
            d = _partial(rhs, t, trig)
            for x in sorted(through[t].free_symbols & active, key=sp.default_sort_key):
                out[x] = out.get(x, sp.Integer(0)) + d * _partial(through[t], x, trig)
        return {s: let(d) for s, d in out.items()}

    def spread(rhs: sp.Expr, bar: dict[int, sp.Expr]) -> None:
        for s, p in partials(rhs).items():
            if p == 0:
                continue
            into = contributions.setdefault(s, {})
            for e, b in bar.items():
                into.setdefault(e, []).append(p * b)

    for flat, (_, _, e) in enumerate(entries):
        spread(sp.sympify(e), {flat: sp.Integer(1)})
    for lhs, rhs in reversed(kernel.assignments):
        terms = contributions.pop(lhs, None)
        if not terms:
            continue
        bar = {}
        for e in sorted(terms):
            v = let(sp.Add(*terms[e]))
            if v != 0:
                bar[e] = v
        if bar:
            spread(rhs, bar)
    out: list[list[dict[int, sp.Expr]]] = [[{} for _ in t.entries] for t in kernel.outputs]
    for x, j in index.items():
        for e, terms in sorted(contributions.get(x, {}).items()):
            v = sp.Add(*terms)
            if v != 0:
                o, i, _ = entries[e]
                out[o][i][j] = v
    return body, out


def adjoint(kernel: Kernel, wrt: Sequence[Direction], name: str | None = None, keep_primal: bool = False,
            doc: str | None = None, run_optimize: bool = True) -> Kernel:
    """The kernel of :func:`tangent` (same outputs, same layout) by reverse mode
    (:func:`adjoint_body`); ``meta["method"] = "adjoint"``."""
    directions = _directions(kernel, wrt)
    body, derivatives = adjoint_body(kernel, directions)
    k = _derivative_kernel(kernel, directions, body, derivatives, keep_primal, name or f"{kernel.name}_adjoint",
                           doc or f"Derivatives of {kernel.name} by reverse mode.", "adjoint")
    return optimize(k) if run_optimize else k
