"""The ``planar-parallel`` robot kind: DeNOC manipulators as a plug-in of :mod:`kinegen.kind`."""
from __future__ import annotations

import numpy as np

from ..kind import Kind
from ..report.tables import planar_summary
from .derive import inverse_dynamics as inverse_dynamics_kernel, leg_dynamics
from .model import KIND as NAME, PlanarParallel, parse_planar
from .solve import PlanarKernels, header, inverse_dynamics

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


KIND = Kind(
    name=NAME, parse=parse, derivations=DERIVATIONS, available=lambda p: list(DERIVATIONS), header=header,
    runtime=PlanarKernels, summary=planar_summary, demo=demo, describe=lambda p: f"{NAME} 3-RRR",
    numeric_only=True, commands=frozenset({"plot"}))
