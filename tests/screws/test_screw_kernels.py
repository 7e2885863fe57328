"""spatial_jacobian and body_jacobian of every built-in serial robot against the expm oracle
(kinegen.reference.screws), and their adjoint relations with fk and the tool-point jacobian."""
from pathlib import Path

import numpy as np
import pytest

import kinegen
from kinegen.kind import builtin_names
from kinegen.model.numeric import numeric_chain
from kinegen.reference import screws as ref

DATA = Path(__file__).resolve().parents[1] / "data"
ROBOTS = builtin_names("serial")  # puma560_poe included
KERNELS = ["fk", "jacobian", "spatial_jacobian", "body_jacobian"]


def adjoint(g):
    out = np.zeros(g.shape[:-2] + (6, 6))
    R, p = g[..., :3, :3], g[..., :3, 3]
    ph = np.zeros(g.shape[:-2] + (3, 3))
    ph[..., 0, 1], ph[..., 0, 2], ph[..., 1, 2] = -p[..., 2], p[..., 1], -p[..., 0]
    ph = ph - np.swapaxes(ph, -1, -2)
    out[..., :3, :3], out[..., :3, 3:], out[..., 3:, 3:] = R, ph @ R, R
    return out


@pytest.mark.parametrize("name", ROBOTS, ids=lambda n: Path(n).stem)
def test_screw_jacobians_match_expm_reference(name):
    robot = kinegen.robot(name)
    k = kinegen.load(robot, backend="numpy", kernels=["spatial_jacobian", "body_jacobian"])
    chain = numeric_chain(robot)
    rng = np.random.default_rng(19)
    q = rng.uniform(-np.pi, np.pi, (6, robot.dof))
    Js, Jb = k.spatial_jacobian(q), k.body_jacobian(q)
    assert Js.shape == Jb.shape == (6, 6, robot.dof)
    for i, x in enumerate(q):
        expected = ref.spatial_jacobian(chain, x)
        scale = max(1.0, np.abs(expected).max())
        assert np.abs(expected - Js[i]).max() < 1e-9 * scale
        assert np.abs(ref.body_jacobian(chain, x) - Jb[i]).max() < 1e-9 * scale
        # J^s = Ad(g) J^b (Handbook eq. 5.9), g the tool pose by the product of exponentials (eq. 5.7)
        assert np.abs(adjoint(ref.fk(chain, x)) @ Jb[i] - Js[i]).max() < 1e-9 * scale


@pytest.mark.parametrize("name", ["puma560", "puma560_poe"])
def test_adjoint_relations_with_fk_and_the_tool_point_jacobian(name):
    robot = kinegen.robot(name)
    k = kinegen.load(robot, backend="numpy", kernels=KERNELS)
    chain = numeric_chain(robot)
    q = np.random.default_rng(5).uniform(-np.pi, np.pi, (20, robot.dof))
    T, J, Js, Jb = k.fk(q), k.jacobian(q), k.spatial_jacobian(q), k.body_jacobian(q)
    assert max(np.abs(ref.fk(chain, x) - t).max() for x, t in zip(q, T)) < 1e-12  # POE fk by expm = fk
    assert np.abs(adjoint(T) @ Jb - Js).max() < 1e-12 * max(1.0, np.abs(Js).max())
    # the tool-point Jacobian is J^s moved to the tool point: J_v = v + w x p_tool, J_w = w
    p = T[:, :3, 3][:, :, None]
    assert np.abs(Js[:, :3] + np.cross(Js[:, 3:], p, axis=1) - J[:, :3]).max() < 1e-12
    assert np.abs(Js[:, 3:] - J[:, 3:]).max() < 1e-12
    # the body Jacobian is the tool-point one in the tool frame: J^b = diag(R^T, R^T) J
    Rt = np.swapaxes(T[:, :3, :3], 1, 2)
    assert np.abs(Rt @ J[:, :3] - Jb[:, :3]).max() < 1e-12 and np.abs(Rt @ J[:, 3:] - Jb[:, 3:]).max() < 1e-12


def test_screw_kernels_are_counted_and_keep_a_form():
    from kinegen.kind import kind_of
    from kinegen.opcount import count_kernel
    robot = kinegen.robot("puma560")
    for q in ("spatial_jacobian", "body_jacobian"):
        kernel = kind_of(robot).derive(robot, q)
        assert kernel.meta["form"] in ("screws", "frames") and count_kernel(kernel).mul > 0
    assert "spatial_jacobian" not in kind_of(robot).selection(robot)  # optional: built when named
