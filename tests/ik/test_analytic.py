"""Closed-form IK (PUMA report Section 1.5): all 8 branches, singular cases, checked against the
dense reference FK."""
from pathlib import Path

import numpy as np
import pytest

import kinegen
import kinegen.pipeline
from kinegen.errors import ModelError
from kinegen.spatial import wrap
from kinegen.kind import parse_robot
from kinegen.model import numeric_chain
from kinegen.reference import kinematics as rk

DATA = Path(__file__).resolve().parents[1] / "data"
ARMS = ["puma560", "puma560_report", "handbook6r", str(DATA / "puma_variant.toml"),
        str(DATA / "puma560_paul_schaffa.toml")]
# what the closed form uses (ik.analytic builds arm_geometry itself): the test arms' other kernels, their
# Jacobian determinant above all (20 s for puma_variant), are checked elsewhere or not needed here
IK = ["fk", "analytic_ik"]


def _reference_fk(robot, q):
    chain = numeric_chain(robot)
    return np.array([rk.fk(chain, x) for x in q.reshape(-1, 6)]).reshape(q.shape[:-1] + (4, 4))


@pytest.mark.parametrize("name", ARMS, ids=lambda p: Path(p).stem)
def test_every_branch_reaches_the_pose_and_the_generator_is_among_them(name, rng):
    robot = kinegen.robot(name)
    k = kinegen.load(robot, kernels=IK)
    Q = rng.uniform(-np.pi, np.pi, (60, 6))
    T = _reference_fk(robot, Q)
    sol = kinegen.ik.analytic(k, T)
    assert sol.q.shape == (60, 8, 6) and sol.valid.shape == (60, 8)
    assert sol.valid.all(), set(sol.reason.ravel())
    err = np.abs(_reference_fk(robot, sol.q) - T[:, None]).max()
    assert err < 1e-10
    nearest = np.abs(wrap(sol.q - Q[:, None])).max(axis=-1).min(axis=1)
    assert nearest.max() < 1e-9
    # the eight rows are eight different configurations, named by their own geometry
    assert all(len(set(names)) == 8 for names in sol.arm)


def test_numpy_backend_and_single_pose_agree_with_c(rng):
    q = rng.uniform(-2, 2, 6)
    T = kinegen.load("puma560").fk(q)
    c = kinegen.ik.analytic("puma560", T)
    n = kinegen.ik.analytic("puma560", T, backend="numpy")
    assert c.q.shape == (8, 6) and c.valid.shape == (8,) and len(c.labels) == 8
    assert np.abs(c.q - n.q).max() < 1e-12
    assert np.abs(wrap(c.nearest(q) - q)).max() < 1e-9


def test_wrist_lock_splits_the_rotation_equally_from_the_previous_configuration():
    r = kinegen.robot("puma560_report")
    k = kinegen.load(r)
    v = {p.name: float(p.value) for p in r.parameters}
    rng = np.random.default_rng(20261215)  # draws of its own: the pose must not depend on other tests' draws
    while True:  # the wrist lock alone: within 1 cm of the elbow (b3 s3 + l4 c3 = 0) or shoulder lock the
        q = rng.uniform(-2, 2, 6)  # ill-conditioned arm solution moves q5 off 0 by more than wrist_tol
        q[4] = 0.0
        elbow = v["b3"] * np.sin(q[2]) + v["l4"] * np.cos(q[2])
        shoulder = v["l2"] * np.cos(q[1]) + v["b3"] * np.cos(q[1] + q[2]) - v["l4"] * np.sin(q[1] + q[2])
        if min(abs(elbow), abs(shoulder)) > 0.01:
            break
    prev = q + np.array([0.05, -0.02, 0.01, 0.3, 0.02, -0.1])
    sol = kinegen.ik.analytic(k, k.fk(q), q_prev=prev)
    assert sol.wrist_lock.sum() == 2  # the generating shoulder/elbow pair, flip and no flip
    assert sol.valid.sum() == 7  # which collapse into one
    locked = sol.valid & sol.wrist_lock
    assert locked.sum() == 1
    for row in sol.q[locked]:
        d4, d6 = wrap(row[3] - prev[3]), wrap(row[5] - prev[5])
        assert abs(abs(d4) - abs(d6)) < 1e-9  # the report: the change is shared equally
    assert np.abs(k.fk(sol.q[sol.valid]) - k.fk(q)).max() < 1e-10
    assert not np.isnan(sol.q).any()


