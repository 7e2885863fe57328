"""The ``gough-stewart`` robot kind: Merlet's platforms as a plug-in of :mod:`kinegen.kind`."""
from __future__ import annotations

import numpy as np

from ..kind import Kind
from ..report.tables import platform_summary
from . import direct
from .derive import KERNELS
from .kernels import SOLVER_TEMPLATE, PlatformKernels, header
from .model import KIND as NAME, Platform, parse_platform
from .poses import euler_from_pose, pose_from_euler


def parse(data: dict, text: str, source: str, folder=None) -> Platform:
    return parse_platform(data, text, source)


def demo(k: PlatformKernels) -> list[str]:
    """Inverse kinematics at a pose near the nominal one, a direct solve by every method, the
    assembly modes (3-6 platforms)."""
    p = k.platform
    lines = []
    with np.printoptions(precision=6, suppress=True):
        X = np.array(p.nominal_kinematic, dtype=float) + [1, -1, 2, 5, 10, -5]
        T = pose_from_euler(X, degrees=True)
        rho = direct.inverse(k, T)
        lines += ["", f"pose X = {X} (x y z {p.length_unit}, psi theta phi deg)", f"leg lengths rho = {rho}"]
        guess = pose_from_euler(p.nominal_kinematic, degrees=True)
        lines += ["", f"direct kinematics from the nominal pose {list(p.nominal_kinematic)}:"]
        lines += [f"  {m:<16} {direct.forward(k, rho, guess, m)}" for m in direct.METHODS[:-1]]
        if p.pairs:
            modes = direct.forward(k, rho, method="all")
            lines += ["", f"all assembly modes ({len(modes)} real, {len(modes.above_base)} above the base):"]
            lines += [f"  X = {euler_from_pose(m.pose, degrees=True)}  residual {m.residual:.2g}" for m in modes]
    return lines


KIND = Kind(
    name=NAME, parse=parse, derivations={name: (lambda p, numeric, f=f: f(p)) for name, f in KERNELS.items()},
    available=lambda p: list(KERNELS), header=header, runtime=PlatformKernels, summary=platform_summary,
    demo=demo, describe=lambda p: f"{NAME} {p.architecture}", c_extra=SOLVER_TEMPLATE, numeric_only=True)
