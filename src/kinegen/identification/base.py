"""``kinegen.base_parameters``: the minimal set of inertial parameters the joint torques depend on,
two ways that must agree (Gautier & Khalil 1990; Gautier 1991):

* symbolically, by the grouping rules (:func:`kinegen.derive.regressor.base_grouping`): named base
  parameters as exact expressions of the standard ones (``ZZ2R = ZZ2 + a2**2*M3 + ...``), the
  standard parameters with no effect, and the combination matrix K (beta = K pi);
* numerically, by the QR decomposition with column pivoting of the standard regressor stacked over
  random states: W P = Q [R1 R2], rank b, beta = pi_1 + R1^-1 R2 pi_2 (Gautier 1991, Eq. 10).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..derive.regressor import base_grouping, parameter_names, parameter_symbols, sample_states
from ..kind import expect_kind, model_of
from ..runtime.kernels import shared
from .parameters import standard_parameters

KERNELS = ("regressor", "regressor_base")  # built together: one bundle, one compile
RANK_TOL = 1e-8  # |R_ii| / |R_11| below this: the column is a combination of the ones before it
ZERO_COLUMN = 1e-10  # a column whose norm is below this fraction of the largest one has no effect


@dataclass(frozen=True)
class NumericBase:
    """Gautier's numeric base: ``rank`` independent columns ``independent`` (standard parameter
    names, in pivot order), ``permutation`` of all columns, ``beta`` = R1^-1 R2 (b x (P - b)),
    ``matrix`` K_qr (b x P, beta_qr = K_qr pi) and the singular values of the scaled stack."""
    rank: int
    permutation: np.ndarray
    independent: tuple[str, ...]
    beta: np.ndarray
    matrix: np.ndarray
    singular_values: np.ndarray


@dataclass(frozen=True)
class BaseParameters:
    """The base parameters of a serial robot: ``names`` with ``expressions`` (exact, in the standard
    parameters ``standard``; robot parameters symbolic), ``matrix`` K (count x P, numeric at the
    robot's parameter values: beta = K pi), ``no_effect``, ``folded`` (combinations found by rank),
    ``qr`` (the numeric way) and ``count``."""
    robot: object
    names: tuple[str, ...]
    expressions: tuple[sp.Expr, ...]
    standard: tuple[str, ...]
    no_effect: tuple[str, ...]
    folded: tuple[str, ...]
    matrix: np.ndarray
    qr: NumericBase

    @property
    def count(self) -> int:
        return len(self.names)

    def values(self, pi=None) -> np.ndarray:
        """beta = K pi for a standard parameter vector (default: the robot file's data)."""
        pi = standard_parameters(self.robot) if pi is None else np.asarray(pi, dtype=float)
        return self.matrix @ pi

    def table(self) -> list[tuple[str, str]]:
        """(name, expression) rows, as the README lists them: terms collected by the robot's geometric
        parameters (``a2**2*(M2 + M3 + ...)``)."""
        geometry = [p.symbol for p in self.robot.parameters]
        monomials = sorted({m for e in self.expressions for term in sp.Add.make_args(e)
                            for m in [sp.Mul(*[f for f in sp.Mul.make_args(term) if f.free_symbols & set(geometry)])]
                            if m != 1}, key=sp.default_sort_key)
        return [(n, sp.sstr(sp.collect(e, monomials))) for n, e in zip(self.names, self.expressions)]


def base_parameters(robot_or_name, backend: str = "c") -> BaseParameters:
    """The base parameters of a serial robot (module docstring); the numeric QR uses the robot's
    parameter values and the ``regressor`` kernel of ``backend``. Computed once per robot model."""
    robot = expect_kind(model_of(robot_or_name), "serial", "base_parameters")
    key = (robot.fingerprint, backend)
    if key not in _BASES:
        _BASES[key] = _base_parameters(robot, backend)
    return _BASES[key]


_BASES: dict[tuple, BaseParameters] = {}


def _base_parameters(robot, backend: str) -> BaseParameters:
    group = base_grouping(robot, False)
    symbols = parameter_symbols(robot)
    values = robot.param_values
    k = np.array([[float(sp.diff(e, s).xreplace(values)) for s in symbols] for e in group.expressions])
    return BaseParameters(robot=robot, names=group.names, expressions=group.expressions,
                          standard=tuple(parameter_names(robot)), no_effect=group.no_effect,
                          folded=group.folded, matrix=k.reshape(len(group.names), len(symbols)),
                          qr=numeric_base(robot, backend))


def stacked_regressor(robot, q, qd, qdd, kernel: str = "regressor", backend: str = "c") -> np.ndarray:
    """Y(q_s, qd_s, qdd_s) of every sample stacked to (samples * N, columns), sample-major."""
    k = shared(robot, backend, kernels=list(KERNELS) if kernel in KERNELS else [kernel])
    y = getattr(k, kernel)(np.atleast_2d(q), np.atleast_2d(qd), np.atleast_2d(qdd))
    return np.asarray(y).reshape(-1, np.asarray(y).shape[-1])


def numeric_base(robot, backend: str = "c") -> NumericBase:
    """Gautier 1991: QR with column pivoting of the regressor stacked over random states, columns
    scaled to unit norm (the rank decision does not depend on units); zero columns (and columns of
    rounding noise only) have no effect."""
    from scipy.linalg import qr

    w = stacked_regressor(robot, *sample_states(robot), backend=backend)
    scale = np.linalg.norm(w, axis=0)
    negligible = scale <= ZERO_COLUMN * scale.max()  # rounding noise (cos(pi/2) ~ 6e-17): no effect
    w[:, negligible] = 0.0
    scale[negligible] = 1.0
    ws = w / scale
    _, r, perm = qr(ws, mode="economic", pivoting=True)
    diag = np.abs(np.diag(r))
    rank = int(np.sum(diag > RANK_TOL * diag[0])) if diag.size and diag[0] > 0 else 0
    r1, r2 = r[:rank, :rank], r[:rank, rank:]
    beta_scaled = np.linalg.solve(r1, r2) if rank else np.zeros((0, w.shape[1]))
    beta = beta_scaled * scale[perm[rank:]] / scale[perm[:rank], None]  # back to unscaled columns
    kq = np.zeros((rank, w.shape[1]))
    kq[np.arange(rank), perm[:rank]] = 1.0
    kq[:, perm[rank:]] = beta
    names = parameter_names(robot)
    return NumericBase(rank=rank, permutation=perm, independent=tuple(names[i] for i in perm[:rank]),
                       beta=beta, matrix=kq,
                       singular_values=np.linalg.svd(ws, compute_uv=False))
