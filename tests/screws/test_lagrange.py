"""Lagrangian dynamics, the third derivation: M = sum J_i^T M_i J_i, the Coriolis matrix from the
Christoffel symbols, gravity from the potential, against the kernels and the expm/complex-step oracle."""
import numpy as np
import pytest

import kinegen
from kinegen.kind import builtin_names
from kinegen.model.numeric import numeric_chain
from kinegen.reference import screws as ref


def _scaled(a, b) -> float:
    return float(np.abs(a - b).max() / max(1.0, np.abs(b).max()))


@pytest.mark.parametrize("name", builtin_names("serial"))
def test_lagrangian_mass_matrix_and_gravity_equal_newton_euler_and_the_oracle(name):
    robot = kinegen.robot(name)
    k = kinegen.load(robot, backend="numpy",
                     kernels=["mass_matrix", "gravity", "mass_matrix_lagrange", "gravity_lagrange", "potential_energy"])
    chain = numeric_chain(robot)
    q = np.random.default_rng(4).uniform(-np.pi, np.pi, (3, robot.dof))
    ML, gL, V = k.mass_matrix_lagrange(q), k.gravity_lagrange(q), k.potential_energy(q)
    assert _scaled(ML, k.mass_matrix(q)) < 1e-10 and _scaled(gL, k.gravity(q)) < 1e-10
    for i, x in enumerate(q):
        M, N = ref.mass_matrix(chain, x), ref.gravity(chain, x)
        assert _scaled(ML[i], M) < 1e-10 and _scaled(gL[i], N) < 1e-10
        assert abs(V[i, 0] - ref.potential(chain, x).real) < 1e-10 * max(1.0, abs(V[i, 0]))


@pytest.mark.parametrize("name", ["planar2r", "puma560"])  # the POE PUMA has the DH one's M (test_poe_files)
def test_coriolis_matrix_christoffel_skew_symmetry_and_coriolis_vector(name):
    robot = kinegen.robot(name)
    k = kinegen.load(robot, backend="numpy", kernels=["coriolis", "coriolis_matrix"])
    chain = numeric_chain(robot)
    q, qd = np.random.default_rng(8).uniform(-np.pi, np.pi, (2, 4, robot.dof))
    C = k.coriolis_matrix(q, qd)
    assert C.shape == (4, robot.dof, robot.dof)
    assert _scaled(np.einsum("nij,nj->ni", C, qd), k.coriolis(q, qd)) < 1e-10  # C qd = the coriolis vector
    for i in range(len(q)):
        _, C_ref, _ = ref.lagrangian(chain, q[i], qd[i])  # Christoffel symbols by complex steps of M
        assert _scaled(C[i], C_ref) < 1e-10
        S = ref.mass_matrix_rate(chain, q[i], qd[i]) - 2 * C[i]
        assert np.abs(S + S.T).max() < 1e-10 * max(1.0, np.abs(S).max())  # Mdot - 2C skew (MLS Lemma 4.2)
