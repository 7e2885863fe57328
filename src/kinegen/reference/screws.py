"""Product-of-exponentials kinematics and Lagrangian dynamics, plain NumPy/SciPy (the test oracle).

Independent of the closed forms the kernels use: exponentials are ``scipy.linalg.expm`` of the 4x4
twist matrices ξ̂ = [[ω̂, v], [0, 0]] (Handbook ch. 5 eq. 5.2), the home twists come from the dense
reference FK at q = 0 (axis z and origin o of each joint's axis frame: revolute ξ = (−ω × o, ω),
prismatic (z, 0), eq. 5.6), and derivatives of the mass matrix are complex-step derivatives
(Im f(q + i h e_k) / h, exact to rounding: no subtractive cancellation), not symbolic ones.

* fk(q) = exp(ξ̂₁q₁) … exp(ξ̂ₙqₙ) g(0) (eq. 5.7); spatial Jacobian columns Ad(exp(ξ̂₁q₁) … exp(ξ̂ⱼ₋₁qⱼ₋₁)) ξⱼ
  (eq. 5.8); body Jacobian columns Ad((exp(B̂ⱼ₊₁qⱼ₊₁) … exp(B̂ₙqₙ))⁻¹) Bⱼ, B = Ad(g(0)⁻¹) ξ (eq. 5.9).
* Lagrange (Murray, Li & Sastry 1994 Sec. 4.3): M(q) = Σᵢ Jᵢᵀ 𝕄ᵢ Jᵢ with Jᵢ the body
  Jacobian of a frame at link i's centre of mass and 𝕄ᵢ = diag(mᵢ I₃, 𝓘ᵢ); Christoffel symbols
  Γᵢⱼₖ = ½ (∂Mᵢⱼ/∂qₖ + ∂Mᵢₖ/∂qⱼ − ∂Mⱼₖ/∂qᵢ), C(q, q̇)ᵢⱼ = Σₖ Γᵢⱼₖ q̇ₖ; gravity N = ∂V/∂q with
  V = −Σᵢ mᵢ gᵀ cᵢ(q).
"""
from __future__ import annotations

import numpy as np
from scipy.linalg import expm

from .kinematics import base_matrix, fk as dense_fk, link_transforms

STEP = 1e-30  # complex step


