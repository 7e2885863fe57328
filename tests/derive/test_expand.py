"""derive.expand: sympy.expand through SymEngine gives the same expression, or SymPy does the work."""
import pytest
import sympy as sp

import kinegen
from kinegen.derive import expand as expand_mod, singular

q = sp.symbols("q1:4", real=True)
a, d = sp.symbols("a d", real=True, positive=True)


def random_product(rng) -> sp.Expr:
    """A product of sums of sin/cos of joint-angle sums times rational coefficients and parameters."""
    atoms = [sp.sin(q[0]), sp.cos(q[1] + q[2]), sp.sin(q[2]) ** 2, a, d, sp.cos(q[0]) * a]
    factor = lambda: sum((sp.Rational(int(rng.integers(-5, 6)), int(rng.integers(1, 4))) * atoms[int(i)]
                          for i in rng.integers(0, len(atoms), 3)), sp.Integer(int(rng.integers(-2, 3))))
    return sp.Mul(*(factor() for _ in range(3)), evaluate=False)


def test_the_same_expression_as_sympy(rng):
    if expand_mod._se is None:
        pytest.skip("symengine is not installed: expand is sympy.expand")
    for _ in range(30):
        e = random_product(rng)
        assert expand_mod.exact_polynomial(e)
        got, want = expand_mod.expand(e), sp.expand(e)
        assert got == want and sp.srepr(got) == sp.srepr(want)
        # the caller's symbols back (a product may cancel to a number: then there are none)
        assert {s.assumptions0.get("real") for s in got.free_symbols} <= {True}


def test_floats_and_other_functions_go_to_sympy(monkeypatch):
    calls = []
    monkeypatch.setattr(expand_mod.sp, "expand", lambda e: calls.append(e) or e.expand())
    for e in ((sp.Float(0.1) * a + q[0]) * (a + d), (sp.sqrt(a) + d) ** 2, (sp.atan2(a, d) + q[0]) * a,
              sp.exp(q[0]) * (a + 1), (a + d) ** -2 * (a + 1)):  # a float, roots, other calls, a denominator
        assert not expand_mod.exact_polynomial(e)
        assert expand_mod.expand(e) == e.expand()
    assert len(calls) == 5


def test_the_factored_determinant_is_the_same_without_symengine(monkeypatch):
    """UR5: the 6x6 determinant path (no spherical wrist), factored through derive.expand."""
    robot = kinegen.robot("ur5")
    singular._FACTORIZATIONS.clear()
    fast = singular.factorization(robot), singular.jacobian_det(robot)
    monkeypatch.setattr(expand_mod, "_se", None)
    singular._FACTORIZATIONS.clear()
    slow = singular.factorization(robot), singular.jacobian_det(robot)
    singular._FACTORIZATIONS.clear()
    assert fast[0] == slow[0] and fast[0].complete
    assert fast[1].assignments == slow[1].assignments and fast[1].outputs == slow[1].outputs
