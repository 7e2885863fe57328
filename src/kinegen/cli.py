"""``kinegen list / show / generate / build / ops / demo``: the only module that prints."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from . import __version__
from .errors import KinegenError
from .model import builtin_names, load_robot
from .pipeline import cache_root, derive, generate, quantities, write_bundle
from .opcount import count_kernel
from .report import markdown_table, ops_json, ops_markdown, robot_summary


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="kinegen", description="Exact, fast kinematics and dynamics code for robots.")
    p.add_argument("--version", action="version", version=f"kinegen {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    sub.add_parser("list", help="built-in robots with dof, convention and description")
    s = sub.add_parser("show", help="the parsed model: DH table, parameters, inertial data")
    s.add_argument("robot", help="built-in name or path to a robot file")
    for name, help_ in (("generate", "write C and NumPy sources"), ("build", "compile the C kernels (cached)"),
                        ("ops", "operation counts per kernel"), ("demo", "generate, build, count and evaluate")):
        s = sub.add_parser(name, help=help_)
        s.add_argument("robot", help="built-in name or path to a robot file")
        s.add_argument("--numeric", action="store_true",
                       help="bake parameter values in (default: symbolic, taken at run time in params)")
        if name in ("generate", "demo"):
            s.add_argument("--out", type=Path, default=None,
                           help="output folder (default generated/<robot>; demo: out/<robot>)")
        if name == "ops":
            s.add_argument("--format", choices=("md", "json"), default="md")
            s.add_argument("--paper", choices=("rosa-paul", "dynamics"), default=None,
                           help="rosa-paul: the paper's operation-count tables counted for this robot; "
                                "dynamics: inverse-dynamics counts beside the published figures")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return _COMMANDS[args.command](args)
    except KinegenError as exc:
        print(f"kinegen: error: {exc}", file=sys.stderr)
        return 2


def _list(args) -> int:
    rows = []
    for name in builtin_names():
        r = load_robot(name)
        rows.append([name, r.dof, r.convention, r.description])
    print(markdown_table(("robot", "dof", "convention", "description"), rows))
    return 0


def _show(args) -> int:
    print(robot_summary(load_robot(args.robot)), end="")
    return 0


def _generate(args) -> int:
    robot = load_robot(args.robot)
    out = args.out or Path("generated") / robot.name
    for path in write_bundle(generate(robot, args.numeric), out):
        print(f"wrote {path}")
    return 0


def _build(args) -> int:
    from .build import load
    k = load(args.robot, numeric=args.numeric)
    print(f"built {k.robot.name} ({', '.join(k.quantities)}) into {k.cache_entry}")
    print(f"cache root: {cache_root()} (set KINEGEN_CACHE to move it)")
    return 0


def _ops(args) -> int:
    robot = load_robot(args.robot)
    paper = getattr(args, "paper", None)
    if paper:
        from .report import dynamics, rosa_paul
        module = rosa_paul if paper == "rosa-paul" else dynamics
        data = rosa_paul.compute(robot, args.numeric) if paper == "rosa-paul" else dynamics.compute(robot)
        print(module.to_json(data) if args.format == "json" else module.markdown(data), end="")
        return 0
    counts = {q: count_kernel(derive(robot, q, args.numeric)) for q in quantities(robot)}
    print(ops_json(robot, counts, args.numeric) if args.format == "json" else ops_markdown(robot, counts, args.numeric))
    return 0


def _demo(args) -> int:
    from .build import load
    robot = load_robot(args.robot)
    print(f"== kinegen {__version__}: {robot.name} ({robot.description})\n")
    args.out = args.out or Path("out") / robot.name
    _generate(args)
    print()
    k = load(robot, numeric=args.numeric)
    print(f"built into {k.cache_entry}\n")
    _ops(argparse.Namespace(robot=args.robot, numeric=args.numeric, format="md"))
    q = np.linspace(0.1, 0.6, robot.dof)
    np.set_printoptions(precision=6, suppress=True)
    print(f"\nfk(q) at q = {q} (C kernel):\n{k.fk(q)}")
    return 0


_COMMANDS = {"list": _list, "show": _show, "generate": _generate, "build": _build, "ops": _ops, "demo": _demo}