def test_elbow_lock_returns_the_distinct_solutions_only():
    r = kinegen.robot("puma560_report")
    k = kinegen.load(r)
    values = {p.name: float(p.value) for p in r.parameters}
    q = np.array([0.4, 0.3, np.arctan2(-values["l4"], values["b3"]), 0.5, 0.7, 0.2])  # b3 s3 + l4 c3 = 0
    sol = kinegen.ik.analytic(k, k.fk(q))
    assert sol.elbow_lock.any()
    assert sol.valid.sum() == 4
    assert np.abs(k.fk(sol.q[sol.valid]) - k.fk(q)).max() < 1e-10
    assert any("same as row" in x for x in sol.reason)


def test_shoulder_lock_returns_the_distinct_solutions_only():
    r = kinegen.robot("puma560_report")
    k = kinegen.load(r)
    v = {p.name: float(p.value) for p in r.parameters}
    q3 = 0.4  # wrist centre in the plane of axes 1 and 2: l2 c2 + b3 c23 - l4 s23 = 0
    q2 = np.arctan2(v["l2"] + v["b3"] * np.cos(q3) - v["l4"] * np.sin(q3), v["b3"] * np.sin(q3) + v["l4"] * np.cos(q3))
    q = np.array([0.3, q2, q3, 0.5, 0.7, 0.2])
    sol = kinegen.ik.analytic(k, k.fk(q))
    assert sol.shoulder_lock.any() and sol.valid.sum() == 4
    assert np.abs(k.fk(sol.q[sol.valid]) - k.fk(q)).max() < 1e-9


def test_unreachable_pose_has_no_valid_branch_and_a_reason():
    k = kinegen.load("puma560")
    T = k.fk(np.zeros(6))
    T[:3, 3] = [3.0, 0.0, 0.5]
    sol = kinegen.ik.analytic(k, T)
    assert not sol.valid.any() and np.isfinite(sol.q).all()
    assert all("out of reach" in x for x in sol.reason)
    with pytest.raises(kinegen.errors.UnreachableError):
        sol.nearest(np.zeros(6))


def test_bad_poses_are_clear_errors():
    T = np.eye(4)
    for bad, word in [(np.full((4, 4), np.nan), "NaN"), (np.eye(3), "shape"), (np.diag([2.0, 1, 1, 1]), "orthonormal")]:
        with pytest.raises(ValueError, match=word):
            kinegen.ik.analytic("puma560", bad)
    with pytest.raises(ValueError, match="q_prev"):
        kinegen.ik.analytic("puma560", T, q_prev=[0, 0])


def test_arms_without_a_spherical_wrist_have_no_closed_form():
    text = (DATA / "puma_variant.toml").read_text()
    head, joint4 = text.split('d = "d4"\n')[0].rsplit("a = 0\n", 1)
    text = text.replace(f'a = 0\n{joint4}d = "d4"', f'a = 0.05\n{joint4}d = "d4"')
    robot = parse_robot(text)
    assert robot.joints[3].a != 0
    assert "analytic_ik" not in kinegen.pipeline.quantities(robot)
    with pytest.raises(ModelError, match="axes 4, 5, 6"):
        kinegen.ik.analytic(robot, np.eye(4))


def test_without_a_spherical_wrist_inverse_velocity_solves_the_jacobian(rng):
    text = (DATA / "puma_variant.toml").read_text()
    _, joint4 = text.split('d = "d4"\n')[0].rsplit("a = 0\n", 1)
    robot = parse_robot(text.replace(f'a = 0\n{joint4}d = "d4"', f'a = 0.05\n{joint4}d = "d4"'))
    assert "inverse_velocity" not in kinegen.pipeline.quantities(robot)
    k = kinegen.load(robot, kernels=["jacobian", "jacobian_bias"])
    q, qd, qdd = rng.uniform(-1, 1, (3, 6))
    J = k.jacobian(q)
    assert np.abs(kinegen.ik.inverse_velocity(k, q, J @ qd) - qd).max() < 1e-9
    A = J @ qdd + k.jacobian_bias(q, qd)
    assert np.abs(kinegen.ik.inverse_acceleration(k, q, qd, A) - qdd).max() < 1e-9
