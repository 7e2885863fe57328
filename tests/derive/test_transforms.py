import numpy as np
import sympy as sp

import kinegen
from kinegen import reference
from kinegen.derive import transforms
from kinegen.model import numeric_chain
from kinegen.pipeline import derive, quantities


def lambdified(robot, quantity):
    kernel = derive(robot, quantity)
    (matrix,) = kernel.inlined()
    f = sp.lambdify([robot.q, robot.param_symbols], matrix, "numpy")
    shape = kernel.outputs[0].shape
    return lambda q, p: np.asarray(f(q, p), dtype=float).reshape(shape)


def test_symbolic_kernels_match_dense_reference(robot, rng):
    chain = numeric_chain(robot)
    params = robot.default_params()
    cases = {"fk": reference.fk, "link_transforms": reference.link_transforms, "points": reference.points}
    for quantity in [q for q in quantities(robot) if q in cases]:
        f = lambdified(robot, quantity)
        for q in rng.uniform(-np.pi, np.pi, (5, robot.dof)):
            want = cases[quantity](chain, q)
            assert np.allclose(f(q, params), want, rtol=0, atol=1e-12 * max(1, np.abs(want).max()))


def test_puma560_fk_within_published_best_count():
    # SYM's customized PUMA 560 forward kinematics: 69 flops (Mu + Ad), sin/cos aside
    c = kinegen.count("puma560", "fk")
    assert c.flops <= 69
    assert c.div == 0 and c.sqrt == 0 and c.trig == 12  # six sin/cos pairs, q2 + q3 shared


def test_parallel_axes_use_angle_sums():
    r = kinegen.robot("puma560")
    assert transforms.runs(r) == [[1], [2, 3], [4], [5], [6]]
    kernel = derive(r, "fk")
    angles = {rhs.args[0] for _, rhs in kernel.assignments if rhs.func in (sp.sin, sp.cos)}
    assert len(angles) == 6
    assert transforms.runs(kinegen.robot("planar2r")) == [[1, 2]]


def test_numeric_mode_bakes_parameters_in(rng):
    r = kinegen.robot("puma560")
    kernel = derive(r, "fk", numeric=True)
    assert [t.name for t in kernel.inputs] == ["q"]
    (matrix,) = kernel.inlined()
    assert not (matrix.free_symbols & set(r.param_symbols))
    q = rng.uniform(-3, 3, 6)
    f = sp.lambdify([r.q], matrix)
    assert np.allclose(f(q), reference.fk(numeric_chain(r), q), atol=1e-12)


def test_closed_form_is_compact_and_exact():
    r = kinegen.robot("puma560_report")
    m = kinegen.closed_form(r, "fk")
    assert m.shape == (4, 4) and list(m[3, :]) == [0, 0, 0, 1]
    q2, q3 = r.q[1], r.q[2]
    assert m.has(sp.cos(q2 + q3)) and not m.has(sp.cos(q2) * sp.cos(q3))
    # no sin^2 + cos^2 left over: every entry of the rotation has at most 5 terms
    assert all(len(sp.Add.make_args(sp.expand(m[i, j]))) <= 5 for i in range(3) for j in range(3))
    f = sp.lambdify([r.q, r.param_symbols], m)
    q = np.array([0.3, -0.7, 1.1, 0.2, -0.4, 2.0])
    assert np.allclose(f(q, r.default_params()), reference.fk(numeric_chain(r), q), atol=1e-12)


def test_closed_form_of_link_transforms_has_one_block_per_link():
    m = kinegen.closed_form("planar2r", "link_transforms")
    l1, l2 = sp.symbols("l1 l2", real=True)
    q1, q2 = sp.symbols("q1 q2", real=True)
    assert m.shape == (8, 4)
    assert m[6, 3] == 0 and m[7, 3] == 1 and sp.expand(m[4, 3] - (l1 * sp.cos(q1) + l2 * sp.cos(q1 + q2))) == 0
