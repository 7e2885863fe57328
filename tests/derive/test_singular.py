"""det J in factored closed form (PUMA report Section 2.3), the named singular sets, and the
straight-line form (shared-minor Laplace expansion) for arms without that structure."""
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import kinegen
from kinegen.derive.simplify import compact
from kinegen.derive.determinant import straight_line
from kinegen.derive.singular import determinant_factors
from kinegen.ir.evaluate import evaluator
from kinegen.pipeline import derive

DATA = Path(__file__).resolve().parents[1] / "data"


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


@pytest.mark.parametrize("name", ["puma560", "puma560_report", "handbook6r", "ur5"])
def test_jacobian_det_kernel_is_the_determinant(name, rng):
    k = kinegen.load(name)
    for q in rng.uniform(-3, 3, (10, 6)):
        assert k.jacobian_det(q)[0] == pytest.approx(np.linalg.det(k.jacobian(q)), rel=1e-9, abs=1e-12)
    wrist = rng.uniform(-3, 3, 6)
    wrist[4] = 0.0  # s5 = 0: wrist lock
    assert abs(k.jacobian_det(wrist)[0]) < 1e-12


@pytest.mark.parametrize("name", ["puma560", "ur5", "handbook6r", "kr5_like.toml", "puma560_paul_schaffa.toml",
                                  "puma_variant.toml"])
def test_straight_line_form_is_the_determinant_in_every_convention(name, rng):
    """Standard and modified DH, Paul-Schaffa placements, offsets, base and tool frames: the
    expansion in its cheapest frame and column order is det J, sign included."""
    r = kinegen.robot(DATA / name if name.endswith(".toml") else name)
    kernel = straight_line(r)
    q = rng.uniform(-3, 3, (16, 6))
    got = evaluator(kernel, r.param_values)(q=q)[0][:, 0]
    want = np.linalg.det(kinegen.load(r, backend="numpy", kernels=["jacobian"]).jacobian(q))
    assert np.max(np.abs(got - want)) < 1e-12 * max(1.0, np.max(np.abs(want)))


@pytest.mark.parametrize("name", ["puma560", "ur5"])
def test_factored_form_is_kept_and_said(name):
    kernel = derive(kinegen.robot(name), "jacobian_det")
    assert kernel.meta["form"] == "factored" and "within budget" in kernel.meta["why"]
    found = kinegen.singularities(name)
    assert found.complete and found.kernel.meta["form"] == "factored"
