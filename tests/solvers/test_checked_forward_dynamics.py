"""The checked forward dynamics: the kernel's numbers where M(q) is well conditioned, a SingularError
naming the sample where it is not (the raw kernel gives ±inf/NaN there)."""
import numpy as np
import pytest

import kinegen
from kinegen.errors import SingularError
from kinegen.solvers import forward_dynamics

from helpers import relative_error


def test_checked_forward_dynamics_is_the_kernel_and_names_the_bad_sample(rng):
    k = kinegen.load("puma560")
    q, qd, tau = rng.uniform(-1, 1, (3, 5, 6))
    got = forward_dynamics("puma560", q, qd, tau)
    assert relative_error(got, k.forward_dynamics(q, qd, tau)) < 1e-14
    assert relative_error(k.rnea(q, qd, got), tau) < 1e-10  # it is the inverse of inverse dynamics
    assert forward_dynamics(k, q[0], qd[0], tau[0]).shape == (6,)
    cond = np.linalg.cond(k.mass_matrix(q))
    with pytest.raises(SingularError, match="sample 0: .*condition number"):
        forward_dynamics(k, q, qd, tau, max_condition=float(cond.min()) / 2)
    bad = q.copy()
    bad[3, 1] = np.nan
    with pytest.raises(SingularError, match="sample 3"):
        forward_dynamics(k, bad, qd, tau)
    with pytest.raises(SingularError, match="no forward dynamics"):
        forward_dynamics("puma560_report", q[0], qd[0], tau[0])
