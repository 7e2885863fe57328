"""The manipulator Jacobian's determinant: in factored closed form where the structure gives one
cheaply, else as a straight-line program; and the singular sets the factors give.

det J does not depend on the reference point (moving it multiplies J by a unimodular block matrix)
nor on the frame its rows are resolved in (rotations have determinant 1). So J is taken at the
origin of the last frame and resolved in frame 3: for a 6R arm with a spherical wrist its upper
right 3x3 block vanishes and det J = det(arm block) * det(wrist block). Each determinant is
expanded into sines and cosines of the joint angles, factored as a polynomial in them, and each
factor folded back with the angle-sum identities.

That is done under the size budgets of :mod:`kinegen.derive.budget` (nodes of the inlined
blocks once expanded, terms of the expanded determinant), so an arm without that structure (every twist,
length and offset generic) is never factored for minutes: ``jacobian_det`` is then the
shared-minor Laplace expansion of :mod:`kinegen.derive.determinant` and ``singularities`` returns
the factors that were cheap with a statement that no closed-form factorization was found.
``kernel.meta["form"]`` ("factored" or "straight-line") and ``meta["why"]`` record the choice.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import sympy as sp

from ..errors import ModelError
from ..ir import Builder, Kernel, Tensor, optimize
from ..model import Robot
from . import budget
from .determinant import straight_line
from .expand import expand
from .memo import memoized
from .simplify import compact
from .star import link_jacobians
from .transforms import inputs, link_transforms


@dataclass(frozen=True)
class Singularity:
    """One factor of det J: ``name`` (wrist, elbow, shoulder, constant or factor k) and the
    expression whose zeros are singular configurations."""
    name: str
    factor: sp.Expr
    multiplicity: int

    @property
    def condition(self) -> str:
        return f"{sp.sstr(self.factor)} = 0"


class Singularities(list):
    """``kinegen.singularities``: a list of :class:`Singularity` (the factors found), with
    ``complete`` (whether det J is their product times a constant), ``statement`` (what was found,
    or why no closed-form factorization was) and ``kernel`` (the ``jacobian_det`` kernel, whose
    zeros are the singular configurations in every case)."""

    def __init__(self, items, complete: bool, statement: str, kernel: Kernel):
        super().__init__(items)
        self.complete, self.statement, self.kernel = complete, statement, kernel


@dataclass(frozen=True)
class Factorization:
    """det J = constant * prod factor**multiplicity over the blocks that were factored; when
    ``complete`` is False some block was over budget and its determinant is not among them."""
    constant: sp.Expr
    factors: tuple[tuple[sp.Expr, int], ...]
    complete: bool
    why: str


def _factor_trig(e: sp.Expr, q) -> tuple[sp.Expr, list[tuple[sp.Expr, int]]]:
    e = expand(sp.expand_trig(e))
    s = {x: sp.Symbol(f"_s_{x}") for x in q}
    c = {x: sp.Symbol(f"_c_{x}") for x in q}
    poly = e.xreplace({sp.sin(x): s[x] for x in q}).xreplace({sp.cos(x): c[x] for x in q})
    coeff, factors = sp.factor_list(sp.factor(poly))
    back = {**{s[x]: sp.sin(x) for x in q}, **{c[x]: sp.cos(x) for x in q}}
    out = []
    for f, k in factors:
        f = compact(f.xreplace(back))
        if f.is_number:  # e.g. sin^2 + cos^2
            coeff *= f ** k
        else:
            out.append((f, k))
    return coeff, out


def determinant_terms(block: sp.Matrix, q, limit: int) -> int:
    """Terms of det(block) expanded as a polynomial in the sines and cosines of ``q`` (and the
    parameters), computed by shared-minor Laplace expansion over polynomials; stops as soon as a
    minor has more than ``limit`` terms and returns that count (so it is cheap when over budget)."""
    s = {x: sp.Symbol(f"_s_{x}") for x in q}
    c = {x: sp.Symbol(f"_c_{x}") for x in q}
    entries = [expand(sp.expand_trig(e)).xreplace({sp.sin(x): s[x] for x in q}).xreplace(
        {sp.cos(x): c[x] for x in q}) for e in block]
    if not any(e.free_symbols for e in entries):  # a constant block: nothing to expand
        return 1
    polys, _ = sp.parallel_poly_from_expr(entries)
    n = block.rows
    minors = {(r,): polys[r * n] for r in range(n)}
    terms = max(len(p.terms()) for p in minors.values())
    for k in range(2, n + 1):
        level = {}
        for rows in combinations(range(n), k):
            total = None
            for i, r in enumerate(rows):
                term = polys[r * n + k - 1] * minors[rows[:i] + rows[i + 1:]]
                term = term if (i + 1 + k) % 2 == 0 else -term
                total = term if total is None else total + term
            level[rows] = total
            terms = max(terms, len(total.terms()))
            if terms > limit:
                return terms
        minors = level
    return terms


def _local_jacobian(robot: Robot) -> sp.Matrix:
    """J at the last frame's origin, rows resolved in frame 3, inlined (not yet compacted)."""
    (transforms,) = memoized(robot, "link_transforms", link_transforms).inlined()
    (jacobians,) = memoized(robot, "link_jacobians", link_jacobians).inlined()
    j = jacobians[30:36, :]
    r3 = transforms[8:11, :3]
    local = sp.zeros(6, 6)
    local[:3, :], local[3:, :] = r3.T * j[:3, :], r3.T * j[3:, :]
    return local


