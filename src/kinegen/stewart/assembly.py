"""Every real assembly mode of a 3-6 platform for given leg lengths (the design problem).

Legs i, j sharing platform point B_k put B_k on a circle about the axis A_iA_j (centre c_k,
radius r_k): B_k = c_k + r_k (cos φ_k e_k + sin φ_k f_k). The three distances ‖B_k − B_l‖ of the
plate give three equations, biquadratic in the half-angle tangents t_k = tan(φ_k / 2):
F01(t0, t1) = F12(t1, t2) = F20(t2, t0) = 0. Eliminating t1 (a 2x2 resultant, degree 4 in t0 and
t2) and then t2 (a 6x6 Sylvester resultant) leaves one polynomial of degree 16 in t0 (Merlet
Sec. III-D: "a sixteenth-order polynomial"). Its coefficients are interpolated exactly from
values at 32 roots of unity (FFT); every real root is substituted back, turned into a pose and
refined by Newton to a leg residual below 1e-10. Every real solution of the equations is a real
root of the resultant, so none is missed; candidates that do not refine are dropped.
"""
from __future__ import annotations

import numpy as np

from ..errors import ModelError
from .model import Platform
from .newton import DirectResult, check_legs, newton
from .poses import pose_from_points

SAMPLES = 32            # > 16: the resultant is recovered exactly, the rest of the spectrum checks it
ANGLE_ORIGIN = 0.3      # rad: the circles' angle origin, off the vertical so no mode sits at t = ∞
REFINE_TOL = 1e-11
IMAG_TOL = 1e-3         # near-real roots are tried; Newton decides


class AssemblyModes(list):
    """The real assembly modes (DirectResult, each converged), sorted by decreasing z of C, with
    ``reason`` (why there are none, else ''), ``polynomial`` (the 16 + 1 coefficients in t0,
    lowest first) and ``roots`` (all its complex roots)."""
    reason: str = ""
    polynomial: np.ndarray
    roots: np.ndarray

    @property
    def above_base(self) -> list:
        """The modes with C above the base plane (z > 0)."""
        return [m for m in self if m.pose[2, 3] > 0]


_BASIS = np.array([[1.0, 0.0, 1.0],     # 1 · (1 + t²)
                   [1.0, 0.0, -1.0],    # cos φ · (1 + t²) = 1 − t²
                   [0.0, 2.0, 0.0]])    # sin φ · (1 + t²) = 2t


_PRODUCT = np.zeros((9, 5))      # coefficients of a product of two quadratics: x_i y_j -> t^(i + j)
for _i in range(3):
    for _j in range(3):
        _PRODUCT[3 * _i + _j, _i + _j] = 1.0


