"""The manipulator Jacobian's determinant in factored closed form, and the singular sets it gives.

det J does not depend on the reference point (moving it multiplies J by a unimodular block matrix)
nor on the frame its rows are resolved in (rotations have determinant 1). So J is taken at the
origin of the last frame and resolved in frame 3: for a 6R arm with a spherical wrist its upper
right 3x3 block vanishes and det J = det(arm block) * det(wrist block). Each determinant is
expanded into sines and cosines of the joint angles, factored as a polynomial in them, and each
factor folded back with the angle-sum identities.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..errors import ModelError
from ..ir import Builder, Kernel, Tensor, optimize
from ..model import Robot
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


def _factor_trig(e: sp.Expr, q) -> tuple[sp.Expr, list[tuple[sp.Expr, int]]]:
    e = sp.expand(sp.expand_trig(e))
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


def determinant_factors(robot: Robot) -> tuple[sp.Expr, list[tuple[sp.Expr, int]]]:
    """(constant, [(factor, multiplicity)]) with det J = constant * prod factor**multiplicity."""
    if robot.dof != 6:
        raise ModelError("the Jacobian is not square", source=robot.name, field="joints", value=robot.dof,
                         expected="six joints")
    (transforms,) = memoized(robot, "link_transforms", link_transforms).inlined()
    (jacobians,) = memoized(robot, "link_jacobians", link_jacobians).inlined()
    j = jacobians[30:36, :]
    r3 = transforms[8:11, :3]
    local = sp.zeros(6, 6)
    local[:3, :], local[3:, :] = r3.T * j[:3, :], r3.T * j[3:, :]
    local = local.applyfunc(compact)
    if local[:3, 3:] == sp.zeros(3, 3):
        blocks = [local[:3, :3], local[3:, 3:]]
    else:  # no spherical wrist: the whole 6x6 determinant
        blocks = [local]
    constant, factors = sp.Integer(1), []
    for block in blocks:
        k, fs = _factor_trig(block.det(method="berkowitz"), robot.q)
        constant *= k
        factors += fs
    return constant, factors


def singularities(robot: Robot) -> list[Singularity]:
    """``kinegen.singularities``: the factors of det J, named by the joints they involve (a PUMA-type
    arm: wrist = joints 4-6 only, elbow = joint 3 only, shoulder = joints 2 and 3)."""
    _, factors = determinant_factors(robot)
    q = robot.q
    out = []
    for i, (f, k) in enumerate(factors, start=1):
        used = {j + 1 for j, x in enumerate(q) if f.has(x)}
        name = ("constant" if not used else "wrist" if used <= {4, 5, 6} else "elbow" if used == {3}
                else "shoulder" if used <= {1, 2, 3} and 2 in used else f"factor {i}")
        out.append(Singularity(name, f, k))
    return out


def jacobian_det(robot: Robot, numeric: bool = False) -> Kernel:
    """det J of the manipulator Jacobian at the tool point, from its factors."""
    constant, factors = determinant_factors(robot)
    b = Builder()
    value = sp.Integer(constant)
    for f, k in factors:
        f = f.xreplace(robot.param_values) if numeric else f
        value = value * b.let(f) ** k
    return optimize(Kernel("jacobian_det", inputs(robot, numeric), (Tensor("det", (1,), (b.let(value),)),),
                           tuple(b.assignments), doc="Determinant of the manipulator Jacobian, factored."))
