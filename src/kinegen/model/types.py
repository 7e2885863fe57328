"""Frozen dataclasses of a parsed robot. Values are exact SymPy expressions over parameter symbols."""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field, replace
from functools import cached_property

import sympy as sp

CONVENTIONS = ("standard", "modified", "paul-schaffa", "urdf", "poe")  # urdf and poe are stored as paul-schaffa
JOINT_TYPES = ("R", "P")
LENGTH_UNITS = ("m", "cm", "mm", "in", "ft")  # of every robot kind


@dataclass(frozen=True)
class Parameter:
    """A named constant of the robot file; kernels take it at run time in ``params`` (symbolic mode)."""
    name: str
    symbol: sp.Symbol
    value: sp.Expr  # default value, exact


@dataclass(frozen=True)
class Inertia:
    """Link inertial data in the link frame: mass, centre of mass, inertia about the COM."""
    mass: sp.Expr = sp.Integer(0)
    com: tuple[sp.Expr, sp.Expr, sp.Expr] = (sp.Integer(0),) * 3
    inertia: tuple[sp.Expr, ...] = (sp.Integer(0),) * 6  # Ixx, Iyy, Izz, Ixy, Ixz, Iyz

    def matrix(self) -> sp.Matrix:
        ixx, iyy, izz, ixy, ixz, iyz = self.inertia
        return sp.Matrix([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


@dataclass(frozen=True)
class Drive:
    """Actuator data of one joint (all optional, zero when absent)."""
    motor_inertia: sp.Expr = sp.Integer(0)
    gear_ratio: sp.Expr = sp.Integer(1)
    viscous: sp.Expr = sp.Integer(0)
    coulomb: tuple[sp.Expr, sp.Expr] = (sp.Integer(0), sp.Integer(0))  # (positive, negative direction)


# the identification model's friction and drive parameters per joint, in column order (Khalil &
# Dombre 2002, Sec. 9.3): drive inertia Ia (G^2 Jm), viscous Fv, Coulomb Fc sign(qd), offset Fo
FRICTION_PARAMETERS = ("Ia", "Fv", "Fc", "Fo")


@dataclass(frozen=True)
class Joint:
    """One joint. DH row: R has theta = q + offset and d constant, P has d = q + offset and theta
    constant. Paul–Schaffa: ``placement`` is the constant body matrix K of the previous link, then
    the joint matrix Rz(q + offset) (R) or Tz(q + offset) (P)."""
    index: int  # 1-based
    type: str
    alpha: sp.Expr
    a: sp.Expr
    d: sp.Expr  # constant part (R joints); 0 for P joints
    theta: sp.Expr  # constant part (P joints); 0 for R joints
    offset: sp.Expr
    name: str = ""
    inertia: Inertia = field(default_factory=Inertia)
    drive: Drive | None = None
    limits: tuple[sp.Expr, sp.Expr] | None = None
    placement: "Frame | None" = None  # paul-schaffa: body matrix K before the joint (about z)


@dataclass(frozen=True)
class Frame:
    """A constant transform given as translation ``xyz`` and roll-pitch-yaw ``rpy`` (R = Rz Ry Rx),
    or, when ``rotation`` is set (row-major 3x3, exact), that rotation instead of ``rpy`` (imported
    URDF chains, whose joint-axis frames compose placements that rpy cannot write exactly)."""
    xyz: tuple[sp.Expr, sp.Expr, sp.Expr]
    rpy: tuple[sp.Expr, sp.Expr, sp.Expr]
    rotation: tuple[sp.Expr, ...] | None = None

    def matrix(self) -> sp.Matrix:
        if self.rotation is not None:
            out = sp.eye(4)
            out[:3, :3] = sp.Matrix(3, 3, self.rotation)
            out[:3, 3] = sp.Matrix(self.xyz)
            return out
        r, p, y = self.rpy
        cr, sr, cp, sp_, cy, sy = sp.cos(r), sp.sin(r), sp.cos(p), sp.sin(p), sp.cos(y), sp.sin(y)
        rot = sp.Matrix([[cy * cp, cy * sp_ * sr - sy * cr, cy * sp_ * cr + sy * sr],
                         [sy * cp, sy * sp_ * sr + cy * cr, sy * sp_ * cr - cy * sr],
                         [-sp_, cp * sr, cp * cr]])
        out = sp.eye(4)
        out[:3, :3] = rot
        out[:3, 3] = sp.Matrix(self.xyz)
        return out

    @property
    def is_identity(self) -> bool:
        if self.rotation is not None:
            return all(v == 0 for v in self.xyz) and sp.Matrix(3, 3, self.rotation) == sp.eye(3)
        return all(v == 0 for v in self.xyz + self.rpy)


@dataclass(frozen=True)
class Point:
    """A point of interest fixed in a link's frame (link 0 is the base)."""
    name: str
    link: int
    xyz: tuple[sp.Expr, sp.Expr, sp.Expr]


@dataclass(frozen=True)
class Robot:
    kind = "serial"  # class attribute: Gough-Stewart platforms (kinegen.stewart.Platform) say "gough-stewart"
    name: str
    description: str
    convention: str
    gravity: tuple[sp.Expr, sp.Expr, sp.Expr]
    parameters: tuple[Parameter, ...]
    joints: tuple[Joint, ...]
    base: Frame | None = None
    tool: Frame | None = None
    points: tuple[Point, ...] = ()
    length_unit: str = "m"
    friction: tuple[str, ...] = ()  # friction/drive parameters the regressor gets per joint (FRICTION order)
    source: str = ""
    text: str = field(default="", repr=False, compare=False)
    notes: tuple[str, ...] = field(default=(), compare=False)  # what an import did (snapped angles, merged links)
    axis_frames: tuple[sp.Matrix, ...] = field(default=(), repr=False, compare=False)  # URDF: link k frame = C_k R_k
    constraints: tuple = field(default=(), repr=False, compare=False)  # [[constraints]] (model.constraints.Constraint)

    @property
    def dof(self) -> int:
        return len(self.joints)

    @property
    def q(self) -> tuple[sp.Symbol, ...]:
        """Joint variables q1..qN (real symbols)."""
        return joint_symbols("q", self.dof)

    @property
    def param_symbols(self) -> tuple[sp.Symbol, ...]:
        return tuple(p.symbol for p in self.parameters)

    @property
    def param_values(self) -> dict[sp.Symbol, sp.Expr]:
        return {p.symbol: p.value for p in self.parameters}

    def default_params(self) -> list[float]:
        return [float(p.value) for p in self.parameters]

    @cached_property
    def fingerprint(self) -> str:
        """A hash of everything that determines the generated files, header text included (description,
        length unit; not the robot file's comments): cached bundles are keyed by it."""
        return hashlib.sha256(repr((_canonical(self), self.description, self.length_unit)).encode()).hexdigest()[:16]

    @cached_property
    def model_fingerprint(self) -> str:
        """A hash of what determines the kernels' arithmetic (not the name, which only prefixes the
        generated functions, nor the description): derivations are memoized by it."""
        return hashlib.sha256(repr(_canonical(self)[1:]).encode()).hexdigest()[:16]

    @cached_property
    def kinematic_fingerprint(self) -> str:
        """A hash of the geometry alone (no inertia, drives, friction or gravity): the kinematic
        kernels' cache key, so a robot whose masses change keeps its compiled fk and Jacobians."""
        joints = tuple(replace(j, inertia=Inertia(), drive=None) for j in self.joints)
        return hashlib.sha256(repr(("kinematics", self.convention, self.parameters, joints, self.base, self.tool,
                                    self.points)).encode()).hexdigest()[:16]


def joint_symbols(prefix: str, n: int) -> tuple[sp.Symbol, ...]:
    return tuple(sp.Symbol(f"{prefix}{i}", real=True) for i in range(1, n + 1))


def _canonical(robot: Robot) -> tuple:
    return (robot.name, robot.convention, robot.gravity, robot.parameters, robot.joints,
            robot.base, robot.tool, robot.points) + ((robot.friction,) if robot.friction else ())
