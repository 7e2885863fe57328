"""Physical plausibility of a rigid body's rotational inertia, shared by the TOML and URDF readers.

A 3x3 inertia about the centre of mass is that of some rigid body iff it is symmetric, positive
semi-definite and its principal moments satisfy the triangle inequalities I1 + I2 >= I3 (each
moment integrates a sum of two squared coordinates, so none exceeds the sum of the other two).

Decision: a violation is a hard :class:`ModelError`, not a warning, but only when rounding of the
numbers as written cannot explain it. Data is usually printed with a few digits (``0.02``), and a
thin rod or plate sits exactly on the boundary, so a fixed relative tolerance either refuses
honest rounded data or lets typos through. The tolerance is therefore a bound on the change of
I1 + I2 - I3 that rounding each entry to its last written digit (half a unit of that digit,
see :func:`half_unit`) can cause: by Lidskii's theorem Σ|Δλ_i| is at most the nuclear norm of
the change ΔI, which is at most the sum of the 2-norms of its columns (exact for a change of
one diagonal entry); plus :data:`TRIANGLE_RTOL` of the largest moment for floating point.
Zeros, integers and expressions count as exact. Reduced or published data that is knowingly not
a rigid body (a planar model giving only Izz, the Armstrong PUMA 560 table) opts out with
``physical=False`` (robot-file key ``inertia_check = "psd"``): only positive semi-definiteness
is then required.
"""
from __future__ import annotations

import math
import re

import numpy as np

from ..errors import ModelError

TRIANGLE_RTOL = 1e-9
PSD_RTOL = 1e-12
SYMMETRY_RTOL = 1e-12
DECIMAL = re.compile(r"\s*[+-]?(?=\.?\d)\d*(?:\.(?P<frac>\d*))?(?:[eE](?P<exp>[+-]?\d+))?\s*\Z")


def half_unit(literal: object) -> float:
    """Half a unit in the last written digit of a decimal number (``"0.02"`` and ``0.02`` give 0.005,
    ``"1.5e-3"`` 5e-05); 0 for zeros, integers (also integer-valued floats) and anything else."""
    if isinstance(literal, int):  # bools too
        return 0.0
    if isinstance(literal, float):
        if not math.isfinite(literal) or literal.is_integer():
            return 0.0
        literal = repr(literal)
    if not isinstance(literal, str) or len(literal) > 64:
        return 0.0
    m = DECIMAL.match(literal)
    frac = (m["frac"] or "") if m else ""
    if m is None or float(literal) == 0 or (not frac and m["exp"] is None):
        return 0.0
    exponent = int(m["exp"] or 0) - len(frac)
    return 0.5 * 10.0 ** min(max(exponent, -400), 300)


def principal_moments(matrix: np.ndarray) -> np.ndarray:
    """The principal moments (eigenvalues) of a symmetric 3x3 inertia, ascending."""
    return np.linalg.eigvalsh(np.asarray(matrix, dtype=float))


def triangle_tolerance(moments: np.ndarray, rounding: np.ndarray | None) -> float:
    """How far below zero I1 + I2 - I3 may be: a bound on what changing each entry by at most
    ``rounding`` (3x3, >= 0) can do to it (Σ|Δλ_i| <= nuclear norm of ΔI <= Σ column 2-norms),
    plus floating-point slack."""
    slack = TRIANGLE_RTOL * float(np.abs(moments).max())
    if rounding is None:
        return slack
    r = np.abs(np.asarray(rounding, dtype=float))
    return slack + float(np.linalg.norm(r, axis=0).sum())


def check_inertia(matrix: np.ndarray, *, source: str | None, joint: int | str | None = None,
                  field: str = "inertia", value: object = None, physical: bool = True,
                  rounding: np.ndarray | None = None) -> np.ndarray:
    """Refuse (ModelError naming ``source``, ``joint``, ``field`` and ``value``) an inertia about the
    COM that is not finite, not symmetric, not positive semi-definite or, with ``physical``,
    violates the triangle inequalities of its principal moments by more than the rounding of its
    entries explains (``rounding``: 3x3 half-units of the last written digits, e.g. from
    :func:`half_unit`; None for exact data). Returns the principal moments, ascending."""
    def fail(message: str, expected: str) -> ModelError:
        return ModelError(message, source=source, joint=joint, field=field, value=value, expected=expected)

    try:
        m = np.array(matrix, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise fail("inertia is not a matrix of real numbers", "a 3x3 matrix of finite real numbers") from None
    if m.shape != (3, 3) or not np.all(np.isfinite(m)):
        raise fail("inertia is not a finite 3x3 matrix", "a 3x3 matrix of finite real numbers")
    if np.abs(m - m.T).max() > SYMMETRY_RTOL * float(np.abs(m).max()):
        raise fail("inertia matrix is not symmetric", "I[i][j] == I[j][i]")
    eig = principal_moments(m)
    if eig[0] < -PSD_RTOL * max(1.0, float(np.abs(eig).max())):
        raise fail("inertia is not positive semi-definite",
                   "principal moments >= 0 (order Ixx, Iyy, Izz, Ixy, Ixz, Iyz about the COM)")
    if physical and eig[0] + eig[1] - eig[2] < -triangle_tolerance(eig, rounding):
        moments = ", ".join(f"{v:.6g}" for v in eig)
        raise fail(f"principal moments {moments} violate the triangle inequality I1 + I2 >= I3, beyond the "
                   "rounding of the numbers as written: no rigid body has this inertia",
                   "each principal moment at most the sum of the other two; for reduced or published "
                   "data that is not a rigid body, inertia_check = 'psd' (robot-file key or URDF import option)")
    return eig
