"""Constrained dynamics and impacts by Lagrange multipliers, for any kind (plain NumPy/SciPy).

The equations of a mechanical system with constraints A(q) q̇ = 0 (holonomic h(q) = 0 with
A = ∂h/∂q, or Pfaffian), Murray, Li & Sastry 1994, Sec. 6.1 (the Handbook's Sec. 5.4,
whose equations the seed extraction lost)::

    M q̈ + h = τ + Aᵀ λ,      A q̈ = γ,      γ = −Ȧ q̇ − 2 α A q̇ − β² h(q)   (Baumgarte terms optional)

solved as the KKT system [[M, −Aᵀ], [A, 0]] [q̈; λ] = [τ − h; γ] (block elimination through the
Cholesky factor of M: λ = (A M⁻¹ Aᵀ)⁻¹ (γ − A M⁻¹ (τ − h)), q̈ = M⁻¹ (τ − h + Aᵀ λ)). λ are the
constraint forces in the coordinates of the rows of A (for A = ∂h/∂q: the generalized force
Aᵀλ the constraint exerts). Impacts (Handbook Sec. 5.5; Murray-Li-Sastry Sec. 6.1; Brogliato 1999):
q̇⁺ = q̇⁻ − M⁻¹ Aᵀ (A M⁻¹ Aᵀ)⁻¹ (1 + e) A q̇⁻, so A q̇⁺ = −e A q̇⁻.

Every function takes one sample or a batch: leading axes of M (…, n, n), h/τ/q̇ (…, n),
A (…, m, n), γ (…, m) broadcast together. A singular M or a rank-deficient A M⁻¹ Aᵀ raises
SingularError (rows of A that are dependent are the caller's to remove).
"""
from __future__ import annotations

import numpy as np

from ..errors import ShapeError, SingularError

__all__ = ["baumgarte_gamma", "impact_map", "kkt_forward_dynamics", "kkt_inverse_dynamics"]


def _arrays(M, A, *vectors):
    M = np.asarray(M, dtype=float)
    A = np.asarray(A, dtype=float)
    if M.ndim < 2 or M.shape[-1] != M.shape[-2]:
        raise ShapeError(f"M: expected shape (..., n, n), got {M.shape}")
    n = M.shape[-1]
    if A.ndim < 2 or A.shape[-1] != n:
        raise ShapeError(f"A: expected shape (..., m, {n}), got {A.shape}")
    m = A.shape[-2]
    out = []
    for name, v, size in vectors:
        v = np.asarray(v, dtype=float)
        if v.ndim < 1 or v.shape[-1] != (n if size == "n" else m):
            raise ShapeError(f"{name}: expected shape (..., {n if size == 'n' else m}), got {v.shape}")
        out.append(v)
    lead = np.broadcast_shapes(M.shape[:-2], A.shape[:-2], *(v.shape[:-1] for v in out))
    M = np.broadcast_to(M, lead + M.shape[-2:])
    A = np.broadcast_to(A, lead + A.shape[-2:])
    out = [np.broadcast_to(v, lead + v.shape[-1:]) for v in out]
    return lead, M, A, out


def _cho(M: np.ndarray, what: str = "M"):
    import scipy.linalg  # SciPy loads on first use
    try:
        return scipy.linalg.cho_factor(M)
    except (np.linalg.LinAlgError, ValueError):
        raise SingularError(f"the mass matrix {what} is not positive definite (singular or indefinite)") from None


