"""Robots in screw form (``convention = "poe"``) and the screws of any serial chain.

A product-of-exponentials robot (Handbook ch. 5 eq. 5.7; Murray, Li & Sastry 1994 Sec. 3.2;
Lynch & Park 2017 ch. 4) is g(q) = exp(ξ̂₁q₁) … exp(ξ̂ₙqₙ) M: joint twists ξₖ = (vₖ, ωₖ) in the
space frame at the home configuration q = 0, revolute ξ = (−ω × p, ω) with p a point on the axis,
prismatic ξ = (v, 0) (Handbook eq. 5.6), and M the tool's home pose. The body form gives the twists
Bₖ in the tool frame at home, Sₖ = Ad(M) Bₖ (Lynch & Park ch. 4; B = Ad(M⁻¹) S); here the
axis and the point are mapped by M, which is the same thing for zero-pitch twists.

The equivalent joint-frame chain (what the derivations take) has joint frame k at home
Cₖ = Trans(pₖ) (revolute; prismatic: the origin of the link's home frame Mₖ), unrotated; then
Cₖ(q) = C_{k−1}(q) (C_{k−1}⁻¹ Cₖ) Rot_ωₖ(qₖ) = exp(ξ̂₁q₁) … exp(ξ̂ₖqₖ) Cₖ by induction, because
Cₖ Rot_ω(θ) Cₖ⁻¹ = exp(ξ̂ₖθ) for an axis through Cₖ's origin. That is a general (URDF-semantics)
chain with placement C_{k−1}⁻¹ Cₖ and axis ωₖ, which :func:`kinegen.model.general.convert` turns
into kinegen's Paul–Schaffa chain; inertial data and points given in Mₖ move by Cₖ⁻¹ Mₖ, and the
tool by Cₙ⁻¹ M. So the link frames of the kernels (``link_transforms``) are the joint-axis frames,
not the Mₖ of the file; the tool pose, Jacobians and dynamics are the POE robot's.

The other way, :func:`screws` gives the exact home twists, link frames and tool pose of any
serial robot (DH, Paul–Schaffa, URDF chains; symbolic where the table is), and :func:`poe_toml` a
robot file in screw form with the same kinematics and dynamics.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy as sp

from .general import clean, convert, unit_axis
from .types import Frame, Inertia, Joint, Point, Robot

FORMS = ("space", "body")
POE_JOINT_KEYS = {"type", "name", "axis", "point", "twist", "M", "mass", "com", "inertia", "motor_inertia",
                  "gear_ratio", "viscous", "coulomb", "limits"}
POE_ONLY_TOP_KEYS = {"M", "form"}
UNIT_TOL = 1e-9
POSE = "a 4x4 matrix [[...], [...], [...], [0, 0, 0, 1]] or a table {xyz = [...], rpy = [...]}"


@dataclass(frozen=True)
class Screw:
    """One joint's screw at home, space frame: type, unit axis ω (R) or direction v (P), point p."""
    type: str
    axis: tuple[sp.Expr, sp.Expr, sp.Expr]
    point: tuple[sp.Expr, sp.Expr, sp.Expr]

    def twist(self) -> sp.Matrix:
        """ξ = (v, ω): revolute (p × ω, ω) = (−ω × p, ω), prismatic (v, 0) (Handbook eq. 5.6)."""
        a, p = sp.Matrix(self.axis), sp.Matrix(self.point)
        if self.type == "R":
            return sp.Matrix.vstack(p.cross(a).applyfunc(clean), a)
        return sp.Matrix.vstack(a, sp.zeros(3, 1))


