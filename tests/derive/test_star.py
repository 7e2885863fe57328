"""Rosa & Paul kinematics (seed 000) against finite differences of the dense reference FK."""
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import kinegen
from kinegen.kind import builtin_names
from kinegen.model import numeric_chain
from kinegen.pipeline import derive
from kinegen.reference import differential as rd

from helpers import relative_error

DATA = Path(__file__).resolve().parents[1] / "data"
ROBOTS = builtin_names("serial") + [str(DATA / "mixed_modified.toml"), str(DATA / "puma560_paul_schaffa.toml")]


@pytest.fixture(params=ROBOTS, ids=lambda p: Path(p).stem)
def serial(request):
    return kinegen.robot(request.param)


def states(robot, rng, n=3):
    return rng.uniform(-1.5, 1.5, (n, 3, robot.dof))


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_jacobians_match_central_differences(serial, backend, rng):
    k = kinegen.load(serial, backend=backend)
    chain = numeric_chain(serial)
    tool = np.zeros(3) if chain.tool is None else chain.tool[0]
    for q, _, _ in states(serial, rng):
        assert relative_error(k.jacobian(q), rd.jacobian(chain, q, serial.dof, tool)) < 1e-8
        lj = k.link_jacobians(q)
        for m in range(serial.dof):
            assert relative_error(lj[m], rd.jacobian(chain, q, m + 1, np.zeros(3))) < 1e-8
        if serial.points:
            pj = k.point_jacobians(q)
            for i, (link, x) in enumerate(chain.points):
                assert relative_error(pj[i], rd.jacobian(chain, q, link, x)) < 1e-8


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_velocities_and_accelerations_along_random_trajectories(serial, backend, rng):
    k = kinegen.load(serial, backend=backend)
    chain = numeric_chain(serial)
    for q, qd, qdd in states(serial, rng):
        lv, la = k.link_velocities(q, qd), k.link_accelerations(q, qd, qdd)
        for m in range(serial.dof):
            v, w, a, alpha = rd.motion(chain, q, qd, qdd, m + 1, np.zeros(3))
            assert relative_error(lv[m], np.r_[v, w]) < 1e-8  # omega from Poisson: Rdot R^T
            assert relative_error(la[m], np.r_[a, alpha]) < 1e-8
        if serial.points:
            pv, pa = k.point_velocities(q, qd), k.point_accelerations(q, qd, qdd)
            for i, (link, x) in enumerate(chain.points):
                v, _, a, _ = rd.motion(chain, q, qd, qdd, link, x)
                assert relative_error(pv[i], v) < 1e-8 and relative_error(pa[i], a) < 1e-8


def test_star_matrices_and_rates_match_dense_products(serial, rng):
    k = kinegen.load(serial)
    chain = numeric_chain(serial)
    for q, qd, _ in states(serial, rng):
        qs, qsd = k.star_matrices(q), k.star_rates(q, qd)
        assert relative_error(qs, rd.star_matrices(chain, q)) < 1e-12
        assert relative_error(qsd, rd.star_rates(chain, q, qd)) < 1e-12
        for m in (qs, qsd):
            block = m[:, :3, :3]
            assert np.array_equal(block, -np.swapaxes(block, 1, 2))  # skew, exactly
            assert not m[:, 3, :].any()


def test_statics_recursion_equals_virtual_work(serial, rng):
    k = kinegen.load(serial)
    chain = numeric_chain(serial)
    for q, _, _ in states(serial, rng):
        w = rng.normal(size=(serial.dof, 6))
        tau = k.statics(q, w)
        assert relative_error(tau, k.statics_virtual_work(q, w)) < 1e-12
        assert relative_error(tau, rd.statics(chain, q, w)) < 1e-8
    # batches of states and wrenches
    q = rng.uniform(-1, 1, (5, serial.dof))
    w = rng.normal(size=(5, serial.dof, 6))
    assert relative_error(k.statics(q, w), np.array([k.statics(a, b) for a, b in zip(q, w)])) < 1e-15