def circles(p: Platform, rho: np.ndarray):
    """(centres (3, 3), in-plane axes e (3, 3), f (3, 3), radii (3,)) or the reason there are none."""
    c, e, f, r = [], [], [], []
    for i, j in p.pairs:
        a_i, a_j = p.base[i], p.base[j]
        d = np.linalg.norm(a_j - a_i)
        u = (a_j - a_i) / d
        s = (rho[i] ** 2 - rho[j] ** 2 + d * d) / (2 * d)
        r2 = rho[i] ** 2 - s * s
        if not r2 > 0:
            return f"legs {i + 1} and {j + 1} cannot meet at one platform point ({rho[i]:.6g} and " \
                   f"{rho[j]:.6g} with their base points {d:.6g} apart)"
        up = np.array([0.0, 0.0, 1.0]) if abs(u[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        e0 = up - (up @ u) * u
        e0 /= np.linalg.norm(e0)
        f0 = np.cross(u, e0)
        e.append(np.cos(ANGLE_ORIGIN) * e0 + np.sin(ANGLE_ORIGIN) * f0)
        f.append(np.cross(u, e[-1]))
        c.append(a_i + s * u)
        r.append(np.sqrt(r2))
    return np.array(c), np.array(e), np.array(f), np.array(r)


def distance_equation(ck, fk, gk, cl, fl, gl, length) -> np.ndarray:
    """Coefficients F[a, b] of t_k^a t_l^b in (1 + t_k²)(1 + t_l²) (‖B_k − B_l‖² − L²) = 0,
    B = c + cos φ f + sin φ g (f, g the circle's radius vectors)."""
    delta = ck - cl
    A = np.array([[delta @ delta + fk @ fk + fl @ fl - length ** 2, -2 * delta @ fl, -2 * delta @ gl],
                  [2 * delta @ fk, -2 * fk @ fl, -2 * fk @ gl],
                  [2 * delta @ gk, -2 * gk @ fl, -2 * gk @ gl]])
    return _BASIS.T @ A @ _BASIS


def resultant_polynomial(F01, F12, F20) -> np.ndarray:
    """Coefficients (17,) of R(t0) = Res_t2(Res_t1(F01, F12), F20), lowest degree first."""
    t0 = np.exp(2j * np.pi * np.arange(SAMPLES) / SAMPLES)
    powers = t0[:, None] ** np.arange(3)
    a = powers @ F01                      # (N, 3): F01 as a quadratic in t1, coefficients a_b(t0)
    b = F12                               # rows: power of t1; columns: power of t2
    # Res_t1 = (a2 b0 − a0 b2)² − (a2 b1 − a1 b2)(a1 b0 − a0 b1), polynomials in t2 (columns)
    m = lambda i, j: a[:, i:i + 1] * b[j] - a[:, j:j + 1] * b[i]
    conv = lambda x, y: (x[:, :, None] * y[:, None, :]).reshape(len(x), 9) @ _PRODUCT
    g = conv(m(2, 0), m(2, 0)) - conv(m(2, 1), m(1, 0))      # (N, 5) in t2
    h = powers @ F20.T                    # (N, 3): F20 as a quadratic in t2, coefficients in t0
    syl = np.zeros((SAMPLES, 6, 6), dtype=complex)
    for row in range(2):                  # Sylvester matrix, highest power first
        syl[:, row, row:row + 5] = g[:, ::-1]
    for row in range(4):
        syl[:, 2 + row, row:row + 3] = h[:, ::-1]
    values = np.linalg.det(syl)
    coeffs = np.fft.fft(values) / SAMPLES
    return coeffs.real


def assembly_modes(k, rho) -> AssemblyModes:
    """``forward(..., method="all")``: every real assembly mode, each refined by Newton."""
    p = k.platform
    if p.pairs is None:
        raise ModelError("method 'all' needs a 3-6 platform; this one is 6-6", source=p.source, field="legs",
                         expected="three pairs of legs sharing a platform point (TSSM)")
    rho, why = check_legs(p, rho)
    out = AssemblyModes()
    out.polynomial, out.roots = np.zeros(17), np.zeros(0, dtype=complex)
    if why:
        out.reason = why
        return out
    geo = circles(p, rho)
    if isinstance(geo, str):
        out.reason = geo
        return out
    c, e, f, r = geo
    fv, gv = e * r[:, None], f * r[:, None]
    P = p.platform[[i for i, _ in p.pairs]]
    L = lambda kk, ll: np.linalg.norm(P[kk] - P[ll])
    F = {(kk, ll): distance_equation(c[kk], fv[kk], gv[kk], c[ll], fv[ll], gv[ll], L(kk, ll))
         for kk, ll in ((0, 1), (1, 2), (2, 0))}
    coeffs = resultant_polynomial(F[0, 1], F[1, 2], F[2, 0])
    out.polynomial = coeffs[:17].copy()
    poly = coeffs[:17]
    top = np.max(np.abs(poly))
    nz = np.nonzero(np.abs(poly) > 1e-13 * top)[0]
    roots = np.roots(poly[: nz[-1] + 1][::-1]) if len(nz) > 1 else np.zeros(0, dtype=complex)
    out.roots = roots
    real = roots[np.abs(roots.imag) <= IMAG_TOL * (1 + np.abs(roots))].real
    poses = pose_from_points(P, _back_substitute(real, F, c, fv, gv))
    poses = poses[np.all(np.isfinite(poses), axis=(1, 2))]
    found: list = []
    for T, iterations, res in _refine(k, rho, poses):
        if not any(np.abs(T - m.pose).max() < 1e-6 * (1 + np.abs(m.pose).max()) for m in found):
            found.append(DirectResult(T, iterations, True, res, "", "all"))
    found.sort(key=lambda m: (-round(m.pose[2, 3], 9), round(m.pose[0, 3], 9), round(m.pose[1, 3], 9)))
    out.extend(found)
    if not found:
        out.reason = "no real assembly mode for these leg lengths"
    return out


def _back_substitute(t0s: np.ndarray, F: dict, c, fv, gv) -> np.ndarray:
    """Points B (n, 3, 3) for each real root t0: t2 from F20(t2, t0) = 0 and t1 from F01(t0, t1) = 0,
    of each quadratic's two roots the pair that best satisfies F12(t1, t2) = 0."""
    out = []
    for t0 in t0s:
        best = None
        for t2 in _quadratic_roots(np.array([1.0, t0, t0 * t0]) @ F[2, 0].T):
            for t1 in _quadratic_roots(np.array([1.0, t0, t0 * t0]) @ F[0, 1]):
                miss = abs(np.array([1.0, t1, t1 * t1]) @ F[1, 2] @ np.array([1.0, t2, t2 * t2]))
                miss /= (1 + t1 * t1) * (1 + t2 * t2)
                if best is None or miss < best[0]:
                    best = (miss, t1, t2)
        if best is not None:
            ts = np.array([t0, best[1], best[2]])
            cs, sn = (1 - ts ** 2) / (1 + ts ** 2), 2 * ts / (1 + ts ** 2)
            out.append(c + cs[:, None] * fv + sn[:, None] * gv)
    return np.array(out).reshape(-1, 3, 3)


def _refine(k, rho: np.ndarray, poses: np.ndarray):
    """(pose, iterations, residual) of each candidate that Newton refines below REFINE_TOL."""
    if k.has_c_solver:
        T, info = k.newton_c_batch(np.tile(rho, (len(poses), 1)), np.ascontiguousarray(poses),
                                   k.newton_options(REFINE_TOL, 50, limits=(0.0, np.inf)))
        return [(T[i], int(info[i, 0]), float(info[i, 1])) for i in range(len(poses)) if info[i, 2] == 0]
    results = [newton(k, rho, T.copy(), REFINE_TOL, 50) for T in poses]
    return [(r.pose, r.iterations, r.residual) for r in results if r.converged]


def _quadratic_roots(q: np.ndarray) -> list[float]:
    """Real roots of q[0] + q[1] t + q[2] t² (the real parts of a near-double pair)."""
    if abs(q[2]) < 1e-14 * max(1.0, np.abs(q).max()):
        return [-q[0] / q[1]] if abs(q[1]) > 0 else []
    disc = q[1] ** 2 - 4 * q[2] * q[0]
    if disc < 0:
        return [-q[1] / (2 * q[2])] if disc > -1e-8 * q[1] ** 2 else []
    s = np.sqrt(disc)
    return [(-q[1] + s) / (2 * q[2]), (-q[1] - s) / (2 * q[2])]
