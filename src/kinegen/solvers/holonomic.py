"""Serial robots with holonomic constraints and impacts (Handbook ch. 5 Secs. 5.4, 5.5; Murray, Li &
Sastry 1994 Sec. 6.1), on top of the generic KKT solver :mod:`kinegen.solvers.constrained`.

A constraint is h(q) = 0 with A(q) = ∂h/∂q and the bias Ȧ q̇, evaluated from the generated kernels:

* ``{"type": "plane", "normal": n, "point": c}``: the tool point (or the point of interest named by
  ``"at"``) stays on the plane nᵀ (p − c) = 0: A = nᵀ J_v, Ȧq̇ = nᵀ (J̇ q̇)_v (one row);
* ``{"type": "point", "point": c}``: it stays at c: h = p − c, A = J_v, Ȧq̇ = (J̇ q̇)_v (three rows);
* a Python callable ``f(q, qd) -> (h, A, Adot_qd)`` for one sample ((m,), (m, N), (m,)).

J_v and J̇q̇ are ``jacobian`` and ``jacobian_bias`` (tool point) or ``point_jacobians`` and
``point_accelerations(q, qd, 0)`` (a point of interest). With Baumgarte's stabilization
(``alpha``, ``beta``) the constraint accelerations are A q̈ = −Ȧq̇ − 2α A q̇ − β² h.
"""
from __future__ import annotations

from collections.abc import Sequence
import numpy as np

from ..errors import ModelError
from ..ik.common import kernels_for, robot_of
from ..model.constraints import Constraint, parse_constraint
from .constrained import baumgarte_gamma, impact_map, kkt_forward_dynamics, kkt_inverse_dynamics

def constraints_of(k, constraints, model=None) -> list:
    """The constraints given, or the robot file's ``[[constraints]]`` (of ``model``, default k's robot)."""
    if constraints is None:
        constraints = getattr(model if model is not None else k.robot, "constraints", ())
    if isinstance(constraints, (dict,)) or callable(constraints):
        constraints = [constraints]
    out = [c if isinstance(c, Constraint) else parse_constraint(c, f"constraints[{i}]")
           for i, c in enumerate(constraints)]
    if not out:
        raise ModelError("no constraints", field="constraints", expected="at least one constraint "
                         "(the robot file's [[constraints]] or the constraints= argument)")
    for c in out:
        if isinstance(c, Constraint) and c.at != "tool" and c.at not in k.point_names:
            raise ModelError(f"robot '{k.robot.name}' has no point '{c.at}'", field="constraints.at", value=c.at,
                             expected="'tool' or one of " + (", ".join(k.point_names) or "(no points)"))
    return out


def evaluate(k, constraints: Sequence, q: np.ndarray, qd: np.ndarray):
    """(h, A, Ȧq̇) stacked over the constraints for a batch q, qd (n, N): (n, m), (n, m, N), (n, m)."""
    hs, As, bs = [], [], []
    zeros = np.zeros_like(q)
    cache = {}

    def point(at: str):
        if at not in cache:
            if at == "tool":
                cache[at] = (k.fk(q)[:, :3, 3], k.jacobian(q)[:, :3], k.jacobian_bias(q, qd)[:, :3])
            else:
                i = k.point_index(at)
                cache[at] = (k.points(q)[:, i], k.point_jacobians(q)[:, i, :3],
                             k.point_accelerations(q, qd, zeros)[:, i])
        return cache[at]

    for c in constraints:
        if isinstance(c, Constraint):
            p, Jv, bias = point(c.at)
            hs.append((p - c.target) @ c.rows.T)
            As.append(np.einsum("kj,njd->nkd", c.rows, Jv))
            bs.append(bias @ c.rows.T)
        else:
            parts = [c(qi, qdi) for qi, qdi in zip(q, qd)]
            hs.append(np.array([np.atleast_1d(np.asarray(p[0], dtype=float)) for p in parts]))
            As.append(np.array([np.atleast_2d(np.asarray(p[1], dtype=float)) for p in parts]))
            bs.append(np.array([np.atleast_1d(np.asarray(p[2], dtype=float)) for p in parts]))
    return np.concatenate(hs, axis=1), np.concatenate(As, axis=1), np.concatenate(bs, axis=1)