# -- reading ---------------------------------------------------------------------------------------
def read_poe(reader, data: dict, joints_raw: list) -> tuple:
    """Joints, tool, points and axis frames of a ``convention = "poe"`` file (``reader``: the
    loader's field reader, which names the file, joint and field of every error)."""
    form = reader.choice(data, "form", "space", FORMS)
    for key in ("base", "tool"):
        if key in data:
            raise reader.fail("a poe robot has no base or tool frame", field=key, value=data[key],
                              expected="the tool's home pose in 'M' (space frame = the world frame)")
    if "M" not in data:
        raise reader.fail("missing field", field="M", expected="the tool's home pose: " + POSE)
    home = pose(reader, data["M"], field="M")
    joints, axes, links = [], [], []
    for i, raw in enumerate(joints_raw, start=1):
        if not isinstance(raw, dict):
            raise reader.fail("not a table", joint=i, value=raw, expected="a [[joints]] table")
        reader.unknown_keys(raw, POE_JOINT_KEYS, joint=i)
        jtype = raw.get("type")
        if jtype not in ("R", "P"):
            raise reader.fail("missing field" if jtype is None else "unknown joint type", joint=i, field="type",
                              value=jtype, expected="'R' (revolute) or 'P' (prismatic)")
        screw = joint_screw(reader, raw, i, jtype, home if form == "body" else None)
        link = pose(reader, raw["M"], field="M", joint=i) if "M" in raw else sp.eye(4)
        origin = sp.Matrix(screw.point) if jtype == "R" else link[:3, 3]
        joint = reader.common(i, raw, jtype, sp.Integer(0), sp.Integer(0), sp.Integer(0), sp.Integer(0), None)
        joints.append((joint, origin, link))
        axes.append(screw.axis)
        links.append(link)
    chain, previous = [], sp.zeros(3, 1)
    for joint, origin, link in joints:  # placement C_{k-1}^-1 C_k; inertia from M_k into C_k
        move = _translated(link, -origin)
        body = _moved_inertia(joint.inertia, move)
        delta = (origin - previous).applyfunc(clean)
        chain.append(Joint(index=joint.index, type=joint.type, alpha=joint.alpha, a=joint.a, d=joint.d,
                           theta=joint.theta, offset=joint.offset, name=joint.name, inertia=body, drive=joint.drive,
                           limits=joint.limits, placement=Frame(tuple(delta), (sp.Integer(0),) * 3)))
        previous = origin
    tool = _frame(_translated(home, -previous))
    points = []
    for pt in reader.points(data.get("points", []), len(chain)):
        if pt.link == 0:
            points.append(pt)
            continue
        _, origin, link = joints[pt.link - 1]
        x = _translated(link, -origin) * sp.Matrix(list(pt.xyz) + [1])
        points.append(Point(pt.name, pt.link, tuple(clean(v) for v in x[:3])))
    ps, tool_frame, moved, frames = convert(tuple(chain), axes, tool, tuple(points))
    reader.check_axis_frames(frames, axes, joints_raw)
    note = (f"convention poe ({form} form): link frames are the joint-axis frames (z along each twist's axis, "
            "origin on it); inertial data and points moved there from each link's home frame M")
    return ps, tool_frame, moved, frames, note


def joint_screw(reader, raw: dict, index: int, jtype: str, body_home: sp.Matrix | None) -> Screw:
    """The joint's screw from ``twist = [v, ω]`` or ``axis`` (+ ``point``), in the space frame
    (body form: mapped by the tool's home pose M); unit axis, zero pitch, constant direction."""
    if "twist" in raw:
        for key in ("axis", "point"):
            if key in raw:
                raise reader.fail("give either 'twist' or 'axis' (and 'point'), not both", joint=index, field=key,
                                  value=raw[key], expected="one description of the joint's screw")
        t = reader.vector(raw["twist"], 6, joint=index, field="twist")
        v, w = sp.Matrix(t[:3]), sp.Matrix(t[3:])
        if jtype == "R":
            axis = _unit(reader, w, index, "twist", raw["twist"], "ω = twist[3:6]")
            pitch = sp.expand((sp.Matrix(axis).T * v)[0])
            if pitch != 0 and abs(reader.numeric(pitch, joint=index, field="twist", raw=raw["twist"])) > UNIT_TOL:
                raise reader.fail("a revolute twist with non-zero pitch (ωᵀv ≠ 0)", joint=index, field="twist",
                                  value=raw["twist"], expected="v = −ω × p for a point p on the axis (zero pitch)")
            point = tuple(sp.Matrix(axis).cross(v).applyfunc(clean))  # ω × v = p − (ω·p) ω: a point on the axis
        else:
            if any(e != 0 for e in w):
                raise reader.fail("a prismatic twist has ω = 0", joint=index, field="twist", value=raw["twist"],
                                  expected="[v1, v2, v3, 0, 0, 0] with v a unit direction")
            axis, point = _unit(reader, v, index, "twist", raw["twist"], "v = twist[0:3]"), (sp.Integer(0),) * 3
    else:
        if "axis" not in raw:
            raise reader.fail("missing field", joint=index, field="axis",
                              expected="the unit joint axis ω (R) or direction v (P), or a 'twist = [v, ω]'")
        axis = _unit(reader, sp.Matrix(reader.vector(raw["axis"], 3, joint=index, field="axis")), index, "axis",
                     raw["axis"], "the axis")
        if jtype == "P" and "point" in raw:
            raise reader.fail("a prismatic joint has no point", joint=index, field="point", value=raw["point"],
                              expected="only 'axis' (the direction of motion)")
        point = reader.vector(raw.get("point", [0, 0, 0]), 3, joint=index, field="point")
    if body_home is not None:  # body form: B given in the tool frame at home; S = Ad(M) B
        a = (body_home[:3, :3] * sp.Matrix(axis)).applyfunc(lambda e: sp.nsimplify(clean(e)) if not e.free_symbols else e)
        axis = _unit(reader, a, index, "axis" if "axis" in raw else "twist", raw.get("axis", raw.get("twist")),
                     "the axis mapped by M (body form)")
        point = tuple((body_home * sp.Matrix(list(point) + [1]))[:3, 0].applyfunc(clean))
    return Screw(jtype, tuple(axis), tuple(point))


