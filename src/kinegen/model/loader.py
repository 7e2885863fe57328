"""Read a robot file (TOML) into a validated :class:`Robot`; every error is a ModelError with its place."""
from __future__ import annotations

import importlib.resources
import os
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import sympy as sp

from ..errors import ModelError
from .expr import JOINT_VARIABLE, RESERVED, ExprError, check_identifier, parse_value
from .general import convert, unit_axis
from .types import CONVENTIONS, JOINT_TYPES, Drive, Frame, Inertia, Joint, Parameter, Point, Robot

TOP_KEYS = {"name", "description", "convention", "gravity", "parameters", "joints", "base", "tool",
            "points", "length_unit"}
JOINT_KEYS = {"type", "name", "alpha", "a", "d", "theta", "offset", "mass", "com", "inertia",
              "motor_inertia", "gear_ratio", "viscous", "coulomb", "limits"}
PS_KEYS = (JOINT_KEYS - {"alpha", "a", "d", "theta"}) | {"xyz", "rpy"}
URDF_KEYS = PS_KEYS | {"axis"}
LENGTH_UNITS = ("m", "cm", "mm", "in", "ft")
MAX_FILE = 1 << 20


def builtin_names(kind: str | None = None) -> list[str]:
    """Names of the robot files shipped with kinegen; ``kind`` filters: "serial" (DH, Paul–Schaffa
    and URDF arms), "gough-stewart" or "planar-parallel"."""
    folder = importlib.resources.files("kinegen.robots")
    names = sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))
    if kind is None:
        return names
    file_kind = lambda n: tomllib.loads((folder / f"{n}.toml").read_text(encoding="utf-8")).get("kind", "serial")
    serial = ("serial", "urdf")
    return [n for n in names if file_kind(n) == kind or (kind == "serial" and file_kind(n) in serial)]


def load_robot(name_or_path: str | os.PathLike, **urdf_options) -> Robot:
    """``kinegen.robot``: a built-in robot by name, or a robot file (TOML, or URDF with ``base``,
    ``tip`` and the other options of :func:`kinegen.model.urdf.load_urdf`) by path."""
    text_name = str(name_or_path)
    path = Path(text_name)
    if path.suffix.lower() == ".urdf" or text_name.lstrip().startswith("<"):
        from .urdf import load_urdf
        return load_urdf(name_or_path, **urdf_options)
    if urdf_options:
        raise TypeError(f"options {sorted(urdf_options)} apply to URDF files only")
    if text_name in builtin_names():
        resource = importlib.resources.files("kinegen.robots") / f"{text_name}.toml"
        return parse_robot(resource.read_text(encoding="utf-8"), source=f"<builtin {text_name}>",
                           folder=importlib.resources.files("kinegen.robots"))
    if not path.suffix and not path.exists():
        raise ModelError(f"no built-in robot or file named '{text_name}'",
                         expected="one of " + ", ".join(builtin_names()) + ", or a path to a .toml file")
    try:
        size = path.stat().st_size
        if size > MAX_FILE:
            raise ModelError(f"file is {size} bytes", source=str(path), expected=f"at most {MAX_FILE} bytes")
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ModelError(f"cannot read robot file: {exc.strerror or exc}", source=str(path)) from None
    except UnicodeDecodeError:
        raise ModelError("robot file is not UTF-8 text", source=str(path)) from None
    return parse_robot(text, source=str(path), folder=path.parent)


URDF_WRAPPER_KEYS = {"kind", "name", "description", "urdf", "base", "tip", "snap_tol", "missing_inertial", "gravity"}


