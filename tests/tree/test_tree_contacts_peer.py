"""Contacts on Solo-12's feet, and the optional peer test against Pinocchio (skipped without ``pin``)."""
from __future__ import annotations

import numpy as np
import pytest

import kinegen
from kinegen.errors import ModelError
from trees import ROBOTS, kernels, reference, states

FEET = ["FL_FOOT", "HR_FOOT"]


def test_constrained_forward_dynamics_holds_the_feet(solo):
    q, v, _, tau = states(solo, 11)
    res = kinegen.tree.constrained_forward_dynamics(solo, q, v, tau, FEET)
    assert res.a.shape == (3, 18) and res.forces.shape == (3, 2, 3)
    k = kernels(solo, "c")
    A = kinegen.tree.contact_jacobian(solo, q, FEET)
    assert A.shape == (3, 6, 18) and np.array_equal(A[:, 3:], k.jacobian(q)[:, 3, :3])
    feet = [solo.tip_index(f) for f in FEET]
    ref = reference(solo)
    for i in range(3):
        accel = k.jacobian(q[i])[feet, :3] @ res.a[i] + k.jacobian_bias(q[i], v[i])[feet, :3]
        assert np.abs(accel).max() < 1e-9  # the contact points do not accelerate
        residual = (ref.mass_matrix(q[i]) @ res.a[i] + ref.rnea(q[i], v[i], 0 * v[i]) - tau[i]
                    - A[i].T @ res.forces[i].ravel())
        assert np.abs(residual).max() < 1e-9  # M a + h = tau + A^T lambda
    held = kinegen.tree.constrained_forward_dynamics(solo, q[0], v[0], tau[0], FEET, alpha=2.0, beta=3.0,
                                                    positions=k.fk(q[0])[feet, :3, 3] + 0.01)
    Jv = (k.jacobian(q[0])[feet, :3] @ v[0])
    accel = k.jacobian(q[0])[feet, :3] @ held.a + k.jacobian_bias(q[0], v[0])[feet, :3]
    assert np.allclose(accel, -4.0 * Jv - 9.0 * 0.01 * -1, atol=1e-9)  # Baumgarte: -2 alpha pdot - beta^2 (p - p_ref)
    with pytest.raises(ModelError, match="no tip named 'nose'"):
        kinegen.tree.contact_jacobian(solo, q, ["nose"])


PIN_ROBOTS = ["solo12", "talos_legs"]


@pytest.mark.parametrize("name", PIN_ROBOTS)
def test_equal_to_pinocchio(name, request):
    pin = pytest.importorskip("pinocchio")
    robot = request.getfixturevalue("solo" if name == "solo12" else "talos")
    model = pin.buildModelFromUrdf(str(ROBOTS / f"{name}.urdf"), pin.JointModelFreeFlyer())
    data = model.createData()
    assert [model.names[i] for i in range(2, model.njoints)] == robot.joint_names
    k = kernels(robot, "c" if name == "solo12" else "numpy")  # Talos: the NumPy kernels (no second C build)
    rng = np.random.default_rng(5)
    for _ in range(3):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        v, a, tau = rng.normal(size=(3, model.nv))
        assert np.abs(k.rnea(q, v, a) - pin.rnea(model, data, q, v, a)).max() < 1e-10
        M = pin.crba(model, data, q)
        assert np.abs(k.mass_matrix(q) - (np.triu(M) + np.triu(M, 1).T)).max() < 1e-10
        assert np.abs(k.forward_dynamics(q, v, tau) - pin.aba(model, data, q, v, tau)).max() < 1e-9
        pin.computeJointJacobians(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        T, J = k.fk(q), k.jacobian(q)
        for i, tip in enumerate(robot.tip_names):
            fid = model.getFrameId(tip)
            assert np.abs(T[i] - data.oMf[fid].homogeneous).max() < 1e-12
            assert np.abs(J[i] - pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)).max() < 1e-12
        pin.forwardKinematics(model, data, q, v, 0 * v)
        pin.updateFramePlacements(model, data)
        bias = k.jacobian_bias(q, v)
        for i, tip in enumerate(robot.tip_names):
            acc = pin.getFrameClassicalAcceleration(model, data, model.getFrameId(tip), pin.LOCAL_WORLD_ALIGNED)
            assert np.abs(bias[i] - acc.vector).max() < 1e-10
        assert np.abs(k.center_of_mass(q) - pin.centerOfMass(model, data, q)).max() < 1e-12
        assert np.abs(k.com_jacobian(q) - pin.jacobianCenterOfMass(model, data, q)).max() < 1e-12
        Ag = pin.ccrba(model, data, q, v)
        assert np.abs(k.centroidal_momentum_matrix(q) - Ag).max() < 1e-10
        assert np.abs(k.centroidal_momentum(q, v) - data.hg.vector).max() < 1e-10
        q1 = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        assert np.abs(kinegen.integrate(robot, q, v, 0.1) - pin.integrate(model, q, 0.1 * v)).max() < 1e-12
        assert np.abs(kinegen.difference(robot, q, q1) - pin.difference(model, q, q1)).max() < 1e-10


def test_fixed_base_equal_to_pinocchio():
    """Solo-12 read without a free flyer (a fixed-base tree) against Pinocchio's fixed-base model of the
    same URDF: inverse dynamics, the mass matrix, forward dynamics and the tip Jacobians."""
    pin = pytest.importorskip("pinocchio")
    robot = kinegen.robot(str(ROBOTS / "solo12.urdf"))
    assert not robot.floating and robot.nq == robot.nv == 12
    model = pin.buildModelFromUrdf(str(ROBOTS / "solo12.urdf"))
    data = model.createData()
    assert [model.names[i] for i in range(1, model.njoints)] == robot.joint_names
    k = kinegen.load(robot, backend="numpy", kernels=["rnea", "mass_matrix", "forward_dynamics", "jacobian"])
    rng = np.random.default_rng(11)
    for _ in range(3):
        q, v, a = rng.uniform(-1, 1, (3, 12))
        assert np.abs(k.rnea(q, v, a) - pin.rnea(model, data, q, v, a)).max() < 1e-10
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        assert np.abs(k.mass_matrix(q) - M).max() < 1e-10
        tau = rng.uniform(-1, 1, 12)
        assert np.abs(k.forward_dynamics(q, v, tau) - pin.aba(model, data, q, v, tau)).max() < 1e-9
        pin.computeJointJacobians(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        J = k.jacobian(q)
        for i, tip in enumerate(robot.tip_names):
            expected = pin.getFrameJacobian(model, data, model.getFrameId(tip), pin.LOCAL_WORLD_ALIGNED)
            assert np.abs(J[i] - expected).max() < 1e-12
