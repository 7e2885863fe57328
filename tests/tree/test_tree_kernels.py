"""Tree kernels (C and NumPy, fixed and floating base) against the plain-NumPy tree reference."""
from __future__ import annotations

import numpy as np
import pytest

import kinegen
from kinegen.tree.floating import integrate

from trees import ALL, kernels, reference, states

TOL = 1e-10


def close(actual, expected, what):
    scale = max(1.0, float(np.abs(expected).max()))
    err = float(np.abs(np.asarray(actual) - expected).max()) / scale
    assert err < TOL, f"{what}: relative error {err:.3g}"


@pytest.fixture(params=["floating", "fixed"])
def tree_robot(request, solo, branchy):
    return solo if request.param == "floating" else branchy


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_kernels_match_the_reference(tree_robot, backend):
    robot = tree_robot
    k = kernels(robot, backend)
    assert k.quantities == ALL
    ref = reference(robot)
    assert ref.tips == robot.tip_names == (["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"] if robot.floating
                                           else ["shin", "camera", "hand"])
    q, v, a, tau = states(robot, 7 if robot.floating else 8)
    batch = {name: getattr(k, name) for name in ALL}
    T, J = batch["fk"](q), batch["jacobian"](q)
    links = batch["link_transforms"](q)
    rnea, M, fd = batch["rnea"](q, v, a), batch["mass_matrix"](q), batch["forward_dynamics"](q, v, tau)
    for i in range(len(q)):
        poses = ref.poses(q[i])
        close(T[i], ref.fk(q[i]), "fk")
        moving = [n for n, idx in zip(ref.names, ref.index) if idx is not None]
        close(links[i][:, :3, 3], np.array([poses[ref.names.index(n)][:3, 3] for n in moving]), "link origins")
        close(J[i], ref.jacobian(q[i]), "jacobian")
        close(rnea[i], ref.rnea(q[i], v[i], a[i]), "rnea")
        close(batch["gravity"](q[i]), ref.rnea(q[i], 0 * v[i], 0 * v[i]), "gravity")
        close(batch["coriolis"](q[i], v[i]), ref.rnea(q[i], v[i], 0 * v[i], gravity=(0, 0, 0)), "coriolis")
        close(M[i], ref.mass_matrix(q[i]), "mass_matrix")
        close(fd[i], ref.forward_dynamics(q[i], v[i], tau[i]), "forward_dynamics")
        close(batch["center_of_mass"](q[i]), ref.center_of_mass(q[i]), "center_of_mass")
        close(batch["com_jacobian"](q[i]), ref.com_jacobian(q[i]), "com_jacobian")
        close(batch["centroidal_momentum_matrix"](q[i]), ref.centroidal_momentum_matrix(q[i]), "A_G")
        close(batch["centroidal_momentum"](q[i], v[i]), ref.centroidal_momentum(q[i], v[i]), "h_G")
    # Jdot v: the derivative of the reference Jacobian along the motion (central differences)
    h = 1e-5
    for i in range(len(q)):
        dJ = (ref.jacobian(integrate(robot, q[i], v[i], h)) - ref.jacobian(integrate(robot, q[i], v[i], -h))) / (2 * h)
        assert np.abs(batch["jacobian_bias"](q[i], v[i]) - dJ @ v[i]).max() < 1e-6 * max(1, np.abs(dJ @ v[i]).max())


def test_mass_matrix_entries_of_other_branches_are_structural_zeros(solo):
    kernel = kinegen.kind.kind_of(solo).derive(solo, "mass_matrix")
    M = np.array(kernel.outputs[0].entries, dtype=object).reshape(solo.nv, solo.nv)
    legs = [range(6 + 3 * leg, 9 + 3 * leg) for leg in range(4)]
    for i, a in enumerate(legs):
        for j, b in enumerate(legs):
            block = [M[r, c] for r in a for c in b]
            assert all(e == 0 for e in block) == (i != j), (i, j)


def test_tips_order_frames_option_and_base_leaves(solo):
    from trees import ROBOTS
    more = kinegen.robot(ROBOTS / "solo12.urdf", floating_base=True, frames=["FL_UPPER_LEG", "base_link"])
    assert more.tip_names == ["base_link", "FL_UPPER_LEG", "FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]
    assert [t.body for t in more.tips] == [0, 2, 3, 6, 9, 12]
    assert more.parents == solo.parents == (0, 1, 2, 0, 4, 5, 0, 7, 8, 0, 10, 11)
    assert (solo.nq, solo.nv) == (19, 18)