def parse_robot(text: str, source: str = "<string>", folder=None) -> Robot:
    """Parse and validate the text of a robot file (``folder``: where a ``kind = "urdf"`` file's
    ``urdf`` path is resolved)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(f"not valid TOML: {exc}", source=source) from None
    kind = data.get("kind", "serial")
    if kind == "gough-stewart":
        from ..stewart.model import parse_platform
        return parse_platform(data, text, source)
    if kind == "urdf":
        return _urdf_wrapper(data, source, folder)
    if kind == "planar-parallel":
        from ..denoc.model import parse_planar
        return parse_planar(data, text, source)
    if kind != "serial":
        raise ModelError("unknown robot kind", source=source, field="kind", value=kind,
                         expected="'serial' (the default), 'urdf', 'gough-stewart' or 'planar-parallel'")
    data = {k: v for k, v in data.items() if k != "kind"}
    return _Reader(source).robot(data, text)


class _Reader:
    def __init__(self, source: str):
        self.source = source
        self.symbols: dict[str, sp.Symbol] = {}
        self.defaults: dict[sp.Symbol, sp.Expr] = {}

    # -- helpers -------------------------------------------------------------------------------
    def fail(self, message: str, *, joint: int | None = None, field: str | None = None,
             value: Any = None, expected: str | None = None) -> ModelError:
        return ModelError(message, source=self.source, joint=joint, field=field, value=value,
                          expected=expected)

    def unknown_keys(self, table: dict, allowed: set, joint: int | None = None, where: str = "") -> None:
        for key in sorted(set(table) - allowed):
            raise self.fail(f"unknown key{' in ' + where if where else ''}", joint=joint, field=key,
                            expected="one of " + ", ".join(sorted(allowed)))

    def value(self, raw: Any, *, joint: int | None = None, field: str) -> sp.Expr:
        try:
            return parse_value(raw, self.symbols)
        except ExprError as exc:
            raise self.fail(exc.reason, joint=joint, field=field, value=raw, expected=exc.expected) from None

    def numeric(self, expr: sp.Expr) -> float:
        return float(expr.xreplace(self.defaults).evalf())

    def vector(self, raw: Any, n: int, *, joint: int | None = None, field: str) -> tuple[sp.Expr, ...]:
        if not isinstance(raw, list) or len(raw) != n:
            raise self.fail("wrong length" if isinstance(raw, list) else "not a list", joint=joint,
                            field=field, value=raw, expected=f"a list of {n} values")
        return tuple(self.value(v, joint=joint, field=f"{field}[{i}]") for i, v in enumerate(raw))

    # -- sections ------------------------------------------------------------------------------
    def robot(self, data: dict, text: str) -> Robot:
        self.unknown_keys(data, TOP_KEYS)
        name = data.get("name")
        if name is None:
            raise self.fail("missing field", field="name", expected="a robot name")
        why = check_identifier(name)
        if why:
            raise self.fail(f"robot name is {why}", field="name", value=name,
                            expected="a C identifier [A-Za-z_][A-Za-z0-9_]*, not a keyword")
        description = data.get("description", "")
        if not isinstance(description, str):
            raise self.fail("not a string", field="description", value=description, expected="a string")
        convention = data.get("convention", "standard")
        if convention not in CONVENTIONS:
            raise self.fail("unknown convention", field="convention", value=convention,
                            expected=" or ".join(repr(c) for c in CONVENTIONS))
        unit = data.get("length_unit", "m")
        if unit not in LENGTH_UNITS:
            raise self.fail("unknown length unit", field="length_unit", value=unit,
                            expected="one of " + ", ".join(LENGTH_UNITS))
        parameters = self.parameters(data.get("parameters", {}))
        gravity = self.vector(data.get("gravity", [0, 0, -9.81]), 3, field="gravity")
        joints_raw = data.get("joints")
        if not isinstance(joints_raw, list) or not joints_raw:
            raise self.fail("missing or empty", field="joints", value=joints_raw,
                            expected="one [[joints]] table per joint, base to tip")
        self.convention = convention
        joints = tuple(self.joint(i + 1, raw) for i, raw in enumerate(joints_raw))
        base = self.frame(data["base"], "base") if "base" in data else None
        tool = self.frame(data["tool"], "tool") if "tool" in data else None
        points = self.points(data.get("points", []), len(joints))
        notes, frames = (), ()
        if convention == "urdf":  # general placements: the same chain with joint axes along z
            axes = [self.axis(raw, i + 1) for i, raw in enumerate(joints_raw)]
            joints, tool, points, frames = convert(joints, axes, tool, points)
            convention = "paul-schaffa"
            notes = ("convention urdf: link frames are the joint-axis frames C_k R_k (z along each axis)",)
        return Robot(name=name, description=description, convention=convention, gravity=gravity,
                     parameters=parameters, joints=joints, base=base, tool=tool, points=points,
                     length_unit=unit, source=self.source, text=text, notes=notes, axis_frames=frames)

    def axis(self, raw: dict, index: int) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
        """The unit joint axis of a ``urdf``-convention joint (default z), normalized exactly."""
        v = self.vector(raw.get("axis", [0, 0, 1]), 3, joint=index, field="axis")
        a = unit_axis(v)
        if a is None:
            raise self.fail("zero joint axis", joint=index, field="axis", value=raw.get("axis"),
                            expected="a non-zero vector")
        return a

    def parameters(self, table: Any) -> tuple[Parameter, ...]:
        if not isinstance(table, dict):
            raise self.fail("not a table", field="parameters", value=table, expected="name = value pairs")
        out = []
        for name, raw in table.items():
            why = check_identifier(name)
            if why is None and (name in RESERVED or JOINT_VARIABLE.match(name)):
                why = "reserved (pi, function names, joint variables q1.., qd1.., qdd1..)"
            if why:
                raise self.fail(f"parameter name is {why}", field=f"parameters.{name}", value=name,
                                expected="a C identifier that is not a keyword or reserved name")
            expr = self.value(raw, field=f"parameters.{name}")
            if expr.free_symbols:
                raise self.fail("a parameter's value must be a constant", field=f"parameters.{name}",
                                value=raw, expected="a number or an expression without names")
            symbol = sp.Symbol(name, real=True)
            self.symbols[name] = symbol
            self.defaults[symbol] = expr
            out.append(Parameter(name, symbol, expr))
        return tuple(out)

    def joint(self, index: int, raw: Any) -> Joint:
        if not isinstance(raw, dict):
            raise self.fail("not a table", joint=index, value=raw, expected="a [[joints]] table")
        paul_schaffa = self.convention in ("paul-schaffa", "urdf")
        self.unknown_keys(raw, URDF_KEYS if self.convention == "urdf" else PS_KEYS if paul_schaffa else JOINT_KEYS,
                          joint=index)
        jtype = raw.get("type")
        if jtype is None:
            raise self.fail("missing field", joint=index, field="type", expected="'R' or 'P'")
        if jtype not in JOINT_TYPES:
            raise self.fail("unknown joint type", joint=index, field="type", value=jtype,
                            expected="'R' (revolute) or 'P' (prismatic)")
        if paul_schaffa:
            return self.common(index, raw, jtype, sp.Integer(0), sp.Integer(0), sp.Integer(0),
                               sp.Integer(0), self.frame({k: raw[k] for k in ("xyz", "rpy") if k in raw},
                                                         "", joint=index))
        for key in ("alpha", "a"):
            if key not in raw:
                raise self.fail("missing field", joint=index, field=key, expected="a number or expression")
        if jtype == "R" and "d" not in raw:
            raise self.fail("missing field", joint=index, field="d", expected="a number or expression")
        if jtype == "R" and "theta" in raw:
            raise self.fail("theta is the joint variable of an R joint", joint=index, field="theta",
                            value=raw["theta"], expected="'offset' for a constant added to q")
        if jtype == "P" and "d" in raw:
            raise self.fail("d is the joint variable of a P joint", joint=index, field="d",
                            value=raw["d"], expected="'offset' for a constant added to q")
        val = lambda key, default=0: self.value(raw.get(key, default), joint=index, field=key)
        return self.common(index, raw, jtype, val("alpha"), val("a"),
                           val("d") if jtype == "R" else sp.Integer(0),
                           val("theta") if jtype == "P" else sp.Integer(0), None)

    def common(self, index: int, raw: dict, jtype: str, alpha, a, d, theta, placement) -> Joint:
        """Fields every convention shares: name, offset, inertial and drive data, limits."""
        name = raw.get("name", f"joint{index}")
        if check_identifier(name):
            raise self.fail("joint name is not an identifier", joint=index, field="name", value=name,
                            expected="[A-Za-z_][A-Za-z0-9_]*")
        val = lambda key, default=0: self.value(raw.get(key, default), joint=index, field=key)
        inertia = self.inertia(raw, index)
        drive = None
        if any(k in raw for k in ("motor_inertia", "gear_ratio", "viscous", "coulomb")):
            coulomb = self.vector(raw.get("coulomb", [0, 0]), 2, joint=index, field="coulomb")
            drive = Drive(val("motor_inertia"), val("gear_ratio", 1), val("viscous"), coulomb)
            for key, expr in (("motor_inertia", drive.motor_inertia), ("viscous", drive.viscous)):
                if self.numeric(expr) < 0:
                    raise self.fail("must not be negative", joint=index, field=key, value=raw.get(key),
                                    expected="a value >= 0")
        limits = None
        if "limits" in raw:
            limits = self.vector(raw["limits"], 2, joint=index, field="limits")
            if not self.numeric(limits[0]) < self.numeric(limits[1]):
                raise self.fail("lower limit not below upper limit", joint=index, field="limits",
                                value=raw["limits"], expected="[lower, upper] with lower < upper")
        return Joint(index=index, type=jtype, alpha=alpha, a=a, d=d, theta=theta,
                     offset=val("offset"), name=name, inertia=inertia, drive=drive, limits=limits,
                     placement=placement)

    def inertia(self, raw: dict, index: int) -> Inertia:
        mass = self.value(raw.get("mass", 0), joint=index, field="mass")
        if self.numeric(mass) < 0:
            raise self.fail("mass must not be negative", joint=index, field="mass", value=raw.get("mass"),
                            expected="a mass >= 0")
        com = self.vector(raw.get("com", [0, 0, 0]), 3, joint=index, field="com")
        spec = raw.get("inertia", [0, 0, 0, 0, 0, 0])
        if isinstance(spec, list) and len(spec) == 3 and all(isinstance(r, list) for r in spec):
            rows = [self.vector(r, 3, joint=index, field=f"inertia[{i}]") for i, r in enumerate(spec)]
            for i, j in ((0, 1), (0, 2), (1, 2)):
                if sp.simplify(rows[i][j] - rows[j][i]) != 0:
                    raise self.fail("inertia matrix is not symmetric", joint=index, field="inertia",
                                    value=spec, expected=f"I[{i}][{j}] == I[{j}][{i}]")
            six = (rows[0][0], rows[1][1], rows[2][2], rows[0][1], rows[0][2], rows[1][2])
        else:
            six = self.vector(spec, 6, joint=index, field="inertia")
        matrix = np.array(Inertia(mass, com, six).matrix().xreplace(self.defaults).evalf().tolist(), dtype=float)
        eig = np.linalg.eigvalsh(matrix)
        if eig.min() < -1e-12 * max(1.0, float(np.abs(eig).max())):
            raise self.fail("inertia is not positive semi-definite", joint=index, field="inertia",
                            value=spec, expected="principal moments >= 0 "
                                                 "(order Ixx, Iyy, Izz, Ixy, Ixz, Iyz about the COM)")
        return Inertia(mass, com, six)

    def frame(self, raw: Any, where: str, joint: int | None = None) -> Frame:
        """xyz and rpy of a constant frame; ``where`` prefixes the field names ('' inside a joint)."""
        if not isinstance(raw, dict):
            raise self.fail("not a table", field=where, value=raw, expected="a table with xyz and rpy")
        self.unknown_keys(raw, {"xyz", "rpy"}, where=where)
        prefix = f"{where}." if where else ""
        xyz = self.vector(raw.get("xyz", [0, 0, 0]), 3, joint=joint, field=f"{prefix}xyz")
        rpy = self.vector(raw.get("rpy", [0, 0, 0]), 3, joint=joint, field=f"{prefix}rpy")
        return Frame(xyz, rpy)

    def points(self, raw: Any, dof: int) -> tuple[Point, ...]:
        if not isinstance(raw, list):
            raise self.fail("not an array of tables", field="points", value=raw, expected="[[points]] tables")
        out, names = [], set()
        for i, item in enumerate(raw):
            if not isinstance(item, dict):
                raise self.fail("not a table", field=f"points[{i}]", value=item, expected="a [[points]] table")
            self.unknown_keys(item, {"name", "link", "xyz"}, where=f"points[{i}]")
            name = item.get("name", f"p{i + 1}")
            if check_identifier(name) or name in names:
                raise self.fail("point name is not a unique identifier", field=f"points[{i}].name",
                                value=name, expected="a unique [A-Za-z_][A-Za-z0-9_]* name")
            names.add(name)
            link = item.get("link")
            if not isinstance(link, int) or isinstance(link, bool) or not 0 <= link <= dof:
                raise self.fail("no such link", field=f"points[{i}].link", value=link,
                                expected=f"an integer link index 0..{dof} (0 is the base)")
            out.append(Point(name, link, self.vector(item.get("xyz", [0, 0, 0]), 3, field=f"points[{i}].xyz")))
        return tuple(out)


def _urdf_wrapper(data: dict, source: str, folder) -> Robot:
    """``kind = "urdf"``: a URDF file beside this one, the chain's base and tip, import options."""
    from dataclasses import replace

    from .urdf import load_urdf
    for key in sorted(set(data) - URDF_WRAPPER_KEYS):
        raise ModelError("unknown key", source=source, field=key, expected="one of " + ", ".join(sorted(URDF_WRAPPER_KEYS)))
    rel = data.get("urdf")
    if not isinstance(rel, str) or not rel or Path(rel).is_absolute() or ".." in Path(rel).parts:
        raise ModelError("missing or unsafe URDF path", source=source, field="urdf", value=rel,
                         expected="a relative path inside the robot file's folder")
    if folder is None:
        raise ModelError("a kind = 'urdf' robot file needs a folder to find its URDF in", source=source, field="urdf")
    opts = {k: data[k] for k in ("base", "tip", "snap_tol", "missing_inertial", "gravity") if k in data}
    target = folder / rel
    try:
        urdf_text = target.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ModelError(f"cannot read the URDF file: {exc}", source=source, field="urdf", value=rel) from None
    robot = load_urdf(urdf_text, **opts, name=data.get("name"), source=f"{source}: {rel}")
    if "description" in data:
        robot = replace(robot, description=str(data["description"]))
    return replace(robot, source=source)
