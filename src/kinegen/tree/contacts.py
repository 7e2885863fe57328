"""Point contacts of a tree's tips (feet): the contact Jacobian and constrained forward dynamics.

Each contact is a tip held with zero linear acceleration (a point foot, no friction cone): the rows of
A are the linear rows [v] of the tip Jacobians (world axes), and the KKT system
M a + h = tau + Aᵀ λ, A a = γ (Murray-Li-Sastry eq. 6.5) is solved by
:func:`kinegen.solvers.constrained.kkt_forward_dynamics` with γ = −J̇ v (kernel ``jacobian_bias``)
minus the Baumgarte terms 2 α A v + β² (p − p_ref) when asked for. λ (…, m, 3) are the contact
forces the ground exerts on the feet, world axes.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np

from ..errors import ModelError, ShapeError
from ..kind import expect_kind, model_of
from ..runtime.kernels import shared
from ..solvers.constrained import baumgarte_gamma, kkt_forward_dynamics
from .model import KIND

ContactDynamics = namedtuple("ContactDynamics", ["a", "forces"])


def _setup(robot, contacts, backend: str):
    model = expect_kind(model_of(robot), KIND, "contacts")
    names = model.tip_names if contacts is None else contacts
    if isinstance(names, str) or not names or not all(isinstance(n, str) for n in names):
        raise ModelError("contacts is not a list of tip names", source=model.name, field="contacts",
                         value=repr(contacts)[:80], expected="some of " + ", ".join(model.tip_names))
    unknown = [n for n in names if n not in model.tip_names]
    if unknown:
        raise ModelError(f"no tip named {unknown[0]!r}", source=model.name, field="contacts", value=unknown[0],
                         expected="some of " + ", ".join(model.tip_names))
    return model, [model.tip_names.index(n) for n in names], shared(model, backend)


def contact_jacobian(robot, q, contacts=None, backend: str = "c") -> np.ndarray:
    """The linear rows of the chosen tips' Jacobians stacked (…, 3 m, nv), world axes (all tips by default)."""
    model, idx, k = _setup(robot, contacts, backend)
    J = k.jacobian(q)[..., idx, :3, :]
    return J.reshape(J.shape[:-3] + (3 * len(idx), model.nv))


def constrained_forward_dynamics(robot, q, v, tau, contacts=None, *, alpha: float = 0.0, beta: float = 0.0,
                                 positions=None, backend: str = "c") -> ContactDynamics:
    """(a, forces) with the chosen tips' linear accelerations zero (plus Baumgarte terms: −2 α ṗ and, with
    ``positions`` (m, 3) the contact points to hold, −β² (p − positions)); forces (…, m, 3)."""
    model, idx, k = _setup(robot, contacts, backend)
    m = len(idx)
    q, v, tau = (np.asarray(x, dtype=float) for x in (q, v, tau))
    J = k.jacobian(q)[..., idx, :3, :]
    A = J.reshape(J.shape[:-3] + (3 * m, model.nv))
    bias = k.jacobian_bias(q, v)[..., idx, :3].reshape(v.shape[:-1] + (3 * m,))
    error = None
    if positions is not None:
        ref = np.asarray(positions, dtype=float)
        if ref.shape[-2:] != (m, 3):
            raise ShapeError(f"positions has shape {ref.shape}; expected ({m}, 3) or (n, {m}, 3)")
        error = (k.fk(q)[..., idx, :3, 3] - ref).reshape(v.shape[:-1] + (3 * m,))
    gamma = baumgarte_gamma(bias, np.einsum("...ij,...j->...i", A, v), error, alpha=alpha, beta=beta)
    h = k.rnea(q, v, np.zeros_like(v))
    a, lam = kkt_forward_dynamics(k.mass_matrix(q), h, tau, A, gamma)
    return ContactDynamics(a, lam.reshape(lam.shape[:-1] + (m, 3)))
