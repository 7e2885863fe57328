#!/usr/bin/env python3
"""Fuzz the robot-file readers with mutated built-in robot files.

    python tools/fuzz.py [N] [--seed S] [--fk K] [--show M]

Each case is a built-in robot file (src/kinegen/robots/*.toml; also tests/data/*.toml and a
``convention = "urdf"`` arm, which no built-in uses) parsed with tomllib, mutated one to four
times (values replaced by hostile numbers, expressions, strings, lists, tables or dates;
expressions wrapped around existing values; keys deleted or added; types changed; lists resized;
occasionally the TOML text itself garbled), written back as TOML and read with
:func:`kinegen.kind.parse_robot`; or a built-in URDF with attributes replaced and elements
deleted or duplicated, read with :func:`kinegen.model.urdf.load_urdf`. A reader may refuse a
file only with a ``KinegenError`` naming the file; anything else is an *escape*. Accepted serial
robots must have a numeric view, and (for the first K of them) the reference FK of
:mod:`kinegen.reference` must match the symbolic joint matrices evaluated numerically. The
strategies :func:`cases` and :func:`urdf_cases` and :func:`run_case` are shared with
tests/model/test_fuzz.py. N defaults to 10000; the run prints every distinct escape (type,
message, where it was raised) with a reproducing case.
"""
from __future__ import annotations

import argparse
import copy
import datetime
import importlib.resources
import math
import re
import sys
import time
import tomllib
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import sympy as sp
from hypothesis import HealthCheck, Phase, given, settings, seed as hypothesis_seed
from hypothesis import strategies as st

from kinegen.errors import KinegenError, ModelError
from kinegen.kind import parse_robot
from kinegen.model import Robot, numeric_chain

SOURCE = "<fuzz>"
ROBOTS = importlib.resources.files("kinegen.robots")
ROBOTS_DIR = Path(ROBOTS.joinpath("puma560.toml")).parent
TEST_DATA = Path(__file__).resolve().parents[1] / "tests" / "data"  # more seeds, in a checkout
URDF_CONVENTION = """
name = "skew"
convention = "urdf"
[parameters]
l = 0.4
[[joints]]
type = "R"
xyz = [0, 0, 0.3]
axis = [0, 1, 0]
mass = 2.0
com = [0.1, 0, 0.05]
inertia = [0.02, 0.03, 0.015, 0.001, 0, 0]
limits = [-2, 2]
motor_inertia = 1e-4
gear_ratio = 50
[[joints]]
type = "R"
xyz = ["l", 0, 0]
rpy = ["pi/2", 0, 0.3]
axis = [1, 1, 0]
mass = 1.5
com = [0.2, 0.01, 0]
inertia = [[0.01, 0, 0.002], [0, 0.02, 0], [0.002, 0, 0.02]]
[[joints]]
type = "P"
xyz = [0.3, 0.1, 0]
axis = [0, 0, -1]
mass = 0.5
inertia = [0.001, 0.001, 0.0005, 0, 0, 0]
[[points]]
name = "p1"
link = 2
xyz = [0.1, 0, 0]
[tool]
xyz = [0, 0, 0.05]
rpy = [0, "pi/2", 0]
"""
TEXTS = {p.stem: p.read_text(encoding="utf-8") for p in sorted(ROBOTS_DIR.glob("*.toml"))}
TEXTS |= {f"data/{p.stem}": p.read_text(encoding="utf-8") for p in sorted(TEST_DATA.glob("*.toml"))}
TEXTS["urdf_convention"] = URDF_CONVENTION
URDFS = {p.name: p.read_text(encoding="utf-8") for p in sorted(ROBOTS_DIR.glob("*.urdf"))}
CHAINS = {name: tomllib.loads(TEXTS[name[:-5]]) for name in URDFS if name[:-5] in TEXTS}  # base and tip
SLOW = 2.0  # seconds: a case slower than this is reported

HOSTILE_NUMBERS = [0, -0.0, 1, -1, 2, 16, 2 ** 63 - 1, -2 ** 63, 10 ** 30, 10 ** 31, 10 ** 40, 1e308, -1e308,
                   5e-324, 1e-320, 1e-30, 1e-31, 3.7e-82, 1e30, 0.1, 0.5, -32080368799, float("nan"),
                   float("inf"), float("-inf")]