def _unit(reader, v: sp.Matrix, index: int, field: str, raw: Any, what: str) -> tuple[sp.Expr, ...]:
    """A constant unit vector (to 1e-9) as an exact unit vector."""
    if any(e.free_symbols for e in v):
        raise reader.fail(f"{what} must be a constant", joint=index, field=field, value=raw,
                          expected="numbers or expressions without parameter names")
    if not all((e ** 2).is_Rational for e in v):
        raise reader.fail(f"a component of {what} is not a rational number or the square root of one", joint=index,
                          field=field, value=raw, expected="components like 0.6, -1 or sqrt(2)/2")
    norm = float(sum(e ** 2 for e in v))
    if abs(norm - 1.0) > UNIT_TOL:
        raise reader.fail(f"{what} is not a unit vector (|·|² = {norm:.12g})", joint=index, field=field, value=raw,
                          expected="a unit vector (a twist's ω, or a prismatic joint's v, has norm 1)")
    return unit_axis(v)


def pose(reader, raw: Any, *, field: str, joint: int | None = None) -> sp.Matrix:
    """A home pose: a 4x4 homogeneous matrix (rotation orthonormal, det +1, to 1e-9) or xyz/rpy."""
    if isinstance(raw, dict):
        return reader.frame(raw, field, joint=joint).matrix()
    if not (isinstance(raw, list) and len(raw) == 4 and all(isinstance(r, list) for r in raw)):
        raise reader.fail("not a pose", joint=joint, field=field, value=raw, expected=POSE)
    rows = [reader.vector(r, 4, joint=joint, field=f"{field}[{i}]") for i, r in enumerate(raw)]
    m = sp.Matrix(rows)
    if list(m[3, :]) != [0, 0, 0, 1]:
        raise reader.fail("the last row of a pose must be [0, 0, 0, 1]", joint=joint, field=f"{field}[3]",
                          value=raw[3], expected="[0, 0, 0, 1]")
    r = np.array([[reader.numeric(e, joint=joint, field=field, raw=raw) for e in row] for row in rows[:3]])[:, :3]
    if np.abs(r.T @ r - np.eye(3)).max() > UNIT_TOL or np.linalg.det(r) < 0:
        raise reader.fail("the rotation block is not a rotation matrix", joint=joint, field=field, value=raw,
                          expected="an orthonormal 3x3 block with determinant +1 (to 1e-9)")
    return m


def _translated(m: sp.Matrix, shift: sp.Matrix) -> sp.Matrix:
    """Trans(shift) · m."""
    out = m.copy()
    out[:3, 3] = (m[:3, 3] + shift).applyfunc(clean)
    return out


def _moved_inertia(inertia: Inertia, X: sp.Matrix) -> Inertia:
    """Inertial data given in frame A, in the frame B with X = B⁻¹ A (com X c, inertia R I Rᵀ)."""
    R = X[:3, :3]
    com = (R * sp.Matrix(inertia.com) + X[:3, 3]).applyfunc(clean)
    I = (R * inertia.matrix() * R.T).applyfunc(clean)
    return Inertia(inertia.mass, tuple(com), (I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]))


