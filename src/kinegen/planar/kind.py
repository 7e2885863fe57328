"""The ``planar-parallel`` robot kind: DeNOC manipulators as a plug-in of :mod:`kinegen.kind`."""
from __future__ import annotations

import numpy as np

from ..draw.skeleton import Coordinate, Skeleton, configurations
from ..kind import Kind
from ..report.tables import planar_summary
from .derive import inverse_dynamics as inverse_dynamics_kernel, leg_dynamics
from .model import KIND as NAME, PlanarParallel, parse_planar
from .solve import PlanarKernels, header, inverse_dynamics, joint_points, platform_pose

DERIVATIONS = {"inverse_dynamics": lambda p, numeric: inverse_dynamics_kernel(p),
               "leg_dynamics": lambda p, numeric: leg_dynamics(p)}


def parse(data: dict, text: str, source: str, folder=None) -> PlanarParallel:
    return parse_planar(data, text, source)


def demo(k: PlanarKernels) -> list[str]:
    """DeNOC inverse dynamics at seven times of one period of the drivers."""
    p = k.robot
    res = inverse_dynamics(p, np.linspace(0, p.period, 7), backend=k.backend)
    with np.printoptions(precision=5, suppress=True):
        return (["", "DeNOC inverse dynamics along the drivers (t, tau_1..3 in N m, platform x, y, phi):"]
                + [f"  {row}" for row in np.column_stack([res.t, res.tau, res.pose])])


def coordinates(p: PlanarParallel) -> list[Coordinate]:
    """The actuated angles θ1..θ3 (rad), ±½ rad around the robot file's θ0."""
    return [Coordinate(f"theta{i + 1}", t - 0.5, t + 0.5, t) for i, t in enumerate(p.numbers["theta0"])]


def skeleton(robot, X) -> list[Skeleton]:
    """The manipulator at actuated angles θ (rows of X, one motion): the platform pose by the
    position analysis, followed by continuity from the robot file's θ0 and pose0 in steps of at
    most 0.02 rad (the assembly mode is kept); base triangle, proximal and distal links, platform."""
    p = robot.robot if isinstance(robot, PlanarKernels) else robot
    X = configurations(coordinates(p), X)
    n = p.numbers
    theta, pose = n["theta0"], platform_pose(p, n["theta0"], np.array(p.pose0))
    flat = lambda xy: np.column_stack([xy, np.zeros(len(xy))])
    out = []
    for target in X:
        for s in np.linspace(0, 1, int(np.ceil(np.abs(target - theta).max() / 0.02)) + 1)[1:]:
            pose = platform_pose(p, theta + s * (target - theta), pose)
        theta = target
        E, V = joint_points(p, theta, pose)
        segs = [("base", flat(np.vstack([n["base"], n["base"][:1]]))), ("platform", flat(np.vstack([V, V[:1]])))]
        segs += [(f"leg {i + 1}", flat(np.array([n["base"][i], E[i], V[i]]))) for i in range(3)]
        frame = np.eye(4)
        frame[:2, :2] = [[np.cos(pose[2]), -np.sin(pose[2])], [np.sin(pose[2]), np.cos(pose[2])]]
        frame[:2, 3] = pose[:2]
        out.append(Skeleton(tuple(segs), p.length_unit, axes=tuple((np.r_[b, 0.0], np.array([0, 0, 1.0]))
                                                                     for b in n["base"]),
                            frames=np.array([np.eye(4), frame]), tool=frame, planar=True))
    return out


KIND = Kind(
    name=NAME, parse=parse, derivations=DERIVATIONS, available=lambda p: list(DERIVATIONS), header=header,
    runtime=PlanarKernels, summary=planar_summary, demo=demo, describe=lambda p: f"{NAME} 3-RRR",
    numeric_only=True, commands=frozenset({"plot"}), coordinates=coordinates, skeleton=skeleton)