HOSTILE_EXPRESSIONS = [
    "((((2**16)**16)**16)**16)**16", "(-8)**(1/3)", "1e308*10", "(1e-320)**(-1)", "sqrt(-1)", "1/0", "0**-1",
    "cos(-32080368799)", "sqrt((cos(-32080368799))-(3.7e-82))", "sqrt((cos(-32080368799))-(3.7e-20))",
    "sqrt(cos(pi/7)**2+sin(pi/7)**2-1)", "1/(cos(pi/7)**2+sin(pi/7)**2-1)", "2**99", "2**100", "9" * 31,
    "(" * 60 + "1" + ")" * 60, "-" * 80 + "1", "1\x00", "x" * 401, "__import__('os').system('true')",
    "l2.__class__", "q1", "qd2 + 1", "exp(1)", "sqrt(2, 3)", "sin(x=1)", "1j", "'a'", "True", "None", "...",
    "[1, 2]", "lambda: 1", "pi**16**16", "deg(1e29)", "cos(1e30)", "sqrt(1e30)**2", "1e30*1e30", "(1+1e-29)**1e29",
    "2**(1/1e29)", "0**0", "(-1)**0.5", "sqrt(sqrt(sqrt(-1e-30)))", "1/(1e-30)", "1/(1e-30)/(1e-30)", "",
    "   ", "1 +", "1 if 1 else 0", "f'{1}'", "a[0]", "(1,2)", "not 1", "~1", "1 < 2", "1 // 2", "1 % 2",
]
ATOMS = ["0", "1", "2", "-1", "0.5", "1e-3", "1e30", "1e-30", "3.7e-82", "32080368799", "16", "1/3", "pi"]
OPERATORS = ["+", "-", "*", "/", "**"]
FUNCTIONS = ["sqrt", "sin", "cos", "deg", "-"]
TOKENS = ATOMS + OPERATORS + ["(", ")", "sqrt(", "sin(", "cos(", "deg(", "q1", ",", " ", "e", ".", "_"]
WRAPPERS = ["({v})**{n}", "sqrt({v})", "-({v})", "1/({v})", "cos({v})", "sin({v})", "({v})*{n}", "({v})+{n}",
            "deg({v})", "({v})**(1/3)", "({v})-({v})", "sqrt(-({v}))", "({v})/(({v})-({v}))", "sqrt(cos({v}))",
            "sqrt(({v})-cos(1))", "sqrt(sin({v})-1)", "({v})**{n}**{n}", "(({v})**{n})**{n}", "1/(({v})-{n})"]
WRAP_NUMBERS = ["0.5", "2", "16", "17", "100", "-1", "-16", "1/3", "1e30", "1e-30", "pi", "3.7e-82"]
ATTRIBUTE = re.compile(r'(\w+)="([^"]*)"')
BLOCK = re.compile(r"<(joint|link|inertial|origin|axis|limit|inertia|mass)\b[^>]*?(/>|>.*?</\1>)", re.S)
HOSTILE_ATTRIBUTES = ["nan", "inf", "-inf", "1e400", "1e-400", "", " ", "abc", "1 2", "1 2 3 4", "0 0 0", "-1",
                      "1e308 1e308 1e308", "0x10", "1_0", "\u0663", "1e-320", "-0", "+1", "1.5.5", "9" * 500,
                      "&amp;", "&lt;", "&#0;", "&#x1F600;", "0 0 1e-30", "1e30 1e-30 1", "1 1 0", "3.7e-82",
                      "0.02", "-0.5", "1e30", "revolute", "continuous", "prismatic", "fixed", "floating", "planar",
                      "base_link", "tool0", "panda_link0", "panda_hand_tcp", "world"]
KEYS = ["kind", "name", "description", "convention", "gravity", "parameters", "joints", "base", "tool",
        "points", "length_unit", "inertia_check", "type", "alpha", "a", "d", "theta", "offset", "mass", "com",
        "inertia", "motor_inertia", "gear_ratio", "viscous", "coulomb", "limits", "xyz", "rpy", "axis", "link",
        "urdf", "tip", "snap_tol", "missing_inertial", "euler", "leg_limits", "nominal_kinematic",
        "nominal_euler", "legs", "platform", "notes", "proximal", "distal", "attach", "motion", "length",
        "side", "theta0", "amplitude", "period", "pose0"]