def _batch(k, *arrays):
    single = np.ndim(arrays[0]) == 1
    return single, [np.atleast_2d(np.asarray(a, dtype=float)) for a in arrays]


def _out(single: bool, *arrays):
    return tuple(a[0] for a in arrays) if single else arrays


def constrained_forward_dynamics(robot, q, qd, tau, constraints=None, *, alpha: float = 0.0, beta: float = 0.0,
                                 backend: str = "c", params=None) -> tuple[np.ndarray, np.ndarray]:
    """``kinegen.constrained_forward_dynamics``: (q̈, λ) with M q̈ + C q̇ + g = τ + Aᵀλ and
    A q̈ = −Ȧq̇ − 2α A q̇ − β² h (Murray-Li-Sastry Sec. 6.1; one sample (N,) or a batch (n, N))."""
    k = kernels_for(robot, backend, params)
    single, (q, qd, tau) = _batch(k, q, qd, tau)
    cons = constraints_of(k, constraints, robot_of(robot))
    h, A, bias = evaluate(k, cons, q, qd)
    gamma = baumgarte_gamma(bias, np.einsum("nmd,nd->nm", A, qd), h, alpha, beta)
    bias_forces = k.rnea(q, qd, np.zeros_like(q))  # C q̇ + g
    qdd, lam = kkt_forward_dynamics(k.mass_matrix(q), bias_forces, tau, A, gamma)
    return _out(single, qdd, lam)


def constrained_inverse_dynamics(robot, q, qd, qdd, constraints=None, *, passive=None, backend: str = "c",
                                 params=None) -> tuple[np.ndarray, np.ndarray]:
    """``kinegen.constrained_inverse_dynamics``: (τ, λ) with M q̈ + C q̇ + g = τ + Aᵀλ; τ of least norm,
    or τ = 0 on the ``passive`` joints (a boolean mask or indices: the unactuated joints of a
    cut-open closed chain, whose constraint forces λ then carry the loop)."""
    k = kernels_for(robot, backend, params)
    single, (q, qd, qdd) = _batch(k, q, qd, qdd)
    cons = constraints_of(k, constraints, robot_of(robot))
    _, A, _ = evaluate(k, cons, q, qd)
    mask = None
    if passive is not None:
        mask = np.zeros(k.dof, dtype=bool)
        mask[np.asarray(passive)] = True
    tau, lam = kkt_inverse_dynamics(k.mass_matrix(q), k.rnea(q, qd, np.zeros_like(q)), qdd, A, tau_free=mask)
    return _out(single, tau, lam)


def impact(robot, q, qd_minus, A, e: float = 0.0, *, backend: str = "c", params=None) -> np.ndarray:
    """``kinegen.impact``: q̇⁺ = q̇⁻ − M⁻¹Aᵀ(AM⁻¹Aᵀ)⁻¹(1 + e)Aq̇⁻ (Handbook Sec. 5.5) for a contact with
    constraint Jacobian ``A`` ((m, N), or (n, m, N) for a batch; or constraints as for
    :func:`constrained_forward_dynamics`, whose A is evaluated at q) and restitution ``e`` in [0, 1]."""
    k = kernels_for(robot, backend, params)
    single, (q, qd) = _batch(k, q, qd_minus)
    specs = A is None or callable(A) or isinstance(A, (dict, Constraint)) or (
        isinstance(A, (list, tuple)) and len(A) > 0 and all(callable(c) or isinstance(c, (dict, Constraint)) for c in A))
    if specs:  # constraints (or the robot file's, for None): A evaluated at q
        _, A, _ = evaluate(k, constraints_of(k, A, robot_of(robot)), q, qd)
    qd_plus, _ = impact_map(k.mass_matrix(q), np.asarray(A, dtype=float), qd, e)
    return qd_plus[0] if single else qd_plus
