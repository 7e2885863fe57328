"""The tangent-mode pass (kinegen.ir.tangent) and program splicing (kinegen.ir.compose)."""
from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import kinegen
from kinegen.ir import (Builder, Kernel, Tensor, adjoint, inlined_size, jacobian_by_inlining, optimize, splice,
                        tangent)
from kinegen.opcount import count_kernel

x1, x2, y1, p = sp.symbols("x1 x2 y1 p", real=True)


def small_kernel() -> Kernel:
    """f = (sin(x1) x2 + p, x2^2 / (1 + y1^2), p y1) through named intermediates."""
    b = Builder()
    a = b.let(sp.sin(x1) * x2)
    c = b.let(a + p)
    d = b.let(x2 ** 2 / (1 + y1 ** 2))
    ins = (Tensor("x", (2,), (x1, x2)), Tensor("y", (1,), (y1,)), Tensor("params", (1,), (p,)))
    return optimize(Kernel("f", ins, (Tensor("f", (3,), (c, d, p * y1)),), tuple(b.assignments)))


def test_tangent_equals_the_jacobian_of_the_closed_form():
    k = small_kernel()
    d = tangent(k, ["x", "y"])
    assert [(o.name, o.shape) for o in d.outputs] == [("df_dx", (3, 2)), ("df_dy", (3, 1))]
    (closed,) = k.inlined()
    inl = d.inlined()
    want_x, want_y = closed.jacobian([x1, x2]), closed.jacobian([y1])
    assert sp.simplify(inl[0].reshape(3, 2) - want_x) == sp.zeros(3, 2)
    assert sp.simplify(inl[1].reshape(3, 1) - want_y) == sp.zeros(3, 1)
    assert d.meta["method"] == "tangent"
    assert jacobian_by_inlining(k, ["x", "y"]).meta["method"] == "jacobian"


def test_structural_zeros_are_literal_and_trig_is_shared():
    k = small_kernel()
    d = tangent(k, ["x", "y"])
    dx = d.outputs[0].entries
    assert dx[4] == 0 and dx[5] == 0  # f3 = p y1 does not read x
    assert d.outputs[1].entries[0] == 0  # f1 does not read y
    # d sin(x1) / d x1 is the cos the primal already shares (or one new cos): no third trig call
    assert count_kernel(d).trig <= 2


def test_keep_primal_and_errors():
    k = small_kernel()
    d = tangent(k, ["x"], keep_primal=True, name="f_and_df")
    assert d.name == "f_and_df" and [o.name for o in d.outputs] == ["f", "df_dx"]
    with pytest.raises(ValueError, match="no input named 'z'"):
        tangent(k, ["z"])
    with pytest.raises(ValueError, match="named twice"):
        tangent(k, ["x", "x"])


def test_adjoint_equals_the_tangent():
    """Reverse mode gives the tangent's outputs (same names, shapes, exact zeros) and the closed form's Jacobian."""
    k = small_kernel()
    a, t = adjoint(k, ["x", "y"]), tangent(k, ["x", "y"])
    assert [(o.name, o.shape) for o in a.outputs] == [(o.name, o.shape) for o in t.outputs]
    assert a.meta["method"] == "adjoint"
    (closed,) = k.inlined()
    inl = a.inlined()
    assert sp.simplify(inl[0].reshape(3, 2) - closed.jacobian([x1, x2])) == sp.zeros(3, 2)
    assert sp.simplify(inl[1].reshape(3, 1) - closed.jacobian([y1])) == sp.zeros(3, 1)
    dx = a.outputs[0].entries
    assert dx[4] == 0 and dx[5] == 0 and a.outputs[1].entries[0] == 0
    assert count_kernel(a).trig <= 2
    both = adjoint(k, ["x"], keep_primal=True)
    assert [o.name for o in both.outputs] == ["f", "df_dx"]
    with pytest.raises(ValueError, match="named twice"):
        adjoint(k, ["x", "x"])


def test_adjoint_reads_sines_and_cosines_through_to_the_angle():
    """A rotation by q: d/dq of (c u + s v, c v - s u) is the other component, which the primal holds,
    so the partial through s = sin q and c = cos q costs nothing and the result is exact."""
    q, u, v = sp.symbols("q u v", real=True)
    b = Builder()
    y1 = b.let(sp.cos(q) * u + sp.sin(q) * v)
    y2 = b.let(sp.cos(q) * v - sp.sin(q) * u)
    k = optimize(Kernel("rot", (Tensor("q", (1,), (q,)), Tensor("x", (2,), (u, v))),
                        (Tensor("y", (2,), (y1 * y1 + u, y2 * v)),), tuple(b.assignments)))
    a = adjoint(k, ["q", "x"])
    (closed,) = k.inlined()
    got = a.inlined()
    assert sp.simplify(got[0].reshape(2, 1) - closed.jacobian([q])) == sp.zeros(2, 1)
    assert sp.simplify(got[1].reshape(2, 2) - closed.jacobian([u, v])) == sp.zeros(2, 2)
    assert count_kernel(a).flops <= count_kernel(tangent(k, ["q", "x"])).flops


def test_second_order_by_tangent_over_tangent():
    k = small_kernel()
    h = tangent(tangent(k, ["x"]), ["x"])
    (closed,) = k.inlined()
    got = h.inlined()[0]  # (3, 2, 2) row-major: [i, j, l] = d2 f_i / dx_j dx_l
    for i in range(3):
        want = sp.hessian(closed[i], [x1, x2])
        for j in range(2):
            for m in range(2):
                assert sp.simplify(got[(i * 2 + j) * 2 + m] - want[j, m]) == 0


def test_inlined_size_counts_without_inlining():
    k = small_kernel()
    size = inlined_size(k, 10 ** 6)
    assert size == sum(sum(1 for _ in sp.preorder_traversal(e)) for e in k.inlined()[0])
    assert inlined_size(k, 3) > 3


def test_splice_renames_binds_and_shares_values():
    k = small_kernel()
    known: dict = {}
    body1, out1 = splice(k, {y1: sp.Integer(0)}, "u", known)
    body2, out2 = splice(k, {y1: sp.Integer(0)}, "v", known)
    assert body2 == [] and out1 == out2  # the same program twice: every value reused
    assert all(lhs.name.startswith("_u") for lhs, _ in body1)
    values = {x1: 0.3, x2: -1.2, p: 0.7}
    env = dict(values)
    for lhs, rhs in body1:
        env[lhs] = float(rhs.xreplace(env))
    got = [float(e.xreplace(env)) for e in out1["f"]]
    assert np.allclose(got, [np.sin(0.3) * -1.2 + 0.7, 1.44, 0.0])
    with pytest.raises(ValueError, match="splice tag"):
        splice(k, {}, "s")


def test_derivative_kernels_are_deterministic():
    """Deriving twice gives the same program, name for name (generation is byte-identical)."""
    from kinegen.derive import derivatives
    robot = kinegen.robot("planar2r")
    k = small_kernel()
    assert adjoint(k, ["x", "y"]).assignments == adjoint(k, ["x", "y"]).assignments
    for f in (derivatives.rnea_derivatives, derivatives.jacobian_derivative, derivatives.fk_derivatives,
              derivatives.forward_dynamics_derivatives):
        a, b = f(robot), f(robot)
        assert a.assignments == b.assignments and a.outputs == b.outputs
