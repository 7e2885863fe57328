"""Passes over a Kernel: exact zero/one folding with copy propagation, dead-assignment removal,
sin/cos sharing, factoring of numeric coefficients, reuse of assigned values, common-subexpression
elimination and deterministic renaming.

SymPy folds ``0*x``, ``1*x`` and ``x + 0`` exactly whenever an expression is rebuilt, so folding is
done by propagating constants and copies forward and rebuilding each right-hand side.
"""
from __future__ import annotations

import re
from collections.abc import Iterable

import sympy as sp

from ..timing import phase
from .kernel import Kernel, Tensor, is_trivial

TRIG = (sp.sin, sp.cos)


def propagate_copies(k: Kernel) -> Kernel:
    """Substitute assignments whose value is a number, a symbol or a negated symbol; fold the rest."""
    subs: dict[sp.Symbol, sp.Expr] = {}
    body = []
    for lhs, rhs in k.assignments:
        rhs = rhs.xreplace(subs) if subs else rhs
        if is_trivial(rhs):
            subs[lhs] = rhs
        else:
            body.append((lhs, rhs))
    return k.with_body(body, _map_outputs(k.outputs, lambda e: e.xreplace(subs) if subs else e))


def remove_dead(k: Kernel) -> Kernel:
    """Drop assignments that no output depends on."""
    live: set[sp.Symbol] = set()
    for t in k.outputs:
        for e in t.entries:
            live |= e.free_symbols
    body = []
    for lhs, rhs in reversed(k.assignments):
        if lhs in live:
            body.append((lhs, rhs))
            live |= rhs.free_symbols
    return k.with_body(reversed(body), k.outputs)


def share_trig(k: Kernel) -> Kernel:
    """Compute sin and cos of each angle once, as named intermediates ``s1 = sin(q1)``, ``c23`` …"""
    calls: dict[sp.Expr, sp.Symbol] = {}
    used = {s.name for s in k.input_symbols} | {lhs.name for lhs, _ in k.assignments}

    def name_for(call: sp.Expr) -> sp.Symbol:
        if call not in calls:
            base = ("_s" if call.func is sp.sin else "_c") + _angle_tag(call.args[0])
            name, n = base, 1
            while name in used:
                n += 1
                name = f"{base}_{n}"
            used.add(name)
            calls[call] = sp.Symbol(name, real=True)
        return calls[call]

    def replace(e: sp.Expr) -> sp.Expr:
        found = sorted(e.atoms(*TRIG), key=sp.default_sort_key)
        return e.xreplace({c: name_for(c) for c in found}) if found else e

    body = [(lhs, replace(rhs)) for lhs, rhs in k.assignments]
    outputs = _map_outputs(k.outputs, replace)
    head = [(sym, call) for call, sym in calls.items()]
    return k.with_body(schedule(head + body, k.outputs), outputs)


def factor_constants(k: Kernel) -> Kernel:
    """Undo SymPy's distribution of numbers over sums: in every sum, the terms whose numeric
    coefficients are equal up to sign are written c (x + y - z), the bracket a new assignment
    (``0.3 a - 0.3 b`` costs two products, ``0.3 (a - b)`` one). Exact: only the rounding of the
    float operations changes."""
    taken = {s.name for s in k.input_symbols} | {lhs.name for lhs, _ in k.assignments}
    names = (sp.Symbol(f"_f{i}", real=True) for i in _count() if f"_f{i}" not in taken)

    def visit(e: sp.Expr, new: list) -> sp.Expr:
        if e.is_Atom:
            return e
        args = [visit(a, new) for a in e.args]
        if any(x is not y for x, y in zip(args, e.args)):
            e = e.func(*args)
        if not e.is_Add:
            return e
        groups: dict[sp.Expr, list[sp.Expr]] = {}
        for term in e.args:
            c, rest = term.as_coeff_Mul()
            if c.is_Number and abs(c) != 1 and rest != 1:
                groups.setdefault(abs(c), []).append(term)
        if all(len(g) < 2 for g in groups.values()):
            return e
        kept, factored = list(e.args), []
        for c, terms in groups.items():
            if len(terms) > 1:
                bracket = next(names)
                new.append((bracket, sp.Add(*[t / c for t in terms])))
                factored.append(c * bracket)
                kept = [t for t in kept if t not in terms]
        return sp.Add(*kept, *factored)

    body: list[tuple[sp.Symbol, sp.Expr]] = []
    for lhs, rhs in k.assignments:
        new: list = []
        rhs = visit(rhs, new)
        body += new + [(lhs, rhs)]
    outputs = []
    for t in k.outputs:
        entries = []
        for e in t.entries:
            new = []
            entries.append(visit(e, new))
            body += new
        outputs.append(Tensor(t.name, t.shape, tuple(entries)))
    if len(body) == len(k.assignments):
        return k  # nothing to factor
    outputs = tuple(outputs)
    return k.with_body(schedule(body, outputs), outputs)


