"""Inverse velocity and acceleration, q̇ = J⁻¹V and q̈ = J⁻¹(A − J̇q̇), with a singularity check.

Arms with a spherical wrist use the generated closed-form kernels ``inverse_velocity`` and
``inverse_acceleration`` (two 3x3 solves, see ``kinegen.derive.inverse_motion``); other six-joint
arms solve with LAPACK on the generated ``jacobian`` and ``jacobian_bias``. Before solving, the
condition number of J (2-norm) is compared with ``max_condition``: above it a ``SingularError``
names the sample and the value (``check=False`` skips the test, e.g. in a tight loop that watches
``kinegen.singularities`` itself). V and A are [v; ω] and [a; α] of the tool point, base frame.
"""
from __future__ import annotations

import numpy as np

from ..errors import ModelError, ShapeError, SingularError
from .common import kernels_for, robot_of


def condition_number(robot, q, backend: str = "c", params=None) -> np.ndarray:
    """cond₂ J(q) per sample (inf at a singular configuration)."""
    k = kernels_for(robot, backend, params)
    with np.errstate(divide="ignore"):
        return np.linalg.cond(k.jacobian(np.asarray(q, dtype=float)))


def _prepare(robot, backend, params, arrays):
    r = robot_of(robot)
    if r.dof != 6:
        raise ModelError("inverse velocity needs a square Jacobian", source=r.name, field="joints",
                         value=r.dof, expected="six joints")
    out = []
    for name, a in arrays:
        a = np.asarray(a, dtype=float)
        if a.shape[-1] != 6 or a.ndim > 2 or not np.all(np.isfinite(a)):
            raise ShapeError(f"{name} must be finite, of shape (6,) or (n, 6); got shape {a.shape}")
        out.append(a)
    return kernels_for(robot, backend, params), out


def _check(k, q, max_condition):
    """SingularError naming the first sample with cond₂ J > max_condition (or NaN).

    A batch is screened by a bound before any SVD: with F = ‖J‖_F ≥ σ_max and |det J| = Π σ_i ≤
    σ_min σ_max⁵, cond₂ J = σ_max/σ_min ≤ F⁶/|det J| (Golub & Van Loan 2013, Sec. 2.4). Samples
    whose bound is within max_condition pass; the rest (near singular ones) get the exact cond₂."""
    q2 = np.atleast_2d(q)
    J = k.jacobian(q2)
    det = np.abs(k.jacobian_det(q2)[:, 0]) if "jacobian_det" in k.quantities else np.abs(np.linalg.det(J))
    F2 = np.einsum("nij,nij->n", J, J)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        unsure = np.nonzero(~(F2 ** 3 * (1 + 1e-6) <= max_condition * det))[0]  # margin: rounding of det
    if not unsure.size:
        return
    with np.errstate(divide="ignore"):
        cond = np.linalg.cond(J[unsure])
    bad = np.nonzero(~(cond <= max_condition))[0]
    if bad.size:
        i = int(unsure[bad[0]])
        raise SingularError(f"J is singular or nearly so at sample {i}: condition number {cond[bad[0]]:.3g} "
                            f"> max_condition {max_condition:g} (q = {np.round(q2[i], 6).tolist()})")


def inverse_velocity(robot, q, V, *, max_condition: float = 1e8, check: bool = True,
                     backend: str = "c", params=None) -> np.ndarray:
    """Joint rates q̇ (6,) or (n, 6) giving the tool twist V = [v; ω] at q."""
    k, (q, V) = _prepare(robot, backend, params, [("q", q), ("V", V)])
    if check:
        _check(k, q, max_condition)
    if "inverse_velocity" in k.quantities:
        return k.inverse_velocity(q, V)
    return np.linalg.solve(k.jacobian(q), V[..., None])[..., 0]


def inverse_acceleration(robot, q, qd, A, *, max_condition: float = 1e8, check: bool = True,
                         backend: str = "c", params=None) -> np.ndarray:
    """Joint accelerations q̈ giving the tool acceleration A = [a; α] at (q, q̇)."""
    k, (q, qd, A) = _prepare(robot, backend, params, [("q", q), ("qd", qd), ("A", A)])
    if check:
        _check(k, q, max_condition)
    if "inverse_acceleration" in k.quantities:
        return k.inverse_acceleration(q, qd, A)
    return np.linalg.solve(k.jacobian(q), (A - k.jacobian_bias(q, qd))[..., None])[..., 0]
