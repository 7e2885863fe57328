"""Discrete dynamics x⁺ = f(x, u, dt) with their Jacobians, for iLQR / DDP and direct methods.

State x = [q; q̇] (2N), control u = τ (N), held constant over a step. Both integrators call the
``forward_dynamics_derivatives`` kernel once per stage: it gives q̈ = FD(q, q̇, τ) and
∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ = M⁻¹ (Carpentier & Mansard 2018, Eq. 11), so the continuous Jacobians are

    f_x = [[0, I], [∂q̈/∂q, ∂q̈/∂q̇]],    f_u = [[0], [M⁻¹]].

* :func:`euler_step`, semi-implicit (symplectic) Euler (Hairer, Lubich & Wanner, *Geometric
  Numerical Integration*, I.1.2): q̇⁺ = q̇ + dt q̈(q, q̇, u), q⁺ = q + dt q̇⁺; one stage.
* :func:`rk4_step`, the classical Runge–Kutta scheme; the Jacobians by the chain rule through the
  stages (the discrete sensitivities of the scheme itself, exact to rounding, not an approximation
  of the flow's): ∂k₁/∂x = F₁, ∂k₂/∂x = F₂ (I + dt/2 ∂k₁/∂x), …, ∂x⁺/∂x = I + dt/6 Σ wᵢ ∂kᵢ/∂x.

Inputs are one sample (x of shape (2N,)) or a batch ((n, 2N)); ``kernels`` is a kernel set that holds
``forward_dynamics_derivatives`` or a robot (its name, a path or a model), whose shared handle with
that kernel is loaded once.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SingularError
from ..kind import model_of
from ..runtime.kernels import KernelSet, shared

KERNEL = "forward_dynamics_derivatives"


@dataclass(frozen=True)
class Step:
    """One step: ``x`` = x⁺ (…, 2N), ``A`` = ∂x⁺/∂x (…, 2N, 2N), ``B`` = ∂x⁺/∂u (…, 2N, N)."""
    x: np.ndarray
    A: np.ndarray
    B: np.ndarray


def dynamics_kernels(kernels, backend: str = "c", params=None) -> KernelSet:
    """A kernel set with ``forward_dynamics_derivatives``: ``kernels`` itself, or the shared handle of a robot."""
    if isinstance(kernels, KernelSet):
        if KERNEL not in kernels.quantities:
            raise ValueError(f"these kernels of {kernels.robot.name} have no {KERNEL}; load them with "
                             f"kinegen.load(robot, kernels=[{KERNEL!r}, ...])")
        return kernels
    return shared(model_of(kernels), backend=backend, params=params, kernels=[KERNEL])


def continuous(kernels, x, u) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ẋ = f(x, u) = [q̇; q̈] and its Jacobians f_x (…, 2N, 2N), f_u (…, 2N, N)."""
    k = dynamics_kernels(kernels)
    x, u = np.asarray(x, dtype=float), np.asarray(u, dtype=float)
    n = k.dof
    q, qd = x[..., :n], x[..., n:]
    d = getattr(k, KERNEL)(q, qd, u)
    if not np.all(np.isfinite(d.qdd)):
        raise SingularError(f"forward dynamics of '{k.robot.name}' is not finite at this state "
                            "(singular mass matrix)")
    lead = x.shape[:-1]
    fx = np.zeros(lead + (2 * n, 2 * n))
    fx[..., :n, n:] = np.eye(n)
    fx[..., n:, :n] = d.dqdd_dq
    fx[..., n:, n:] = d.dqdd_dqd
    fu = np.zeros(lead + (2 * n, n))
    fu[..., n:, :] = d.dqdd_dtau
    return np.concatenate([qd, d.qdd], axis=-1), fx, fu


def euler_step(kernels, x, u, dt: float) -> Step:
    """Semi-implicit Euler: q̇⁺ = q̇ + dt q̈, q⁺ = q + dt q̇⁺, with ∂x⁺/∂x and ∂x⁺/∂u."""
    k = dynamics_kernels(kernels)
    x = np.asarray(x, dtype=float)
    n = k.dof
    f, fx, fu = continuous(k, x, u)
    eye = np.eye(n)
    qd_next = x[..., n:] + dt * f[..., n:]
    dqd_dx = dt * fx[..., n:, :]  # ∂q̇⁺/∂x = [0, I] + dt ∂q̈/∂x
    dqd_dx[..., :, n:] += eye
    dqd_du = dt * fu[..., n:, :]
    dq_dx = dt * dqd_dx  # ∂q⁺/∂x = [I, 0] + dt ∂q̇⁺/∂x
    dq_dx[..., :, :n] += eye
    A = np.concatenate([dq_dx, dqd_dx], axis=-2)
    B = np.concatenate([dt * dqd_du, dqd_du], axis=-2)
    return Step(np.concatenate([x[..., :n] + dt * qd_next, qd_next], axis=-1), A, B)


def rk4_step(kernels, x, u, dt: float) -> Step:
    """Classical RK4 with u held over the step, and the Jacobians of the scheme by the chain rule."""
    k = dynamics_kernels(kernels)
    x = np.asarray(x, dtype=float)
    eye = np.eye(x.shape[-1])
    stages = []  # (k_i, dk_i/dx, dk_i/du)
    for c in (0.0, 0.5, 0.5, 1.0):
        if stages:
            kp, kx, ku = stages[-1]
            xi, jx, ju = x + c * dt * kp, eye + c * dt * kx, c * dt * ku
        else:
            xi, jx, ju = x, eye, 0.0
        f, fx, fu = continuous(k, xi, u)
        stages.append((f, fx @ jx, fx @ ju + fu if stages else fu))
    w = (1.0, 2.0, 2.0, 1.0)
    step = lambda i: sum(wi * s[i] for wi, s in zip(w, stages)) * (dt / 6)
    return Step(x + step(0), eye + step(1), step(2))


INTEGRATORS = {"euler": euler_step, "rk4": rk4_step}
