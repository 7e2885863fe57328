"""det J in factored closed form (PUMA report Section 2.3) and the named singular sets."""
import numpy as np
import pytest
import sympy as sp

import kinegen
from kinegen.derive.simplify import compact
from kinegen.derive.singular import determinant_factors


def test_report_determinant_is_reproduced():
    r = kinegen.robot("puma560_report")
    q1, q2, q3, q4, q5, q6 = r.q
    h, l2, b3, l3, l4, dwt = r.param_symbols
    s, c = sp.sin, sp.cos
    printed = -(l2 * s(q5) / 2) * (b3 ** 2 * s(q2 + 2 * q3) - l4 ** 2 * s(q2) - b3 ** 2 * s(q2) - l4 ** 2 * s(q2 + 2 * q3)
                                   + 2 * b3 * l4 * c(q2 + 2 * q3) + l2 * l4 * c(q2 - q3) - b3 * l2 * s(q2 - q3)
                                   + l2 * l4 * c(q2 + q3) + b3 * l2 * s(q2 + q3))
    constant, factors = determinant_factors(r)
    ours = constant * sp.Mul(*(f ** k for f, k in factors))
    assert compact(sp.expand_trig(ours - printed)) == 0


@pytest.mark.parametrize("name", ["puma560", "puma560_report"])
def test_singular_sets_are_named(name):
    names = {s.name: s for s in kinegen.singularities(name)}
    assert {"wrist", "elbow", "shoulder"} <= set(names)
    assert names["wrist"].factor == sp.sin(sp.Symbol("q5", real=True))
    assert not names["elbow"].factor.has(sp.Symbol("q2", real=True))


@pytest.mark.parametrize("name", ["puma560", "puma560_report", "handbook6r"])
def test_jacobian_det_kernel_is_the_determinant(name, rng):
    k = kinegen.load(name)
    for q in rng.uniform(-3, 3, (10, 6)):
        assert k.jacobian_det(q)[0] == pytest.approx(np.linalg.det(k.jacobian(q)), rel=1e-9, abs=1e-12)
    wrist = rng.uniform(-3, 3, 6)
    wrist[4] = 0.0  # s5 = 0: wrist lock
    assert abs(k.jacobian_det(wrist)[0]) < 1e-12