def test_statics_of_a_one_link_arm_by_hand():
    from kinegen.kind import parse_robot
    arm = parse_robot('name = "one"\n[[joints]]\ntype = "R"\nalpha = 0\na = 0.5\nd = 0\n')
    k = kinegen.load(arm)
    # a downward force f on the tip (the link's COM is the frame origin, at the tip) needs +f l to hold
    w = np.array([[0.0, -2.0, 0.0, 0.0, 0.0, 0.0]])
    assert k.statics(np.zeros(1), w) == pytest.approx([1.0])
    assert k.statics(np.array([np.pi / 2]), w) == pytest.approx([0.0], abs=1e-15)


@pytest.mark.parametrize("name", builtin_names("serial"))
def test_star_blocks_are_skew_symbolically(name):
    r = kinegen.robot(name)
    for quantity in ("star_matrices", "star_rates"):
        (m,) = derive(r, quantity).inlined()
        for k in range(r.dof):
            block = m[4 * k:4 * k + 3, :3]
            assert (block + block.T).applyfunc(sp.expand) == sp.zeros(3, 3)
            assert list(m[4 * k + 3, :]) == [0, 0, 0, 0]


def test_dense_similarity_transform_is_skew_and_equals_the_star_form():
    """Q* = T Q T^-1 with T^-1 = [R^T, -R^T p] is skew for any 3x3 R (symbolically); for a proper
    rotation its dual vector is R's third column, which is what the kernels use."""
    R = sp.Matrix(3, 3, sp.symbols("r0:9", real=True))
    p = sp.Matrix(sp.symbols("p0:3", real=True))
    T = sp.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    Tinv = sp.eye(4)
    Tinv[:3, :3], Tinv[:3, 3] = R.T, -R.T * p
    Q = sp.zeros(4, 4)
    Q[0, 1], Q[1, 0] = -1, 1
    star = (T * Q * Tinv).applyfunc(sp.expand)
    assert (star[:3, :3] + star[:3, :3].T).applyfunc(sp.expand) == sp.zeros(3, 3)
    dual = sp.Matrix([star[2, 1], star[0, 2], star[1, 0]])
    assert (dual - R[:, 0].cross(R[:, 1])).applyfunc(sp.expand) == sp.zeros(3, 1)  # n x o = a
    assert (star[:3, 3] - p.cross(dual)).applyfunc(sp.expand) == sp.zeros(3, 1)


def test_paul_schaffa_form_gives_the_dh_kinematics(rng):
    dh, ps = kinegen.robot("puma560"), kinegen.robot(DATA / "puma560_paul_schaffa.toml")
    kd, kp = kinegen.load(dh), kinegen.load(ps)
    q = rng.uniform(-3, 3, (20, 6))
    qd = rng.uniform(-1, 1, (20, 6))
    assert relative_error(kp.fk(q), kd.fk(q)) < 1e-13
    assert relative_error(kp.jacobian(q), kd.jacobian(q)) < 1e-13
    assert relative_error(kp.points(q), kd.points(q)[:, 1:]) < 1e-13
    assert relative_error(kp.point_velocities(q, qd), kd.point_velocities(q, qd)[:, 1:]) < 1e-13
    assert kinegen.count(ps, "fk") == kinegen.count(dh, "fk")


def test_puma560_jacobian_within_published_best_count():
    # SYM's customized PUMA 560 manipulator Jacobian: 71 flops (Mu + Ad), sin/cos aside
    c = kinegen.count("puma560", "jacobian")
    assert c.flops <= 71 and c.div == 0


def test_star_matrix_costs_match_the_structure():
    """A revolute Q* is its axis (free) plus t = p x z (6 Mu + 3 Ad); a prismatic one is free."""
    from kinegen.derive.star import Chain
    from kinegen.ir import Builder
    from kinegen.opcount import count_expr
    gen = kinegen.robot(DATA / "mixed_modified.toml")
    c = Chain(gen, numeric=False, b=Builder())
    before = len(c.b.assignments)
    w, t = c.star(3)  # revolute, general frame
    added = c.b.assignments[before:]
    total = sum((count_expr(rhs) for _, rhs in added), start=kinegen.opcount.OpCount())
    assert (total.mul, total.add) == (6, 3)
    before = len(c.b.assignments)
    c.star(2)  # prismatic
    assert len(c.b.assignments) == before
