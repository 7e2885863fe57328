"""kinegen: exact, fast kinematics and dynamics code for robots.

``kinegen.robot(name_or_path)`` parses a robot file, ``kinegen.load(robot)`` builds and loads its
kernels, ``kinegen.count(robot, quantity)`` gives the operation count, and
``kinegen.closed_form(robot, quantity)`` the simplified SymPy matrix.

``import kinegen`` is light: the names below are imported on first use (PEP 562), so SymPy, SciPy,
jinja2 and matplotlib load only when something needs them. Add a public name to ``_EXPORTS``.
"""
from __future__ import annotations

import importlib

__version__ = "0.1.0"

from . import errors  # noqa: E402,F401  (kinegen.errors is public)

# public name -> the module (relative to kinegen) that defines it
_EXPORTS = {
    "robot": "api", "load": "api", "count": "api", "closed_form": "api", "singularities": "api",
    "simulate": "solvers",
    "constrained_forward_dynamics": "solvers.holonomic", "constrained_inverse_dynamics": "solvers.holonomic",
    "impact": "solvers.holonomic",
    "base_parameters": "identification", "identify": "identification",
    "difference": "tree.floating", "integrate": "tree.floating",  # Pinocchio's free-flyer conventions
}
_SUBPACKAGES = ("denoc", "ik", "planar", "stewart", "trajectory", "tree")

__all__ = sorted(["__version__", "errors", *_EXPORTS, *_SUBPACKAGES])


def __getattr__(name: str):
    if name in _SUBPACKAGES:
        return importlib.import_module(f".{name}", __name__)
    if name in _EXPORTS:
        value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'kinegen' has no attribute {name!r}")


def __dir__() -> list[str]:
    return __all__