def reuse_values(k: Kernel) -> Kernel:
    """Value numbering over the assignments in order: a subexpression equal to an earlier right-hand
    side, or to its negation, or to one times a number, becomes that assignment's symbol (``w1*w2 +
    wd3`` where ``t = w1*w2`` and ``u = t + wd3`` are assigned; ``-t + wd3`` where ``t - wd3`` is;
    ``0.3*w1*w2`` as ``0.3*t``). Derivations that write the same product in two places (Euler's
    equation beside U) then share it, which sympy.cse alone misses when one copy already sits behind
    an assigned name."""
    known: dict[sp.Expr, sp.Expr] = {}
    negated: dict[frozenset, sp.Expr] = {}  # a sum's terms as (coefficient, rest), negated: no -rhs built
    body = []
    for lhs, rhs in k.assignments:
        rhs = _share(rhs, known, negated) if known else rhs
        body.append((lhs, rhs))
        if not is_trivial(rhs) and rhs not in known:
            known[rhs] = lhs
            if rhs.is_Add:
                negated.setdefault(frozenset((-c, r) for c, r in map(_coeff_mul, rhs.args)), lhs)
            elif rhs.is_Mul and rhs.args[0].is_Number:  # -2 x y where 2 x y is assigned
                known.setdefault(-rhs, -lhs)
    return k.with_body(body, _map_outputs(k.outputs, lambda e: _share(e, known, negated) if known else e))


