"""ZYZ Euler angles and the tool-pose problems (PUMA report Section 1.6)."""
import numpy as np
import pytest

import kinegen
from kinegen.ik import matrix_to_zyz, pose_to_matrix, tool_pose, joints_for_pose, zyz_to_matrix
from kinegen.reference.kinematics import rot_y, rot_z


def test_matrix_is_rz_ry_rz_and_the_angles_come_back(rng):
    a = rng.uniform([-3, 0.01, -3], [3, 3.13, 3], (200, 3))
    R = zyz_to_matrix(a)
    ref = np.array([rot_z(x)[:3, :3] @ rot_y(y)[:3, :3] @ rot_z(z)[:3, :3] for x, y, z in a])
    assert np.abs(R - ref).max() < 1e-14
    assert np.abs(matrix_to_zyz(R) - a).max() < 1e-12


@pytest.mark.parametrize("theta2", [0.0, np.pi])
def test_degenerate_case_keeps_the_free_combination_of_the_current_angles(theta2):
    R = zyz_to_matrix([0.9, theta2, -0.4])
    prev = np.array([0.2, theta2, 0.1])
    out = matrix_to_zyz(R, prev=prev)
    assert np.abs(zyz_to_matrix(out) - R).max() < 1e-12
    sgn = 1.0 if theta2 == 0.0 else -1.0
    assert out[0] - sgn * out[2] == pytest.approx(prev[0] - sgn * prev[2])
    assert out[1] == theta2


def test_tool_pose_round_trip_on_the_report_robot(rng):
    k = kinegen.load("puma560_report")
    q = rng.uniform(-2, 2, (20, 6))
    xyz, zyz = tool_pose(k, q)
    assert np.abs(pose_to_matrix(xyz, zyz) - k.fk(q)).max() < 1e-12
    for i in range(20):
        sol = joints_for_pose(k, xyz[i], zyz[i])
        assert sol.valid.sum() == 8
        assert np.abs(k.fk(sol.q) - k.fk(q[i])).max() < 1e-10


def test_bad_angles():
    with pytest.raises(ValueError, match="ZYZ"):
        zyz_to_matrix([0.0, np.nan, 0.0])
