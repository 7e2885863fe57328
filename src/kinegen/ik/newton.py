"""``kinegen.ik.newton``: Newton–Raphson inverse kinematics for any serial robot (Handbook, seed 003).

The Handbook's program iterates q ← q + J⁺ e with a finite-difference Jacobian (PERTURBATION 1e-3),
at most 1000 iterations (MAX_ITERATIONS) to a tolerance of 1e-10 (EPS), with a small diagonal term
(DIAGONAL_EPS 1e-4) against singular J Jᵀ. Here the pose error is the twist
e = [p_d − p; log(R_d Rᵀ)] in the base frame, the Jacobian is kinegen's analytic ``jacobian`` kernel
(or central finite differences, as in the Handbook), and the step is damped least squares,
Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e, with λ raised only near a singularity (smallest singular value below
``singular_value``; Maciejewski & Klein's schedule) and scaled by min(1, |e|²) so that it fades near
a solution (as in Sugihara's Levenberg–Marquardt IK) and the quadratic rate comes back. A target whose rotation is not orthonormal
(the Handbook's Tdes.dat, rounded to six digits) is replaced by its nearest rotation (polar
decomposition); the deviation is reported in ``target_deviation``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ShapeError
from .common import kernels_for, robot_of


@dataclass(frozen=True)
class NewtonResult:
    """``q`` (dof,), ``iterations``, ``converged``, ``residual`` (max |e| of the final pose error),
    ``target_deviation`` (max |R − polar(R)| of the target as given)."""
    q: np.ndarray
    iterations: int
    converged: bool
    residual: float
    target_deviation: float


def nearest_rotation(R: np.ndarray) -> np.ndarray:
    """The rotation closest to R in the Frobenius norm (polar factor by SVD, det +1)."""
    u, _, vt = np.linalg.svd(R)
    d = np.sign(np.linalg.det(u @ vt))
    return u @ np.diag([1.0, 1.0, d]) @ vt


def pose_error(T: np.ndarray, T_d: np.ndarray) -> np.ndarray:
    """[p_d − p; log(R_d Rᵀ)]: the twist (base frame) that moves pose T onto T_d to first order."""
    from scipy.spatial.transform import Rotation  # SciPy loads on first use
    rot = Rotation.from_matrix(T_d[:3, :3] @ T[:3, :3].T).as_rotvec()
    return np.concatenate([T_d[:3, 3] - T[:3, 3], rot])


def fd_jacobian(fk, q: np.ndarray, h: float = 1e-3) -> np.ndarray:
    """Central differences of the pose, columns [dp; dθ] (the Handbook's PERTURBATION is 1e-3)."""
    cols = []
    for k in range(q.size):
        dq = np.zeros_like(q)
        dq[k] = h
        tp, tm = fk(q + dq), fk(q - dq)
        cols.append(pose_error(tm, tp) / (2 * h))
    return np.array(cols).T


def newton(robot, T_desired, q0, *, jacobian: str = "analytic", tol: float = 1e-10, max_iter: int = 1000,
           damping: float = 1e-2, singular_value: float = 1e-2, fd_step: float = 1e-3,
           backend: str = "c", params=None) -> NewtonResult:
    """Solve FK(q) = T_desired from ``q0`` (radians). ``jacobian``: "analytic" (kinegen's kernel) or
    "finite-difference" (the Handbook's). ``damping``: the largest λ, used at σ_min = 0."""
    if jacobian not in ("analytic", "finite-difference"):
        raise ValueError(f"jacobian must be 'analytic' or 'finite-difference', got {jacobian!r}")
    if not (tol > 0 and max_iter >= 1 and damping >= 0 and singular_value > 0 and fd_step > 0):
        raise ValueError("tol, singular_value and fd_step must be positive, max_iter >= 1, damping >= 0")
    r = robot_of(robot)
    k = kernels_for(robot, backend, params)
    Td = np.asarray(T_desired, dtype=float)
    if Td.shape != (4, 4) or not np.all(np.isfinite(Td)):
        raise ShapeError(f"T_desired must be a finite (4, 4) array; got shape {Td.shape}")
    q = np.array(q0, dtype=float)
    if q.shape != (r.dof,) or not np.all(np.isfinite(q)):
        raise ShapeError(f"q0 must be finite, of shape ({r.dof},); got {np.shape(q0)}")
    target = Td.copy()
    target[:3, :3] = nearest_rotation(Td[:3, :3])
    deviation = float(np.abs(target[:3, :3] - Td[:3, :3]).max())
    fk = k.fk
    e = pose_error(fk(q), target)
    for it in range(1, max_iter + 1):
        J = k.jacobian(q) if jacobian == "analytic" else fd_jacobian(fk, q, fd_step)
        u, s, vt = np.linalg.svd(J, full_matrices=False)
        smin = s[-1] if s.size == 6 else 0.0
        lam2 = 0.0 if smin >= singular_value else (1 - (smin / singular_value) ** 2) * damping ** 2
        lam2 *= min(1.0, float(e @ e))  # fades with the error: Newton's quadratic rate near a solution
        step = vt.T @ ((s / (s * s + lam2)) * (u.T @ e))
        q = q + step
        e = pose_error(fk(q), target)
        if np.abs(e).max() < tol:
            return NewtonResult(q, it, True, float(np.abs(e).max()), deviation)
    return NewtonResult(q, max_iter, False, float(np.abs(e).max()), deviation)


@dataclass(frozen=True)
class PrintedRun:
    """The Handbook program replayed: final ``q``, ``iterations``, whether EPS was met
    (``converged``), the final max |e| over the 12 entries (``residual``) and the history of
    max |e| per iteration (``history``)."""
    q: np.ndarray
    iterations: int
    converged: bool
    residual: float
    history: np.ndarray


def gauss_jordan_inverse(a: np.ndarray) -> np.ndarray:
    """The Handbook's ``matrixinverse`` (seed 003, file B.5) as printed: Gauss–Jordan without
    pivoting, forward reduction then back substitution."""
    a, n = np.array(a, dtype=float), len(a)
    y = np.eye(n)
    for i in range(n):
        coef = a[i, i]
        y[i] /= coef
        a[i] /= coef
        for k in range(i + 1, n):
            coef = a[k, i] / a[i, i]
            y[k] -= coef * y[i]
            a[k] -= coef * a[i]
    for i in range(n - 1, -1, -1):
        for k in range(i - 1, -1, -1):
            coef = a[k, i] / a[i, i]
            y[k] -= coef * y[i]
            a[k] -= coef * a[i]
    return y


def newton_as_printed(robot, T_desired, q0, *, eps: float = 1e-10, max_iter: int = 1000,
                      perturbation: float = 1e-3, diagonal_eps: float = 1e-4, backend: str = "c",
                      params=None) -> PrintedRun:
    """The Handbook's Newton–Raphson program (seed 003, inversekinematics.h: MAX_ITERATIONS 1000,
    EPS 1e-10, PERTURBATION 1e-3, DIAGONAL_EPS 1e-4) replayed: the error is the 12 entries of the
    top three rows of T_desired − T(q), with T_desired used as given (no projection of its
    rotation); the Jacobian (12, N) by forward differences of those entries with step
    PERTURBATION; the step J⁺ e with J⁺ = (JᵀJ + DIAGONAL_EPS I)⁻¹ Jᵀ, the inverse by the printed
    Gauss–Jordan elimination; stop when every |e_i| < EPS or after MAX_ITERATIONS.

    The seed keeps only the tail of the program (the matrix inverse and product, the header and
    the data files), so the loop itself follows these constants and the prototypes
    ``computejacobian``/``pseudoinverse``: the form of J⁺ with DIAGONAL_EPS on the diagonal is the
    reconstruction (the program's ``pseudoinverse`` body did not survive)."""
    k = kernels_for(robot, backend, params)
    Td = np.asarray(T_desired, dtype=float)
    if Td.shape != (4, 4) or not np.all(np.isfinite(Td)):
        raise ShapeError(f"T_desired must be a finite (4, 4) array; got shape {Td.shape}")
    q = np.array(q0, dtype=float)
    if q.shape != (k.robot.dof,) or not np.all(np.isfinite(q)):
        raise ShapeError(f"q0 must be finite, of shape ({k.robot.dof},); got {np.shape(q0)}")
    entries = lambda x: k.fk(x)[:3, :].ravel()
    target = Td[:3, :].ravel()
    history = []
    for it in range(max_iter + 1):
        f = entries(q)
        e = target - f
        history.append(float(np.abs(e).max()))
        if history[-1] < eps or it == max_iter:
            break
        J = np.empty((12, q.size))
        for j in range(q.size):
            dq = q.copy()
            dq[j] += perturbation
            J[:, j] = (entries(dq) - f) / perturbation
        pinv = gauss_jordan_inverse(J.T @ J + diagonal_eps * np.eye(q.size)) @ J.T
        q = q + pinv @ e
    return PrintedRun(q, it, history[-1] < eps, history[-1], np.array(history))