def _coeff_mul(term: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    return term.as_coeff_Mul()


def _share(e: sp.Expr, known: dict, negated: dict) -> sp.Expr:
    if e.is_Atom:  # never a key: reuse_values keeps no trivial right-hand side
        return e
    hit = known.get(e)
    if hit is not None:
        return hit
    args = e.args
    if e.is_Add:
        hit = negated.get(frozenset(map(_coeff_mul, args)))
        if hit is not None:
            return -hit
    elif e.is_Mul and args[0].is_Number:  # SymPy puts a Mul's number first
        c, rest = e.as_coeff_Mul()
        if rest in known:
            return c * known[rest]
    new = tuple(_share(a, known, negated) for a in args)
    return e.func(*new) if any(x is not y for x, y in zip(new, args)) else e


def _angle_tag(arg: sp.Expr) -> str:
    """'1' for q1, '23' for q2 + q3 (q_2_3 style when an index has two digits), else a hash tag."""
    terms = sp.Add.make_args(arg)
    idx = []
    for t in terms:
        m = re.fullmatch(r"q(\d+)", str(t))
        if not m:
            return "_" + re.sub(r"\W", "", str(arg))[:12] or "x"
        idx.append(m.group(1))
    idx.sort(key=int)
    return "".join(idx) if all(len(i) == 1 for i in idx) else "_".join(idx)


def cse(k: Kernel) -> Kernel:
    """Common-subexpression elimination over every right-hand side at once (sympy.cse)."""
    exprs = list(k.expressions())
    if not exprs:
        return k
    taken = {s.name for s in k.input_symbols} | {lhs.name for lhs, _ in k.assignments}
    gen = (sp.Symbol(f"_x{i}", real=True) for i in _count() if f"_x{i}" not in taken)
    replacements, reduced = sp.cse(exprs, symbols=gen, order="canonical", list=True)
    n = len(k.assignments)
    body = [(lhs, reduced[i]) for i, (lhs, _) in enumerate(k.assignments)]
    rest = iter(reduced[n:])
    outputs = tuple(Tensor(t.name, t.shape, tuple(next(rest) for _ in t.entries)) for t in k.outputs)
    return k.with_body(schedule(list(replacements) + body, outputs), outputs)


def _count():
    i = 0
    while True:
        yield i
        i += 1


def schedule(assignments: list[tuple[sp.Symbol, sp.Expr]], outputs: Iterable[Tensor]):
    """Order assignments so each comes after what it uses and just before its first use."""
    defs = {lhs: rhs for lhs, rhs in assignments}
    done: set[sp.Symbol] = set()
    order: list[tuple[sp.Symbol, sp.Expr]] = []

    def visit(sym: sp.Symbol) -> None:
        stack = [(sym, False)]
        while stack:
            s, expanded = stack.pop()
            if s in done:
                continue
            if expanded:
                done.add(s)
                order.append((s, defs[s]))
                continue
            stack.append((s, True))
            deps = sorted((d for d in defs[s].free_symbols if d in defs and d not in done),
                          key=sp.default_sort_key, reverse=True)
            stack.extend((d, False) for d in deps)

    for lhs, _ in assignments:
        if not lhs.name.startswith("_x"):
            visit(lhs)
    for t in outputs:
        for e in t.entries:
            for d in sorted(e.free_symbols & defs.keys(), key=sp.default_sort_key):
                visit(d)
    return order


def rename(k: Kernel) -> Kernel:
    """Deterministic readable names: s1/c1 for trig of joint angles, t0, t1, … for the rest;
    names a derivation gave (no leading underscore: ``w3_x``, ``F2_y``) are kept."""
    inputs = {s.name for s in k.input_symbols}
    kept = {lhs.name for lhs, _ in k.assignments if not lhs.name.startswith("_") and lhs.name not in inputs}
    taken = inputs | kept
    mapping: dict[sp.Symbol, sp.Symbol] = {}
    counter = 0
    for lhs, _ in k.assignments:
        if lhs.name in kept:  # a derivation's name (a Dummy while building): the plain symbol of that name
            mapping[lhs] = sp.Symbol(lhs.name, real=True)
            continue
        if lhs.name.startswith(("_s", "_c")):
            name = lhs.name[1:]
            while name in taken:
                name += "_"
        else:
            name = f"t{counter}"
            while name in taken:
                counter += 1
                name = f"t{counter}"
            counter += 1
        taken.add(name)
        mapping[lhs] = sp.Symbol(name, real=True)
    body = [(mapping[lhs], rhs.xreplace(mapping)) for lhs, rhs in k.assignments]
    return k.with_body(body, _map_outputs(k.outputs, lambda e: e.xreplace(mapping)))


# The second round only for kernels of at most this many assignments after the first: sympy.cse
# costs about as much the second time, and the gains are in the small kinematic kernels and the
# mass matrix (PUMA 560 link_jacobians 104 -> 86 Mu + Ad, mass_matrix 243 -> 234, jacobian 65 -> 62);
# on every kernel it cost 40 % more optimize time, on the Panda's rnea_derivatives (about 1200
# assignments) 4 s for 0.05 %
SECOND_ROUND_UP_TO = 150


def optimize(k: Kernel) -> Kernel:
    """The standard pipeline: fold, share trig, then two rounds of reuse assigned values, CSE, fold and
    reuse again (CSE's new names expose more repeats, negated ones among them); the second round
    first factors numeric coefficients (its brackets are often shared) and finds what folding the
    first exposed (PUMA 560 link_jacobians 104 -> 86 Mu + Ad, mass_matrix 243 -> 234; a third round
    gained nothing on the arms tried; kernels larger than SECOND_ROUND_UP_TO get one round); drop
    dead code, rename."""
    with phase("fold"):
        k = remove_dead(propagate_copies(k))
    with phase("share_trig"):
        k = share_trig(k)
    k = _cse_round(k)
    if len(k.assignments) <= SECOND_ROUND_UP_TO:
        k = _cse_round(factor_constants(k))
    with phase("rename"):
        return rename(k)


def _cse_round(k: Kernel) -> Kernel:
    with phase("cse"):
        k = cse(reuse_values(k))
    with phase("fold"):
        k = remove_dead(propagate_copies(k))
        return remove_dead(propagate_copies(reuse_values(k)))


def _map_outputs(outputs: tuple[Tensor, ...], f) -> tuple[Tensor, ...]:
    return tuple(Tensor(t.name, t.shape, tuple(f(e) for e in t.entries)) for t in outputs)