STRINGS = ["R", "P", "Q", "standard", "modified", "paul-schaffa", "urdf", "serial", "gough-stewart",
           "planar-parallel", "m", "mm", "furlong", "zxz", "physical", "psd", "error", "zero", "ur5.urdf",
           "panda.urdf", "../ur5.urdf", "./ur5.urdf", "/dev/zero", "/etc/passwd", ".", "ur5.toml", "ur5.urdf\x00",
           "", "base_link", "tool0", "panda_link0", "int", "x; system()", "_x", "é", "joint1"]


# -- the mutation generator -----------------------------------------------------------------------

def expressions(names: list[str]) -> st.SearchStrategy[str]:
    """Well-formed expressions of the robot-file language over ``names`` (and hostile atoms)."""
    atoms = st.sampled_from(ATOMS + names)
    return st.recursive(atoms, lambda inner: st.one_of(
        st.tuples(inner, st.sampled_from(OPERATORS), inner).map(lambda t: f"({t[0]}){t[1]}({t[2]})"),
        st.tuples(st.sampled_from(FUNCTIONS), inner).map(lambda t: f"{t[0]}({t[1]})")), max_leaves=8)


def scalars(names: list[str]) -> st.SearchStrategy[Any]:
    text = st.text(st.characters(blacklist_categories=("Cs",)), max_size=12)
    return st.one_of(
        st.sampled_from(HOSTILE_NUMBERS), st.integers(-2 ** 70, 2 ** 70), st.floats(), st.booleans(),
        st.dates(), st.sampled_from(HOSTILE_EXPRESSIONS), expressions(names), st.sampled_from(STRINGS), text,
        st.lists(st.sampled_from(TOKENS + names), min_size=1, max_size=20).map("".join))


def values(names: list[str]) -> st.SearchStrategy[Any]:
    """Any TOML value: scalars, lists (nested, up to 300 long) and small tables."""
    leaf = scalars(names)
    keys = st.one_of(st.sampled_from(KEYS), st.text(max_size=6))
    return st.one_of(leaf, st.recursive(leaf, lambda inner: st.one_of(
        st.lists(inner, max_size=7), st.dictionaries(keys, inner, max_size=4)), max_leaves=10),
        st.tuples(leaf, st.integers(0, 300)).map(lambda t: [t[0]] * t[1]))


def all_paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    """Every path (keys and indices) to a value inside ``node``, the root () first."""
    out = [prefix]
    if isinstance(node, dict):
        for k, v in node.items():
            out += all_paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node[:40]):
            out += all_paths(v, prefix + (i,))
    return out


def get(node: Any, path: tuple) -> Any:
    for k in path:
        node = node[k]
    return node


def wrap(draw, current: Any, names: list[str]) -> str:
    """An expression around the current value (a number or expression keeps its text)."""
    if isinstance(current, bool) or not isinstance(current, (int, float, str)):
        return draw(expressions(names))
    text = repr(current) if isinstance(current, float) else str(current)
    template = draw(st.sampled_from(WRAPPERS))
    return template.format(v=text, n=draw(st.sampled_from(WRAP_NUMBERS + names)))


def retyped(draw, current: Any) -> Any:
    """The same content as another type: a number as text or a list, a list as a table, ..."""
    if isinstance(current, (int, float)) and not isinstance(current, bool):
        return draw(st.sampled_from([str(current), [current], [[current]], {"value": current}, bool(current)]))
    if isinstance(current, str):
        return draw(st.sampled_from([[current], {"x": current}, len(current), [current, current]]))
    if isinstance(current, list):
        return draw(st.sampled_from([{str(i): v for i, v in enumerate(current)}, current[:1], [current],
                                     str(current)[:60]]))
    if isinstance(current, dict):
        return draw(st.sampled_from([list(current.values()), [current], str(current)[:60], 1]))
    return str(current)


