"""Planar parallel manipulators of identical RRR legs (robot-file kind ``planar-parallel``).

Leg k: base pivot A_k, actuated joint 1 at A_k (absolute angle θ_k), proximal link of length L1 to
the elbow E_k, passive joint 2, distal link of length L2 to the platform vertex V_k, passive joint 3.
The platform (an equilateral triangle, COM at its centroid P, orientation φ) has vertex k at
P + r (cos(φ + α_k), sin(φ + α_k)), r = side/√3. Link COMs at mid-length.
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from functools import cached_property
import numpy as np
import sympy as sp

from ..errors import ModelError
from ..model.expr import ExprError, check_identifier, evaluate, parse_value

KIND = "planar-parallel"
TOP = {"kind", "name", "description", "gravity", "base", "proximal", "distal", "platform", "attach", "motion"}


@dataclass(frozen=True)
class Link:
    length: sp.Expr
    mass: sp.Expr
    inertia: sp.Expr  # about the COM, normal to the plane


@dataclass(frozen=True, eq=False)
class PlanarParallel:
    name: str
    description: str
    gravity: tuple[sp.Expr, sp.Expr]
    base: tuple[tuple[sp.Expr, sp.Expr], ...]
    proximal: Link
    distal: Link
    side: sp.Expr
    platform_mass: sp.Expr
    platform_inertia: sp.Expr
    attach: tuple[sp.Expr, ...]
    theta0: tuple[sp.Expr, ...]
    amplitude: tuple[float, ...]
    period: float
    pose0: tuple[float, float, float]
    source: str = "<string>"
    text: str = field(default="", repr=False)

    kind = KIND
    dof = 3
    length_unit = "m"
    parameters: tuple = ()  # geometry and inertia are baked into the kernels

    @property
    def legs(self) -> int:
        return len(self.base)

    @cached_property
    def fingerprint(self) -> str:
        """Everything that determines the generated files, the description (header text) included."""
        return hashlib.sha256(repr((self.model_fingerprint, self.name, self.description)).encode()).hexdigest()[:16]

    @cached_property
    def model_fingerprint(self) -> str:
        """What determines the kernels' arithmetic: derivations are memoized by it."""
        canon = (KIND, self.gravity, self.base, self.proximal, self.distal, self.side,
                 self.platform_mass, self.platform_inertia, self.attach)
        return hashlib.sha256(repr(canon).encode()).hexdigest()[:16]

    @cached_property
    def numbers(self) -> dict:
        """Float values of the geometry and inertia, for the numeric code."""
        f = lambda e: float(sp.sympify(e).evalf(17))
        return {"base": np.array([[f(x), f(y)] for x, y in self.base]), "L1": f(self.proximal.length),
                "L2": f(self.distal.length), "m1": f(self.proximal.mass), "m2": f(self.distal.mass),
                "I1": f(self.proximal.inertia), "I2": f(self.distal.inertia), "r": f(self.side) / np.sqrt(3),
                "mp": f(self.platform_mass), "Ip": f(self.platform_inertia),
                "attach": np.array([f(a) for a in self.attach]), "gravity": np.array([f(g) for g in self.gravity]),
                "theta0": np.array([f(t) for t in self.theta0])}


def parse_planar(data: dict, text: str, source: str) -> PlanarParallel:
    def fail(message, fld=None, value=None, expected=None):
        return ModelError(message, source=source, field=fld, value=value, expected=expected)

    for key in sorted(set(data) - TOP):
        raise fail("unknown key", key, expected="one of " + ", ".join(sorted(TOP)))
    name = data.get("name")
    if name is None or check_identifier(name):
        raise fail("missing or invalid name", "name", name, "a C identifier")

    def val(raw, fld, positive=False, nonneg=False):
        try:
            v = parse_value(raw, {})
            number = evaluate(v)  # a finite real float, bounded
        except ExprError as exc:
            raise fail(exc.reason, fld, raw, exc.expected) from None
        if positive and not number > 0:
            raise fail("must be positive", fld, raw, "a value > 0")
        if nonneg and number < 0:
            raise fail("must not be negative", fld, raw, "a value >= 0")
        return v

    def vec(raw, n, fld):
        if not isinstance(raw, list) or len(raw) != n:
            raise fail("wrong length" if isinstance(raw, list) else "not a list", fld, raw, f"a list of {n} values")
        return tuple(val(v, f"{fld}[{i}]") for i, v in enumerate(raw))

    def link(key):
        raw = data.get(key)
        if not isinstance(raw, dict) or set(raw) != {"length", "mass", "inertia"}:
            raise fail("missing or incomplete link table", key, raw, "{ length, mass, inertia }")
        return Link(val(raw["length"], f"{key}.length", positive=True), val(raw["mass"], f"{key}.mass", nonneg=True),
                    val(raw["inertia"], f"{key}.inertia", nonneg=True))

    base_raw = data.get("base")
    if not isinstance(base_raw, list) or len(base_raw) != 3:
        raise fail("a 3-RRR manipulator has three base pivots", "base", base_raw, "three [x, y] pairs")
    base = tuple(vec(b, 2, f"base[{i}]") for i, b in enumerate(base_raw))
    plat = data.get("platform")
    if not isinstance(plat, dict) or set(plat) != {"side", "mass", "inertia"}:
        raise fail("missing or incomplete platform table", "platform", plat, "{ side, mass, inertia }")
    motion = data.get("motion", {})
    if not isinstance(motion, dict) or set(motion) - {"theta0", "amplitude", "period", "pose0"}:
        raise fail("bad motion table", "motion", motion, "theta0, amplitude, period, pose0")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise fail("not a string", "description", description, "a string")
    period = float(val(motion.get("period", 3), "motion.period", positive=True))
    return PlanarParallel(
        name=name, description=description, gravity=vec(data.get("gravity", [0, -9.81]), 2, "gravity"),
        base=base, proximal=link("proximal"), distal=link("distal"),
        side=val(plat["side"], "platform.side", positive=True), platform_mass=val(plat["mass"], "platform.mass", nonneg=True),
        platform_inertia=val(plat["inertia"], "platform.inertia", nonneg=True),
        attach=vec(data.get("attach", ["7*pi/6", "11*pi/6", "pi/2"]), 3, "attach"),
        theta0=vec(motion.get("theta0", [0, 0, 0]), 3, "motion.theta0"),
        amplitude=tuple(float(v) for v in vec(motion.get("amplitude", [0, 0, 0]), 3, "motion.amplitude")),
        period=period, pose0=tuple(float(v) for v in vec(motion.get("pose0", [0, 0, 0]), 3, "motion.pose0")),
        source=source, text=text)
