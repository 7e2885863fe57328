"""Shared by the inverse-kinematics front ends: robot/kernels resolution, pose checks, wrapping."""
from __future__ import annotations

import numpy as np

from ..build.runtime import Kernels, load
from ..errors import PoseError
from ..model import Robot, load_robot, param_vector

_LOADED: dict[tuple, Kernels] = {}


def robot_of(robot) -> Robot:
    if isinstance(robot, Kernels):
        return robot.robot
    return robot if isinstance(robot, Robot) else load_robot(robot)


def kernels_for(robot, backend: str = "c", params=None) -> Kernels:
    """Loaded kernels: ``robot`` itself when it is a Kernels object, else loaded once per process."""
    if isinstance(robot, Kernels):
        return robot
    r = robot_of(robot)
    key = (r.fingerprint, backend)
    if key not in _LOADED:
        _LOADED[key] = load(r, backend=backend)
    k = _LOADED[key]
    if params is not None:
        k.params = params
    elif not np.array_equal(k._params, _defaults(r)):
        k.params = None
    return k


_DEFAULT_PARAMS: dict[str, np.ndarray] = {}


def _defaults(robot: Robot) -> np.ndarray:
    if robot.fingerprint not in _DEFAULT_PARAMS:
        _DEFAULT_PARAMS[robot.fingerprint] = param_vector(robot, None)
    return _DEFAULT_PARAMS[robot.fingerprint]


def check_pose(T, name: str = "T", tol: float = 1e-6) -> np.ndarray:
    """A finite homogeneous transform (4, 4) or stack (n, 4, 4) with an orthonormal rotation."""
    try:
        a = np.asarray(T, dtype=float)
    except (TypeError, ValueError):
        raise PoseError(f"{name} must be a (4, 4) or (n, 4, 4) array of real numbers") from None
    if a.shape[-2:] != (4, 4) or a.ndim not in (2, 3):
        raise PoseError(f"{name} has shape {a.shape}; expected (4, 4) or (n, 4, 4)")
    if not np.all(np.isfinite(a)):
        raise PoseError(f"{name} contains NaN or infinite entries")
    if np.abs(a[..., 3, :] - [0, 0, 0, 1]).max() > tol:
        raise PoseError(f"{name}: the last row must be [0, 0, 0, 1]")
    r = a[..., :3, :3]
    err = np.abs(np.swapaxes(r, -1, -2) @ r - np.eye(3)).max()
    if err > tol or np.any(np.linalg.det(r) < 0):
        raise PoseError(f"{name}: the rotation part is not orthonormal with det +1 "
                         f"(max |RᵀR − I| = {err:.3g}; expected ≤ {tol:g})")
    return a


def wrap(x):
    """Angles wrapped to [−π, π)."""
    return (np.asarray(x) + np.pi) % (2 * np.pi) - np.pi