def mutate(draw, data: dict, names: list[str]) -> None:
    """One mutation of the parsed file ``data``, in place."""
    paths = all_paths(data)
    op = draw(st.sampled_from(["replace", "hostile", "hostile", "expression", "expression", "delete", "insert",
                               "retype", "resize"]))
    leaves = [p for p in paths if p and isinstance(get(data, p), (int, float, str))]
    path = draw(st.sampled_from(leaves if op == "hostile" and leaves else paths))
    target = get(data, path)
    if op == "insert" or not path:
        if isinstance(target, dict):
            target[draw(st.one_of(st.sampled_from(KEYS), st.text(max_size=6)))] = draw(values(names))
        elif isinstance(target, list):
            item = copy.deepcopy(draw(st.sampled_from(target))) if target and draw(st.booleans()) else draw(values(names))
            target.insert(draw(st.integers(0, len(target))), item)
        return
    parent, key = get(data, path[:-1]), path[-1]
    if op == "delete":
        del parent[key]
    elif op == "replace":
        parent[key] = draw(values(names))
    elif op == "hostile":  # a value known to have broken readers, where a value is read
        parent[key] = draw(st.sampled_from(HOSTILE_EXPRESSIONS + HOSTILE_NUMBERS))
    elif op == "expression":
        parent[key] = wrap(draw, target, names)
    elif op == "retype":
        parent[key] = retyped(draw, target)
    elif isinstance(target, list):  # resize
        n = draw(st.integers(0, 120))
        parent[key] = (target * (n // max(1, len(target)) + 1))[:n] if target else [0] * n


def garble(draw, text: str) -> str:
    """The TOML text with a few characters deleted, inserted or swapped."""
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(text)))
        text = text[:i] + draw(st.sampled_from(["", "[", "]", "{", "\"", "=", "\n", "#", ",", "'''", "\\", "\x00"])) \
            + text[i + draw(st.integers(0, 2)):]
    return text


@dataclass(frozen=True)
class Case:
    """One fuzz input: which built-in it came from, the text, and (URDF cases) whether its inertias
    are checked only to be positive semi-definite (TOML files say so themselves)."""
    origin: str
    text: str
    builtin: bool


@st.composite
def cases(draw, value_only: bool = False) -> Case:
    """A mutated built-in robot file. ``value_only``: only numbers replaced by other valid
    numbers or expressions (so most files are accepted, for the FK comparison)."""
    origin = draw(st.sampled_from(sorted(TEXTS)))
    data = tomllib.loads(TEXTS[origin])
    names = list(data.get("parameters", {})) if isinstance(data.get("parameters"), dict) else []
    for _ in range(draw(st.integers(1, 4))):
        if value_only:
            perturb(draw, data, names)
        else:
            mutate(draw, data, names)
    text = toml_text(data)
    if not value_only and draw(st.integers(0, 9)) == 0:
        text = garble(draw, text)
    return Case(origin, text, draw(st.booleans()))


@st.composite
def urdf_cases(draw) -> Case:
    """A built-in URDF with attribute values replaced, elements deleted or duplicated, a DOCTYPE
    added or the text cut (``builtin``: read with inertia_check="psd")."""
    origin = draw(st.sampled_from(sorted(URDFS)))
    text = URDFS[origin]
    for _ in range(draw(st.integers(1, 3))):
        op = draw(st.sampled_from(["attribute"] * 6 + ["delete", "duplicate", "doctype", "cut"]))
        if op == "attribute":
            spans = [m.span(2) for m in ATTRIBUTE.finditer(text)]
            if not spans:
                continue
            a, b = draw(st.sampled_from(spans))
            value = draw(st.one_of(st.sampled_from(HOSTILE_ATTRIBUTES), st.floats().map(repr),
                                   st.text(st.characters(blacklist_categories=("Cs",)), max_size=10).map(xml_escape)))
            text = text[:a] + value + text[b:]
        elif op in ("delete", "duplicate"):
            spans = [m.span() for m in BLOCK.finditer(text)]
            if spans:
                a, b = draw(st.sampled_from(spans))
                text = text[:a] + (text[a:b] * 2 if op == "duplicate" else "") + text[b:]
        elif op == "doctype":
            text = '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY e SYSTEM "file:///dev/zero">]>' + text.split("?>", 1)[-1]
        else:
            text = text[:draw(st.integers(1, len(text)))]  # the leading "<" stays: the text is not a path
    return Case(origin, text, draw(st.booleans()))