def hat(xi: np.ndarray) -> np.ndarray:
    """ξ̂ of ξ = (v, ω) (Handbook eq. 5.2)."""
    v, w = xi[:3], xi[3:]
    out = np.zeros((4, 4), dtype=np.result_type(xi, float))
    out[:3, :3] = [[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]
    out[:3, 3] = v
    return out


def adjoint(g: np.ndarray) -> np.ndarray:
    """Ad(g) = [[R, p̂ R], [0, R]] (6x6; MLS Sec. 2.4)."""
    R, p = g[:3, :3], g[:3, 3]
    ph = hat(np.concatenate([np.zeros(3), p]))[:3, :3]
    out = np.zeros((6, 6), dtype=g.dtype)
    out[:3, :3], out[:3, 3:], out[3:, 3:] = R, ph @ R, R
    return out


def inverse(g: np.ndarray) -> np.ndarray:
    out = np.eye(4, dtype=g.dtype)
    out[:3, :3] = g[:3, :3].T
    out[:3, 3] = -g[:3, :3].T @ g[:3, 3]
    return out


def home_twists(chain) -> np.ndarray:
    """(N, 6) joint twists [v; ω] in the base frame at q = 0, from the dense FK."""
    n = len(chain.types)
    frames = [base_matrix(chain)] + list(link_transforms(chain, np.zeros(n)))
    out = []
    for k, kind in enumerate(chain.types, start=1):
        f = frames[k - 1] if chain.convention == "standard" else frames[k]
        z, o = f[:3, 2], f[:3, 3]
        out.append(np.concatenate([-np.cross(z, o), z]) if kind == "R" else np.concatenate([z, np.zeros(3)]))
    return np.array(out)


def _exps(twists: np.ndarray, q) -> list[np.ndarray]:
    return [expm(hat(xi) * qk) for xi, qk in zip(twists, q)]


def fk(chain, q) -> np.ndarray:
    """exp(ξ̂₁q₁) … exp(ξ̂ₙqₙ) g(0)."""
    g = np.eye(4)
    for e in _exps(home_twists(chain), q):
        g = g @ e
    return g @ dense_fk(chain, np.zeros(len(q)))


def spatial_jacobian(chain, q) -> np.ndarray:
    """(6, N): column j = Ad(exp(ξ̂₁q₁) … exp(ξ̂ⱼ₋₁qⱼ₋₁)) ξⱼ."""
    twists = home_twists(chain)
    g, cols = np.eye(4), []
    for xi, e in zip(twists, _exps(twists, q)):
        cols.append(adjoint(g) @ xi)
        g = g @ e
    return np.array(cols).T


def body_jacobian(chain, q, home: np.ndarray | None = None, upto: int | None = None, twists=None) -> np.ndarray:
    """(6, N) body Jacobian of the frame whose pose at q = 0 is ``home`` (default the tool) carried by
    link ``upto`` (default N): column j ≤ upto is Ad((exp(B̂ⱼ₊₁qⱼ₊₁) … exp(B̂_upto q_upto))⁻¹) Bⱼ."""
    q = np.asarray(q)
    twists = home_twists(chain) if twists is None else twists
    n = len(twists)
    upto = n if upto is None else upto
    home = dense_fk(chain, np.zeros(n)) if home is None else home
    body = (adjoint(inverse(home)) @ twists.T).T
    out = np.zeros((6, n), dtype=np.result_type(q, float))
    h = np.eye(4, dtype=out.dtype)  # exp(B̂ⱼ₊₁qⱼ₊₁) … exp(B̂_upto q_upto)
    for j in range(upto - 1, -1, -1):
        out[:, j] = adjoint(inverse(h)) @ body[j]
        h = expm(hat(body[j]) * q[j]) @ h
    return out


def _com_homes(chain) -> list[np.ndarray]:
    """Home poses of frames at each link's centre of mass, aligned with the link frame."""
    ts = link_transforms(chain, np.zeros(len(chain.types)))
    out = []
    for t, c in zip(ts, chain.coms):
        g = t.copy()
        g[:3, 3] = t[:3, :3] @ c + t[:3, 3]
        out.append(g)
    return out


def _generalized_inertia(chain, i: int) -> np.ndarray:
    ixx, iyy, izz, ixy, ixz, iyz = chain.inertias[i]
    out = np.zeros((6, 6))
    out[:3, :3] = chain.masses[i] * np.eye(3)
    out[3:, 3:] = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
    return out


def mass_matrix(chain, q) -> np.ndarray:
    """M(q) = Σᵢ Jᵢᵀ 𝕄ᵢ Jᵢ, Jᵢ the body Jacobian of link i's COM frame (MLS Sec. 4.3); q may be complex."""
    q = np.asarray(q)
    twists = home_twists(chain)
    M = 0
    for i, home in enumerate(_com_homes(chain)):
        J = body_jacobian(chain, q, home=home, upto=i + 1, twists=twists)
        M = M + J.T @ _generalized_inertia(chain, i) @ J
    return M


def potential(chain, q) -> complex:
    """V(q) = −Σᵢ mᵢ gᵀ cᵢ(q), cᵢ by the product of exponentials; q may be complex."""
    q = np.asarray(q)
    twists = home_twists(chain)
    g, V = np.eye(4, dtype=np.result_type(q, float)), 0
    for i, (e, home) in enumerate(zip((expm(hat(xi) * qk) for xi, qk in zip(twists, q)), _com_homes(chain))):
        g = g @ e
        V = V - chain.masses[i] * chain.gravity @ (g @ home)[:3, 3]
    return V


def _complex_step(f, q, k: int):
    x = np.asarray(q, dtype=complex).copy()
    x[k] += 1j * STEP
    return np.imag(f(x)) / STEP


def christoffel(chain, q) -> np.ndarray:
    """Γ[i, j, k] = ½ (∂Mᵢⱼ/∂qₖ + ∂Mᵢₖ/∂qⱼ − ∂Mⱼₖ/∂qᵢ) (MLS Sec. 4.3)."""
    n = len(q)
    dM = np.array([_complex_step(lambda x: mass_matrix(chain, x), q, k) for k in range(n)])  # dM[k] = ∂M/∂q_k
    return 0.5 * (np.transpose(dM, (1, 2, 0)) + np.transpose(dM, (1, 0, 2)) - dM)


def lagrangian(chain, q, qd) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, C, N): M(q) q̈ + C(q, q̇) q̇ + N(q) = τ (MLS Sec. 4.3); C q̇ is the Coriolis and centrifugal
    vector, N the gravity torques."""
    q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
    M = mass_matrix(chain, q)
    C = christoffel(chain, q) @ qd
    return M, C, gravity(chain, q)


def mass_matrix_rate(chain, q, qd) -> np.ndarray:
    """Ṁ = Σₖ ∂M/∂qₖ q̇ₖ, the complex-step derivative of M along q̇."""
    x = np.asarray(q, dtype=complex) + 1j * STEP * np.asarray(qd, dtype=float)
    return np.imag(mass_matrix(chain, x)) / STEP


def gravity(chain, q) -> np.ndarray:
    """N(q) = ∂V/∂q by complex steps of the potential."""
    return np.array([_complex_step(lambda x: potential(chain, x), q, k) for k in range(len(q))])
