"""Inverse velocity and acceleration kernels: round trips and the bias J̇q̇ against the reference."""
from pathlib import Path

import numpy as np
import pytest

import kinegen
import kinegen.pipeline
from kinegen.errors import ModelError, SingularError
from kinegen.model import numeric_chain
from kinegen.reference import differential as rd

from helpers import relative_error

DATA = Path(__file__).resolve().parents[1] / "data"
ARMS = ["puma560", "puma560_report", "handbook6r", str(DATA / "puma_variant.toml")]
# the kernels these tests use; without jacobian_det the singularity check takes det J numerically
# (the kernel's own path is test_singular_configuration_raises_with_the_condition_number, by name)
DIFFERENTIAL = ["jacobian", "jacobian_bias", "inverse_velocity", "inverse_acceleration"]


def load(robot, backend):
    return kinegen.load(robot, backend=backend, kernels=[q for q in DIFFERENTIAL if q in kinegen.pipeline.quantities(robot)])


@pytest.mark.parametrize("backend", ["c", "numpy"])
@pytest.mark.parametrize("name", ARMS + ["planar2r", str(DATA / "mixed_modified.toml")], ids=lambda p: Path(p).stem)
def test_bias_is_the_tool_acceleration_at_zero_qdd(name, backend, rng):
    robot = kinegen.robot(name)
    k = load(robot, backend)
    chain = numeric_chain(robot)
    tool = np.zeros(3) if chain.tool is None else chain.tool[0]
    for _ in range(3):
        q, qd = rng.uniform(-1.5, 1.5, (2, robot.dof))
        _, _, a, alpha = rd.motion(chain, q, qd, np.zeros(robot.dof), robot.dof, tool)
        assert relative_error(k.jacobian_bias(q, qd), np.r_[a, alpha]) < 1e-8


@pytest.mark.parametrize("backend", ["c", "numpy"])
@pytest.mark.parametrize("name", ARMS, ids=lambda p: Path(p).stem)
def test_round_trip_along_random_trajectories(name, backend, rng):
    robot = kinegen.robot(name)
    k = load(robot, backend)
    c0, c1, c2, c3 = rng.uniform(-1, 1, (4, 6))
    t = np.linspace(0, 1, 25)[:, None]
    q, qd, qdd = c0 + c1 * t + c2 * t ** 2 + c3 * t ** 3, c1 + 2 * c2 * t + 3 * c3 * t ** 2, 2 * c2 + 6 * c3 * t
    J = k.jacobian(q)
    V = np.einsum("nij,nj->ni", J, qd)
    A = np.einsum("nij,nj->ni", J, qdd) + k.jacobian_bias(q, qd)
    keep = kinegen.ik.condition_number(k, q) < 1e6
    assert keep.sum() > 10
    assert relative_error(kinegen.ik.inverse_velocity(k, q[keep], V[keep]), qd[keep]) < 1e-9
    assert relative_error(kinegen.ik.inverse_acceleration(k, q[keep], qd[keep], A[keep]), qdd[keep]) < 1e-9


def test_singular_configuration_raises_with_the_condition_number():
    q = np.array([0.1, 0.2, 0.3, 0.4, 0.0, 0.6])
    with pytest.raises(SingularError, match="condition number"):
        kinegen.ik.inverse_velocity("puma560", q, np.ones(6))
    with pytest.raises(SingularError, match="sample 1"):
        kinegen.ik.inverse_acceleration("puma560", np.stack([q + 0.3, q]), np.zeros((2, 6)), np.ones((2, 6)))


def test_closed_form_beats_a_dense_solve_in_operations():
    ops = kinegen.count("puma560", "inverse_velocity")
    jac = kinegen.count("puma560", "jacobian")
    # forming J alone costs about as much as the whole closed-form solve; eliminating 6x6 adds ~190 flops
    assert ops.flops < jac.flops + 60


def test_non_square_jacobian_is_a_model_error():
    with pytest.raises(ModelError, match="six joints"):
        kinegen.ik.inverse_velocity("planar2r", np.zeros(2), np.zeros(6))