def xml_escape(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace('"', "&quot;")


def perturb(draw, data: dict, names: list[str]) -> None:
    """Replace one number of ``data`` by a nearby valid number or a small expression around it."""
    numeric = [p for p in all_paths(data) if p and isinstance(get(data, p), (int, float))
               and not isinstance(get(data, p), bool) and "link" not in p]
    if not numeric:
        return
    path = draw(st.sampled_from(numeric))
    parent, key, old = get(data, path[:-1]), path[-1], get(data, path)
    choice = draw(st.sampled_from(["scale", "expression", "negate"]))
    if choice == "scale":
        parent[key] = old * draw(st.sampled_from([0.5, 1.5, 2, 10, 0.001]))
    elif choice == "negate":
        parent[key] = -old
    else:
        parent[key] = draw(st.sampled_from(["({v})*(1+sqrt(2)/100)", "({v})+sin(pi/7)/10", "deg(({v})*180/pi)",
                                            "({v})*cos(1)**2 + ({v})*sin(1)**2"])).format(v=repr(old))


# -- a tiny TOML writer -----------------------------------------------------------------------------

BARE_KEY = re.compile(r"[A-Za-z0-9_-]+\Z")


def toml_string(s: str) -> str:
    out = []
    for ch in s:
        if ch in "\\\"":
            out.append("\\" + ch)
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def toml_key(k: str) -> str:
    return k if BARE_KEY.match(k) else toml_string(k)


def toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if v != v else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return toml_string(v)
    if isinstance(v, (datetime.date, datetime.time)):
        return v.isoformat()
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{toml_key(k)} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"no TOML for {type(v).__name__}")


def toml_text(data: dict) -> str:
    """``data`` as TOML: every top-level key as ``key = value``, tables and arrays inline."""
    return "".join(f"{toml_key(k)} = {toml_value(v)}\n" for k, v in data.items())


# -- running a case ----------------------------------------------------------------------------------

@dataclass
class Outcome:
    """What a case did: 'accepted', 'refused' or 'escape' (detail: message or traceback)."""
    kind: str
    detail: str = ""
    robot: Any = None
    seconds: float = 0.0
    where: str = ""


def run_case(case: Case) -> Outcome:
    """Read ``case``; refusals must be KinegenErrors that name the robot file (ModelErrors)."""
    start = time.perf_counter()
    try:
        robot = read(case)
        touch(robot)
    except KinegenError as exc:
        outcome = Outcome("refused", str(exc))
        if isinstance(exc, ModelError) and SOURCE not in str(exc):
            outcome = Outcome("escape", f"ModelError without the file's name: {exc}", where=origin_of(exc))
    except Exception as exc:  # noqa: BLE001 - finding these is the point
        outcome = Outcome("escape", "".join(traceback.format_exception(exc))[-3000:], where=origin_of(exc))
    else:
        outcome = Outcome("accepted", robot=robot)
    outcome.seconds = time.perf_counter() - start
    return outcome


def read(case: Case) -> Any:
    """A TOML case through parse_robot; a URDF case through load_urdf with its built-in chain."""
    if case.origin in URDFS:
        from kinegen.model.urdf import load_urdf
        chain = CHAINS.get(case.origin, {})
        return load_urdf(case.text, chain.get("base"), chain.get("tip"), source=SOURCE,
                         inertia_check="psd" if case.builtin else "physical")
    return parse_robot(case.text, source=SOURCE, folder=ROBOTS_DIR)


def touch(robot: Any) -> None:
    """The cheap derived data every accepted robot must have (no derivation, no compiler)."""
    _ = robot.fingerprint
    if isinstance(robot, Robot):
        numeric_chain(robot)
        robot.default_params()
    elif hasattr(robot, "numbers"):
        _ = robot.numbers
    elif hasattr(robot, "parents"):  # a kinematic tree
        _ = robot.parents, robot.tip_names, robot.nq, robot.nv
    else:
        _ = robot.base, robot.platform, robot.pairs


def origin_of(exc: BaseException) -> str:
    """Where an exception was raised: the innermost frame inside kinegen, as file:line."""
    frames = [f for f in traceback.extract_tb(exc.__traceback__) if "kinegen" in f.filename]
    f = frames[-1] if frames else (traceback.extract_tb(exc.__traceback__) or [None])[-1]
    return f"{type(exc).__name__} at {Path(f.filename).name}:{f.lineno}" if f else type(exc).__name__


