"""Gough–Stewart platforms (Merlet's SSM and TSSM): the robot-file kind ``gough-stewart``.

A platform is six legs, leg i joining the base point A_i (base frame) to the platform point B_i
(platform frame, the frame of C). Legs whose platform points coincide form a pair; a platform
with three pairs is a 3-6 platform (Merlet's TSSM, a triangular plate), else a 6-6 (SSM).
Orientation is given by the Euler angles (ψ, θ, φ) of the paper, R = Rz(ψ) Rx(θ) Rz(φ).
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
import sympy as sp

from ..errors import ModelError
from ..model.expr import ExprError, check_identifier, evaluate, parse_value
from ..model.types import LENGTH_UNITS

KIND = "gough-stewart"
TOP_KEYS = {"kind", "name", "description", "length_unit", "euler", "leg_limits", "nominal_kinematic",
            "nominal_euler", "legs", "notes"}
LEG_KEYS = {"base", "platform"}
EULER = ("zxz",)


@dataclass(frozen=True, eq=False)
class Platform:
    """A Gough–Stewart platform: base points A (6, 3), platform points B (6, 3), leg limits."""
    name: str
    description: str
    length_unit: str
    base_exact: tuple[tuple[sp.Expr, ...], ...]
    platform_exact: tuple[tuple[sp.Expr, ...], ...]
    leg_limits: tuple[float, float]
    nominal_kinematic: tuple[float, ...]   # x, y, z (length unit), ψ, θ, φ (degrees)
    nominal_euler: tuple[float, ...]
    euler: str = "zxz"
    notes: str = ""
    source: str = "<string>"
    text: str = field(default="", repr=False)

    kind = KIND
    dof = 6
    parameters: tuple = ()  # geometry is baked into the kernels: no run-time parameters

    @cached_property
    def base(self) -> np.ndarray:
        """A_i in the base frame, (6, 3)."""
        return np.array([[float(v) for v in row] for row in self.base_exact])

    @cached_property
    def platform(self) -> np.ndarray:
        """B_i in the platform frame (relative to C), (6, 3)."""
        return np.array([[float(v) for v in row] for row in self.platform_exact])

    @cached_property
    def pairs(self) -> tuple[tuple[int, int], ...] | None:
        """The three leg pairs sharing a platform point (0-based), or None for a 6-6 platform."""
        groups: list[list[int]] = []
        for i, b in enumerate(self.platform_exact):
            for g in groups:
                if self.platform_exact[g[0]] == b:
                    g.append(i)
                    break
            else:
                groups.append([i])
        if len(groups) == 3 and all(len(g) == 2 for g in groups):
            return tuple((g[0], g[1]) for g in groups)
        return None

    @property
    def architecture(self) -> str:
        return "3-6 (TSSM)" if self.pairs else "6-6 (SSM)"

    @cached_property
    def fingerprint(self) -> str:
        """Everything that determines the generated files (the header's description and unit included)
        and the solvers' results (the nominal poses of the constant-Jacobian schemes)."""
        canon = (self.model_fingerprint, self.name, self.description, self.length_unit, self.nominal_kinematic,
                 self.nominal_euler)
        return hashlib.sha256(repr(canon).encode()).hexdigest()[:16]

    @cached_property
    def model_fingerprint(self) -> str:
        """What determines the kernels' arithmetic: derivations are memoized by it."""
        canon = (KIND, self.base_exact, self.platform_exact, self.leg_limits, self.euler)
        return hashlib.sha256(repr(canon).encode()).hexdigest()[:16]


def parse_platform(data: dict, text: str, source: str) -> Platform:
    """Validate a parsed ``kind = "gough-stewart"`` robot file."""
    def fail(message: str, field: str | None = None, value: Any = None, expected: str | None = None,
             leg: int | None = None) -> ModelError:
        return ModelError(message, source=source, field=f"legs[{leg}].{field}" if leg is not None else field,
                          value=value, expected=expected)

    for key in sorted(set(data) - TOP_KEYS):
        raise fail("unknown key", key, expected="one of " + ", ".join(sorted(TOP_KEYS)))
    name = data.get("name")
    if name is None:
        raise fail("missing field", "name", expected="a robot name")
    why = check_identifier(name)
    if why:
        raise fail(f"robot name is {why}", "name", name, "a C identifier [A-Za-z_][A-Za-z0-9_]*")
    description = data.get("description", "")
    notes = data.get("notes", "")
    for key, v in (("description", description), ("notes", notes)):
        if not isinstance(v, str):
            raise fail("not a string", key, v, "a string")
    unit = data.get("length_unit", "m")
    if not isinstance(unit, str) or unit not in LENGTH_UNITS:
        raise fail("unknown length unit", "length_unit", unit, "one of " + ", ".join(LENGTH_UNITS))
    euler = data.get("euler", "zxz")
    if not isinstance(euler, str) or euler not in EULER:
        raise fail("unsupported Euler convention", "euler", euler, " or ".join(map(repr, EULER)))

    def number(raw: Any, field: str, leg: int | None = None) -> sp.Expr:
        """An exact constant that evaluates to a finite real number (bounded by parse_value)."""
        try:
            v = parse_value(raw, {})
            evaluate(v)
        except ExprError as exc:
            raise fail(exc.reason, field, raw, exc.expected, leg) from None
        return v

    def vector(raw: Any, n: int, field: str, leg: int | None = None) -> tuple[sp.Expr, ...]:
        if not isinstance(raw, list) or len(raw) != n:
            raise fail("wrong length" if isinstance(raw, list) else "not a list", field, raw,
                       f"a list of {n} numbers", leg)
        return tuple(number(v, f"{field}[{i}]", leg) for i, v in enumerate(raw))

    legs = data.get("legs")
    if not isinstance(legs, list) or len(legs) != 6:
        raise fail("a Gough–Stewart platform has six legs", "legs",
                   len(legs) if isinstance(legs, list) else legs, "six [[legs]] tables")
    base, plat = [], []
    for i, leg in enumerate(legs):
        if not isinstance(leg, dict):
            raise fail("not a table", "legs", leg, "a [[legs]] table with base and platform", None)
        for key in sorted(set(leg) - LEG_KEYS):
            raise fail("unknown key", key, None, "base or platform", i + 1)
        for key in ("base", "platform"):
            if key not in leg:
                raise fail("missing field", key, None, "a list of 3 numbers", i + 1)
        base.append(vector(leg["base"], 3, "base", i + 1))
        plat.append(vector(leg["platform"], 3, "platform", i + 1))
    for i in range(6):
        for j in range(i):
            if base[i] == base[j]:
                raise fail(f"legs {j + 1} and {i + 1} share a base point", "base", list(map(float, base[i])),
                           "six distinct base points", i + 1)
    limits = _leg_limits(data.get("leg_limits", [0, float("inf")]))
    if limits is None:
        raise fail("bad leg-length limits", "leg_limits", data.get("leg_limits"), "[min, max] with 0 <= min < max")
    nominal = {}
    for key, default in (("nominal_kinematic", None), ("nominal_euler", None)):
        raw = data.get(key)
        if raw is None:
            raise fail("missing field", key, expected="[x, y, z, psi, theta, phi] (length unit, degrees)")
        nominal[key] = tuple(float(v) for v in vector(raw, 6, key))
    p = Platform(name=name, description=description, length_unit=unit, base_exact=tuple(base),
                 platform_exact=tuple(plat), leg_limits=limits,
                 nominal_kinematic=nominal["nominal_kinematic"], nominal_euler=nominal["nominal_euler"],
                 euler=euler, notes=notes, source=source, text=text)
    pl = p.platform
    if np.linalg.matrix_rank(pl - pl.mean(axis=0), tol=1e-9 * (1 + np.abs(pl).max())) < 2:
        raise fail("platform points are collinear", "legs", None, "a platform spanning a plane")
    return p


def _leg_limits(raw: Any) -> tuple[float, float] | None:
    """[min, max] TOML numbers (max may be inf) as floats with 0 <= min < max, else None."""
    if not isinstance(raw, list) or len(raw) != 2:
        return None
    if any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in raw):
        return None
    try:
        lo, hi = float(raw[0]), float(raw[1])
    except OverflowError:  # an integer beyond the range of doubles
        return None
    return (lo, hi) if 0 <= lo < hi else None