def _solve_delassus(G: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """(A M⁻¹ Aᵀ) x = rhs; SingularError when the constraint rows are dependent (cond > 1e12)."""
    import scipy.linalg  # SciPy loads on first use
    if G.size == 0:
        return np.zeros_like(rhs)
    if not np.isfinite(G).all() or np.linalg.cond(G) > 1e12:
        raise SingularError("the constraint Jacobian A has dependent rows (A M⁻¹ Aᵀ is singular); "
                            "remove the redundant constraints")
    return scipy.linalg.solve(G, rhs, assume_a="pos")


def _each(lead, fn, *arrays):
    """fn applied to every sample of the leading axes; results stacked back."""
    if not lead:
        return fn(*arrays)
    flat = [a.reshape((-1,) + a.shape[len(lead):]) for a in arrays]
    results = [fn(*sample) for sample in zip(*flat)]
    return tuple(np.stack([r[i] for r in results]).reshape(lead + results[0][i].shape)
                 for i in range(len(results[0])))


def kkt_forward_dynamics(M, h, tau, A, gamma) -> tuple[np.ndarray, np.ndarray]:
    """(q̈, λ) with M q̈ + h = τ + Aᵀ λ and A q̈ = γ (Murray-Li-Sastry Sec. 6.1)."""
    import scipy.linalg  # SciPy loads on first use
    lead, M, A, (h, tau, gamma) = _arrays(M, A, ("h", h, "n"), ("tau", tau, "n"), ("gamma", gamma, "m"))

    def one(M, A, h, tau, gamma):
        c = _cho(M)
        free = scipy.linalg.cho_solve(c, tau - h)  # unconstrained q̈
        MiAt = scipy.linalg.cho_solve(c, A.T)
        lam = _solve_delassus(A @ MiAt, gamma - A @ free)
        return free + MiAt @ lam, lam
    return _each(lead, one, M, A, h, tau, gamma)


def kkt_inverse_dynamics(M, h, qdd, A, *, tau_free=None) -> tuple[np.ndarray, np.ndarray]:
    """(τ, λ) of a motion q̈ compatible with the constraints: M q̈ + h = τ + Aᵀ λ.

    The split of M q̈ + h between actuators and constraint is not unique; this gives the τ of least
    norm (τ ⟂ the rows of A: λ = (A Aᵀ)⁻¹ A (M q̈ + h)), or, with ``tau_free`` (…, n) a boolean mask of
    joints that carry no actuator (passive joints), τ = 0 there and λ by least squares over them
    (a cut-open closed chain: the loop forces are λ, the actuated joints' torques τ)."""
    import scipy.linalg  # SciPy loads on first use
    lead, M, A, (h, qdd) = _arrays(M, A, ("h", h, "n"), ("qdd", qdd, "n"))
    mask = None if tau_free is None else np.broadcast_to(np.asarray(tau_free, dtype=bool), lead + h.shape[-1:])

    def one(M, A, h, qdd, *free):
        need = M @ qdd + h
        if not free:
            lam = scipy.linalg.lstsq(A @ A.T, A @ need)[0] if A.size else np.zeros(0)
            return need - A.T @ lam, lam
        passive = free[0]
        At = A.T[passive]  # rows of the passive joints: need = Aᵀλ there
        if At.size and np.linalg.matrix_rank(At) < A.shape[0]:
            raise SingularError("the passive joints do not determine the constraint forces "
                                "(rank of A restricted to them is below the number of constraints)")
        lam = scipy.linalg.lstsq(At, need[passive])[0] if At.size else np.zeros(A.shape[0])
        return need - A.T @ lam, lam
    extra = () if mask is None else (mask,)
    return _each(lead, one, M, A, h, qdd, *extra)


def impact_map(M, A, qd_minus, e: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(q̇⁺, impulse Λ): q̇⁺ = q̇⁻ − M⁻¹ Aᵀ (A M⁻¹ Aᵀ)⁻¹ (1 + e) A q̇⁻, Λ = −(A M⁻¹ Aᵀ)⁻¹ (1 + e) A q̇⁻
    (M q̇⁺ = M q̇⁻ + Aᵀ Λ). e = 0: plastic (A q̇⁺ = 0); e = 1: elastic (kinetic energy conserved)."""
    import scipy.linalg  # SciPy loads on first use
    e = float(e)
    if not 0.0 <= e <= 1.0:
        raise ValueError(f"e: restitution coefficient {e!r} outside [0, 1]")
    lead, M, A, (qd,) = _arrays(M, A, ("qd_minus", qd_minus, "n"))

    def one(M, A, qd):
        c = _cho(M)
        MiAt = scipy.linalg.cho_solve(c, A.T)
        impulse = -_solve_delassus(A @ MiAt, (1.0 + e) * (A @ qd))
        return qd + MiAt @ impulse, impulse
    return _each(lead, one, M, A, qd)


def baumgarte_gamma(Adot_qd, A_qd=None, h=None, alpha: float = 0.0, beta: float = 0.0) -> np.ndarray:
    """γ = −Ȧq̇ − 2α A q̇ − β² h(q) (Baumgarte 1972 stabilization; α = β = 0: the exact γ = −Ȧq̇)."""
    gamma = -np.asarray(Adot_qd, dtype=float)
    if alpha and A_qd is not None:
        gamma = gamma - 2.0 * alpha * np.asarray(A_qd, dtype=float)
    if beta and h is not None:
        gamma = gamma - beta ** 2 * np.asarray(h, dtype=float)
    return gamma
