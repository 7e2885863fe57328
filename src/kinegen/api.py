"""The public entry points: robot, load, count, closed_form, singularities."""
from __future__ import annotations

import os

import sympy as sp

from .derive.budget import CLOSED_FORM_EXPANDED, within
from .derive.simplify import compact
from .derive.singular import singularities as _singularities
from .kind import kind_of, model_of as _model, robot as _read_robot
from .opcount import OpCount, count_kernel
from .runtime import KernelSet, load as _load


def robot(name_or_path: str | os.PathLike, **options):
    """A built-in robot by name (``kinegen list``), a robot file (TOML) by path, or a URDF file
    (``kinegen.robot("arm.urdf", base="base_link", tip="tool0")``; options of ``load_urdf``)."""
    return _read_robot(name_or_path, **options)


def load(robot_or_name, backend: str = "c", params=None, numeric: bool = False, kernels=None) -> KernelSet:
    """Build (cached) and load the kernels of a robot of any kind; ``params`` overrides parameter
    values on the returned handle only; ``kernels=["regressor", ...]`` builds just those quantities
    (default: every quantity but the optional ones, see ``kinegen ops``)."""
    return _load(_model(robot_or_name), backend=backend, params=params, numeric=numeric, kernels=kernels)


def count(robot_or_name, quantity: str, numeric: bool = False) -> OpCount:
    """Operation count of the emitted kernel, the numbers ``kinegen ops`` prints."""
    model = _model(robot_or_name)
    return count_kernel(kind_of(model).derive(model, quantity, numeric))


def closed_form(robot_or_name, quantity: str) -> sp.Matrix:
    """The quantity as one simplified SymPy matrix in the robot's parameter symbols and q1..qN.

    Intermediates are substituted back, products expanded, sin² + cos² reduced, and sums of
    products of sines and cosines folded into functions of angle sums (c23 = cos(q2 + q3)).
    An entry that would expand to more than ``kinegen.derive.budget.CLOSED_FORM_EXPANDED`` terms
    (a generic arm's fk, most arms' dynamics, a straight-line det J) is returned inlined but not
    expanded or compacted, since that could take minutes.
    """
    model = _model(robot_or_name)
    kernel = kind_of(model).derive(model, quantity, numeric=False)
    (matrix, *_) = kernel.inlined()
    shape = kernel.outputs[0].shape
    simplified = matrix.applyfunc(lambda e: compact(e) if within(e, CLOSED_FORM_EXPANDED) else e)
    if len(shape) == 2:
        return simplified.reshape(*shape)
    return simplified


def singularities(robot_or_name):
    """The factors of det J of a six-joint arm, named wrist / elbow / shoulder where they are; a list
    with ``.complete``, ``.statement`` and ``.kernel`` (det J), see ``kinegen.derive.singular``."""
    return _singularities(_model(robot_or_name))
