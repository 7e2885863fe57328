"""Holonomic constraints on a point of a serial robot: ``[[constraints]]`` tables of a robot file or
the ``constraints=`` argument of :func:`kinegen.constrained_forward_dynamics` (numbers, checked; a
plane's normal is normalized). The solvers are in :mod:`kinegen.solvers.holonomic`."""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError

MAX_CONSTRAINTS = 64
TYPES = {"plane": "the point stays on the plane n . (p - point) = 0", "point": "the point stays at 'point'"}


@dataclass(frozen=True, eq=False)
class Constraint:
    """One parsed constraint on a point: ``rows`` (k, 3) selects directions of p − c (a plane's unit
    normal, or the identity for a point), ``at`` is "tool" or the name of a point of interest."""
    type: str
    rows: np.ndarray
    target: np.ndarray
    at: str = "tool"


def parse_constraint(spec, where: str = "constraints[0]", source: str | None = None) -> Constraint | Callable:
    """A constraint table (plane or point) checked, or a callable kept as it is."""
    if callable(spec):
        return spec
    if not isinstance(spec, dict):
        raise ModelError(source=source, message="not a constraint table", field=where, value=spec,
                         expected="a table with type = 'plane' or 'point', or a callable f(q, qd) -> (h, A, Adot_qd)")
    unknown = sorted(set(spec) - {"type", "normal", "point", "at"})
    if unknown:
        raise ModelError(source=source, message="unknown key", field=f"{where}.{unknown[0]}", expected="type, normal, point, at")
    ctype = spec.get("type")
    if ctype not in TYPES:
        raise ModelError(source=source, message="unknown constraint type", field=f"{where}.type", value=ctype,
                         expected=" or ".join(repr(t) for t in TYPES))
    target = _vector(spec.get("point", [0, 0, 0]), f"{where}.point", source)
    at = spec.get("at", "tool")
    if not isinstance(at, str):
        raise ModelError(source=source, message="not a point name", field=f"{where}.at", value=at, expected="'tool' or a [[points]] name")
    if ctype == "plane":
        n = _vector(spec.get("normal"), f"{where}.normal", source)
        norm = float(np.linalg.norm(n))
        if not norm > 1e-12:
            raise ModelError(source=source, message="zero plane normal", field=f"{where}.normal", value=spec.get("normal"),
                             expected="a non-zero vector")
        return Constraint("plane", (n / norm)[None, :], target, at)
    if "normal" in spec:
        raise ModelError(source=source, message="a point constraint has no normal", field=f"{where}.normal", expected="only 'point'")
    return Constraint("point", np.eye(3), target, at)


def _vector(raw, where: str, source: str | None = None) -> np.ndarray:
    try:
        v = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        v = None
    if v is None or v.shape != (3,) or not np.isfinite(v).all():
        raise ModelError(source=source, message="not three finite numbers", field=where, value=raw, expected="[x, y, z]")
    return v




def parse_constraints(raw, source: str | None = None) -> tuple[Constraint, ...]:
    """The ``[[constraints]]`` tables of a robot file (at most MAX_CONSTRAINTS)."""
    if not isinstance(raw, list) or len(raw) > MAX_CONSTRAINTS:
        raise ModelError(source=source, message="not an array of at most %d tables" % MAX_CONSTRAINTS,
                         field="constraints", value=raw if not isinstance(raw, list) else len(raw),
                         expected="[[constraints]] tables with type = 'plane' or 'point'")
    out = []
    for i, spec in enumerate(raw):
        if not isinstance(spec, dict):
            raise ModelError(source=source, message="not a table", field=f"constraints[{i}]", value=spec,
                             expected="a [[constraints]] table")
        out.append(parse_constraint(spec, f"constraints[{i}]", source))
    return tuple(out)