def _frame(m: sp.Matrix) -> Frame | None:
    xyz = tuple(m[:3, 3])
    if m[:3, :3] == sp.eye(3):
        frame = Frame(xyz, (sp.Integer(0),) * 3)
    else:
        frame = Frame(xyz, (sp.Integer(0),) * 3, tuple(m[:3, :3]))
    return None if frame.is_identity else frame


# -- any serial chain in screw form ---------------------------------------------------------------
def screws(robot: Robot) -> tuple[list[Screw], list[sp.Matrix], sp.Matrix]:
    """The exact home screws of every joint (space frame = the robot's base/world frame, q = 0),
    the home poses of the link frames T_k(0) and of the tool; DH (standard, modified) and
    Paul–Schaffa (URDF, POE) chains alike; symbols of the parameters stay symbols."""
    from .export import split  # A_k = Pre_k · M(q_k + offset_k) · Post_k
    t = sp.eye(4) if robot.base is None else robot.base.matrix()
    out, links = [], []
    for k, joint in enumerate(robot.joints, start=1):
        pre, post = split(robot, k)
        axis_frame = (t * pre).applyfunc(clean)
        out.append(Screw(joint.type, tuple(axis_frame[:3, 2]), tuple(axis_frame[:3, 3]) if joint.type == "R"
                         else (sp.Integer(0),) * 3))
        t = (axis_frame * post).applyfunc(clean)
        links.append(t)
    tool = t if robot.tool is None else (t * robot.tool.matrix()).applyfunc(clean)
    return out, links, tool


def poe_toml(robot: Robot) -> str:
    """A ``convention = "poe"`` robot file (space form, full twists) of a serial robot: the same
    parameters, tool pose, Jacobians and dynamics; link home frames M_k = T_k(0)."""
    import json  # TOML arrays of strings and numbers are JSON arrays
    screw_list, links, tool = screws(robot)
    text = lambda e: str(e) if sp.sympify(e).is_Integer else json.dumps(sp.sstr(sp.sympify(e)))
    mat = lambda m: "[" + ", ".join("[" + ", ".join(text(e) for e in m.row(i)) + "]" for i in range(4)) + "]"
    lines = [f"# {robot.name} in screw form (exported by kinegen.model.poe.poe_toml)",
             f"name = {json.dumps(robot.name)}", f"description = {json.dumps(robot.description)}",
             'convention = "poe"', 'form = "space"', f"length_unit = {json.dumps(robot.length_unit)}",
             "gravity = [" + ", ".join(text(g) for g in robot.gravity) + "]", 'inertia_check = "psd"']
    if robot.friction:
        lines.append("friction = " + json.dumps(list(robot.friction)))
    lines.append(f"M = {mat(tool)}")
    if robot.parameters:
        lines += ["", "[parameters]"] + [f"{p.name} = {json.dumps(sp.sstr(p.value))}" for p in robot.parameters]
    for joint, screw, link in zip(robot.joints, screw_list, links):
        lines += ["", "[[joints]]", f"type = {json.dumps(joint.type)}", f"name = {json.dumps(joint.name)}",
                  "twist = [" + ", ".join(text(e) for e in screw.twist()) + "]", f"M = {mat(link)}",
                  f"mass = {text(joint.inertia.mass)}", "com = [" + ", ".join(text(e) for e in joint.inertia.com) + "]",
                  "inertia = [" + ", ".join(text(e) for e in joint.inertia.inertia) + "]"]
        if joint.drive is not None:
            d = joint.drive
            lines += [f"motor_inertia = {text(d.motor_inertia)}", f"gear_ratio = {text(d.gear_ratio)}",
                      f"viscous = {text(d.viscous)}", "coulomb = [" + ", ".join(text(c) for c in d.coulomb) + "]"]
        if joint.limits is not None:
            lines.append("limits = [" + ", ".join(text(v) for v in joint.limits) + "]")
    base = sp.eye(4) if robot.base is None else robot.base.matrix()
    for pt in robot.points:  # link 0 is the space frame in screw form (the base frame in a DH file)
        xyz = (base * sp.Matrix(list(pt.xyz) + [1]))[:3, 0].applyfunc(clean) if pt.link == 0 else pt.xyz
        lines += ["", "[[points]]", f"name = {json.dumps(pt.name)}", f"link = {pt.link}",
                  "xyz = [" + ", ".join(text(v) for v in xyz) + "]"]
    return "\n".join(lines) + "\n"