def symbolic_fk(robot: Robot, q: np.ndarray) -> np.ndarray:
    """The tool pose from the exact joint matrices of the model (kinegen.derive.transforms),
    each evaluated to 30 digits with the parameters at their defaults, multiplied in floats."""
    from kinegen.derive import transforms
    subs = dict(robot.param_values) | {s: sp.Float(v, 30) for s, v in zip(robot.q, q)}
    numeric = lambda m: np.array(m.xreplace(subs).evalf(30).tolist(), dtype=float)
    base, tool = transforms.constant_frames(robot)
    t = np.eye(4) if base is None else numeric(base)
    for k in range(1, robot.dof + 1):
        t = t @ numeric(transforms.joint_matrix(robot, k))
    return t if tool is None else t @ numeric(tool)


def fk_error(robot: Robot, rng: np.random.Generator, samples: int = 2, chain=None) -> float:
    """The largest relative difference between the reference FK of ``chain`` (default: the
    robot's numeric view) and :func:`symbolic_fk` of ``robot``."""
    from kinegen import reference
    chain = numeric_chain(robot) if chain is None else chain
    worst = 0.0
    for q in rng.uniform(-np.pi, np.pi, (samples, robot.dof)):
        want, got = reference.fk(chain, q), symbolic_fk(robot, q)
        worst = max(worst, float(np.abs(want - got).max()) / max(1.0, float(np.abs(want).max())))
    return worst


# -- the command line -------------------------------------------------------------------------------

@dataclass
class Tally:
    counts: dict = field(default_factory=lambda: {"accepted": 0, "refused": 0, "escape": 0})
    escapes: dict = field(default_factory=dict)  # where -> (detail, case)
    slow: list = field(default_factory=list)
    fk_checked: int = 0
    fk_bad: list = field(default_factory=list)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("n", nargs="?", type=int, default=10000, help="number of cases (default 10000)")
    ap.add_argument("--seed", type=int, default=0, help="hypothesis seed (default 0)")
    ap.add_argument("--fk", type=int, default=200, help="compare FK for this many accepted serial robots")
    ap.add_argument("--show", type=int, default=400, help="characters of each reproducing case to print")
    args = ap.parse_args(argv)
    tally = Tally()
    rng = np.random.default_rng(args.seed)

    @hypothesis_seed(args.seed)
    @settings(max_examples=args.n, deadline=None, database=None, phases=[Phase.generate],
              suppress_health_check=list(HealthCheck))
    @given(case=st.one_of(cases(), cases(value_only=True), urdf_cases()))
    def run(case: Case) -> None:
        outcome = run_case(case)
        tally.counts[outcome.kind] += 1
        if outcome.kind == "escape":
            tally.escapes.setdefault(outcome.where, (outcome.detail, case))
        if outcome.seconds > SLOW:
            tally.slow.append((outcome.seconds, case))
        if outcome.kind == "accepted" and isinstance(outcome.robot, Robot) and tally.fk_checked < args.fk:
            tally.fk_checked += 1
            error = fk_error(outcome.robot, rng)
            if not error < 1e-9:
                tally.fk_bad.append((error, case))

    started = time.perf_counter()
    run()
    report(tally, args.show, time.perf_counter() - started)
    return 1 if tally.escapes or tally.fk_bad else 0


def report(tally: Tally, show: int, seconds: float) -> None:
    total = sum(tally.counts.values())
    print(f"{total} cases in {seconds:.0f} s: " + ", ".join(f"{v} {k}" for k, v in tally.counts.items()))
    print(f"FK compared for {tally.fk_checked} accepted serial robots, {len(tally.fk_bad)} mismatches")
    for where, (detail, case) in tally.escapes.items():
        print(f"\n=== escape {where} (from {case.origin}, builtin={case.builtin})\n{detail}\n"
              f"--- case\n{case.text[:show]}")
    for error, case in tally.fk_bad:
        print(f"\n=== FK mismatch {error:.3g} (from {case.origin})\n{case.text[:show]}")
    for secs, case in sorted(tally.slow, key=lambda t: t[0], reverse=True)[:10]:
        print(f"\n=== slow case {secs:.1f} s (from {case.origin})\n{case.text[:show]}")


if __name__ == "__main__":
    sys.exit(main())