def _over(what: str, limit: int, unit: str, name: str) -> str:
    return f"{what} has more than {limit} {unit} (kinegen.derive.budget.{name})"


def _factorize(robot: Robot) -> Factorization:
    local = _local_jacobian(robot)
    corner = local[:3, 3:]
    if budget.within(corner, budget.FACTOR_EXPANDED) and corner.applyfunc(compact) == sp.zeros(3, 3):
        blocks = [("arm block (rows v, joints 1-3)", local[:3, :3]), ("wrist block (rows w, joints 4-6)", local[3:, 3:])]
        how = "det J = det(arm block) det(wrist block) (spherical wrist), each factored"
    else:  # no spherical wrist (or the corner is too large to tell): the whole 6x6 determinant
        blocks = [("6x6 determinant", local)]
        how = "the 6x6 determinant factored"
    constant, factors, skipped = sp.Integer(1), [], []
    for label, block in blocks:
        if not budget.within(block, budget.FACTOR_EXPANDED):
            skipped.append(_over(f"the {label}'s inlined Jacobian, expanded,", budget.FACTOR_EXPANDED, "terms",
                                 "FACTOR_EXPANDED"))
            continue
        block = block.applyfunc(compact)
        terms = determinant_terms(block, robot.q, budget.FACTOR_TERMS)
        if terms > budget.FACTOR_TERMS:
            skipped.append(_over(f"the {label} expanded in sines and cosines", budget.FACTOR_TERMS, "terms",
                                 "FACTOR_TERMS"))
            continue
        k, fs = _factor_trig(block.det(method="berkowitz"), robot.q)
        constant *= k
        factors += fs
    if skipped:
        return Factorization(constant, tuple(factors), False,
                             "no closed-form factorization within budget: " + "; ".join(skipped))
    return Factorization(constant, tuple(factors), True, how + " within budget")


_FACTORIZATIONS: dict[str, Factorization] = {}


def factorization(robot: Robot) -> Factorization:
    """The factors of det J that fit the budgets, memoized by the model fingerprint."""
    if robot.dof != 6:
        raise ModelError("the Jacobian is not square", source=robot.name, field="joints", value=robot.dof,
                         expected="six joints")
    key = robot.model_fingerprint
    if key not in _FACTORIZATIONS:
        _FACTORIZATIONS[key] = _factorize(robot)
    return _FACTORIZATIONS[key]


def determinant_factors(robot: Robot) -> tuple[sp.Expr, list[tuple[sp.Expr, int]]]:
    """(constant, [(factor, multiplicity)]) with det J = constant * prod factor**multiplicity;
    :class:`kinegen.derive.budget.OverBudget` when no such factorization fits the budgets."""
    f = factorization(robot)
    if not f.complete:
        raise budget.OverBudget(f"det J of '{robot.name}': {f.why}")
    return f.constant, list(f.factors)


def _name(f: sp.Expr, i: int, q) -> str:
    used = {j + 1 for j, x in enumerate(q) if f.has(x)}
    return ("constant" if not used else "wrist" if used <= {4, 5, 6} else "elbow" if used == {3}
            else "shoulder" if used <= {1, 2, 3} and 2 in used else f"factor {i}")


def singularities(robot: Robot) -> Singularities:
    """``kinegen.singularities``: the factors of det J, named by the joints they involve (a PUMA-type
    arm: wrist = joints 4-6 only, elbow = joint 3 only, shoulder = joints 2 and 3). Over budget
    (no special structure), the factors that were cheap and a statement that no closed-form
    factorization was found; ``.kernel`` evaluates det J either way."""
    f = factorization(robot)
    found = [Singularity(_name(e, i, robot.q), e, k) for i, (e, k) in enumerate(f.factors, start=1)]
    kernel = memoized(robot, "jacobian_det", jacobian_det)
    if f.complete:
        statement = f"det J = {sp.sstr(f.constant)} * product of the factors ({f.why})"
    else:
        statement = (f"{f.why}. The factors listed are those of the blocks that fit; the singular "
                     "configurations are the zeros of det J, evaluated by the jacobian_det kernel "
                     f"({kernel.meta['form']}: k.jacobian_det(q)).")
    return Singularities(found, f.complete, statement, kernel)


def factored(robot: Robot, f: Factorization, numeric: bool) -> Kernel:
    """det J as the product of its factors."""
    b = Builder()
    value = sp.sympify(f.constant)
    for e, k in f.factors:
        e = e.xreplace(robot.param_values) if numeric else e
        value = value * b.let(e) ** k
    return optimize(Kernel("jacobian_det", inputs(robot, numeric), (Tensor("det", (1,), (b.let(value),)),),
                           tuple(b.assignments), doc="Determinant of the manipulator Jacobian, factored.",
                           meta={"form": "factored", "why": f.why}))


def jacobian_det(robot: Robot, numeric: bool = False) -> Kernel:
    """det J of the manipulator Jacobian: the product of its factors when the factorization fits
    the budgets, else the straight-line shared-minor expansion (``meta["form"]``, ``meta["why"]``)."""
    f = factorization(robot)
    if f.complete:
        return factored(robot, f, numeric)
    k = straight_line(robot, numeric)
    why = f"{f.why}; Laplace expansion with shared minors of J in frame {k.meta['frame']}"
    return Kernel(k.name, k.inputs, k.outputs, k.assignments, k.doc,
                  meta={**k.meta, "form": "straight-line", "why": why})
