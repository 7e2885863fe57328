"""One memo of derived kernels per process, keyed by the robot's model fingerprint, the quantity and
the options: a derivation that needs another kernel (det J from the link Jacobians) asks here instead
of calling back into the pipeline."""
from __future__ import annotations

from typing import Callable

from ..ir import Kernel
from ..timing import kernel_row, phase

_KERNELS: dict[tuple, Kernel] = {}


def memoized(robot, quantity: str, derivation: Callable[..., Kernel], numeric: bool = False) -> Kernel:
    """``derivation(robot, numeric)``, computed once per (model fingerprint, quantity, numeric)."""
    key = (robot.model_fingerprint, quantity, numeric)
    if key not in _KERNELS:
        with kernel_row(quantity), phase("derive"):
            _KERNELS[key] = derivation(robot, numeric)
    return _KERNELS[key]


def derived_since(keys: set) -> dict[tuple, Kernel]:
    """The kernels memoized since ``set(keys)`` was taken (a worker hands them to its parent)."""
    return {key: k for key, k in _KERNELS.items() if key not in keys}


def known() -> set:
    """The keys memoized so far."""
    return set(_KERNELS)


def adopt(kernels: dict[tuple, Kernel]) -> None:
    """Memoize kernels derived elsewhere (in a worker process) under their keys."""
    for key, k in kernels.items():
        _KERNELS.setdefault(key, k)
