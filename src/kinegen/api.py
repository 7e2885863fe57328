"""The public entry points: robot, load, count, closed_form."""
from __future__ import annotations

import os

import sympy as sp

from .build.runtime import Kernels, load as _load
from .derive.simplify import compact
from .model import Robot, load_robot
from .opcount import OpCount, count_kernel
from .pipeline import derive


def robot(name_or_path: str | os.PathLike, **urdf_options) -> Robot:
    """A built-in robot by name (``kinegen list``), a robot file (TOML) by path, or a URDF file
    (``kinegen.robot("arm.urdf", base="base_link", tip="tool0")``; options of ``load_urdf``)."""
    return load_robot(name_or_path, **urdf_options)


def load(robot_or_name: Robot | str, backend: str = "c", params=None, numeric: bool = False) -> Kernels:
    """Build (cached) and load the kernels of a robot; ``params`` overrides parameter values."""
    return _load(robot_or_name, backend=backend, params=params, numeric=numeric)


def _robot(r: Robot | str) -> Robot:
    return r if isinstance(r, Robot) else load_robot(r)


def count(robot_or_name: Robot | str, quantity: str, numeric: bool = False) -> OpCount:
    """Operation count of the emitted kernel, the numbers ``kinegen ops`` prints."""
    return count_kernel(derive(_robot(robot_or_name), quantity, numeric))


def closed_form(robot_or_name: Robot | str, quantity: str) -> sp.Matrix:
    """The quantity as one simplified SymPy matrix in the robot's parameter symbols and q1..qN.

    Intermediates are substituted back, products expanded, sin² + cos² reduced, and sums of
    products of sines and cosines folded into functions of angle sums (c23 = cos(q2 + q3)).
    """
    r = _robot(robot_or_name)
    kernel = derive(r, quantity, numeric=False)
    (matrix, *_) = kernel.inlined()
    shape = kernel.outputs[0].shape
    simplified = matrix.applyfunc(compact)
    if len(shape) == 2:
        return simplified.reshape(*shape)
    return simplified


def singularities(robot_or_name: Robot | str):
    """The factors of det J of a six-joint arm, named wrist / elbow / shoulder where they are."""
    from .derive.singular import singularities as _singularities
    return _singularities(_robot(robot_or_name))
