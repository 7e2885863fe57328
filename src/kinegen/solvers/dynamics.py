"""Forward dynamics with a check: the raw ``forward_dynamics`` kernel gives ±inf/NaN where the mass
matrix is singular; this wrapper says so instead."""
from __future__ import annotations

import numpy as np

from ..errors import SingularError
from ..ik.common import kernels_for


def forward_dynamics(robot, q, qd, tau, *, max_condition: float = 1e12, backend: str = "c",
                     params=None) -> np.ndarray:
    """``kinegen.solvers.forward_dynamics``: q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q)) from the generated
    kernel (one sample (dof,) or a batch (n, dof)), or a SingularError naming the first sample whose
    mass matrix has a condition number above ``max_condition`` or whose result is not finite."""
    k = kernels_for(robot, backend, params)
    if "forward_dynamics" not in k.quantities:
        raise SingularError(f"robot '{k.robot.name}' has no forward dynamics (its mass matrix is singular)")
    qdd = k.forward_dynamics(q, qd, tau)
    M = np.asarray(k.mass_matrix(q)).reshape(-1, k.dof, k.dof)
    finite = np.isfinite(M).all(axis=(1, 2))
    cond = np.full(len(M), np.inf)
    if finite.any():
        cond[finite] = np.linalg.cond(M[finite])
    bad = ~np.isfinite(np.atleast_2d(qdd)).all(axis=1) | ~(cond <= max_condition)
    if bad.any():
        i = int(np.argmax(bad))
        where = "" if np.ndim(qdd) == 1 else f"sample {i}: "
        c = float(cond[i])
        raise SingularError(f"{where}the mass matrix of '{k.robot.name}' is singular or nearly so "
                            f"(condition number {c:.3g}; expected at most {max_condition:g})")
    return qdd
