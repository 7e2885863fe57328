"""What the inverse-kinematics front ends share: the robot behind an argument (a name, a model or
loaded kernels) and its loaded kernels."""
from __future__ import annotations

from ..kind import expect_kind, model_of
from ..model import Robot
from ..runtime import KernelSet, shared


def robot_of(robot) -> Robot:
    """The model: of loaded kernels, itself, or a built-in name / robot file loaded."""
    if isinstance(robot, KernelSet):
        return robot.robot
    return expect_kind(model_of(robot), "serial", "kinegen.ik")


def kernels_for(robot, backend: str = "c", params=None) -> KernelSet:
    """Loaded kernels: ``robot`` itself when it is a kernel set, else the shared (frozen) handle of
    the model, backend and ``params``."""
    if isinstance(robot, KernelSet):
        return robot
    return shared(robot_of(robot), backend=backend, params=params)
