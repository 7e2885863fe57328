import numpy as np
import pytest
import sympy as sp

from kinegen.model.expr import ExprError, check_identifier, parse_value, show_value

L2 = sp.Symbol("l2", real=True)
SYMS = {"l2": L2}


@pytest.mark.parametrize("text, expected", [
    (0, sp.Integer(0)), (1.5, sp.Rational(3, 2)), (0.4318, sp.Rational(2159, 5000)),
    ("pi/2", sp.pi / 2), ("-l2", -L2), ("deg(90)", sp.pi / 2), ("deg(-160)", -sp.Rational(8, 9) * sp.pi),
    ("sqrt(2)/2", sp.sqrt(2) / 2), ("2*l2**2 - (l2 + 1)", 2 * L2 ** 2 - L2 - 1),
    ("cos(pi/3)", sp.Rational(1, 2)), ("sin(0)", 0), ("1e-3", sp.Rational(1, 1000)),
])
def test_values_parse_exactly(text, expected):
    assert sp.simplify(parse_value(text, SYMS) - expected) == 0


@pytest.mark.parametrize("text, reason", [
    ("__import__('os').system('true')", "not allowed"),
    ("l2.__class__", "not allowed"),
    ("open('x')", "function 'open'"),
    ("exp(1)", "function 'exp'"),
    ("[1, 2]", "not allowed"),
    ("'abc'", "not a number"),
    ("l3", "unknown parameter name 'l3'"),
    ("q1 + 1", "joint variable 'q1'"),
    ("1/0", "division by zero"),
    ("2**100", "exponent"),
    ("l2**l2", "exponent"),
    ("sqrt(-1)", "not real"),
    ("1 +", "not a valid expression"),
    ("lambda: 1", "not allowed"),
    ("True", "not a number"),
    ("x" * 500, "longer than"),
])
def test_rejects_everything_outside_the_whitelist(text, reason):
    with pytest.raises(ExprError) as info:
        parse_value(text, SYMS)
    assert reason in str(info.value)


def test_non_values_rejected():
    for bad in (True, None, [1], {"a": 1}, float("nan"), float("inf")):
        with pytest.raises(ExprError):
            parse_value(bad, SYMS)


@pytest.mark.parametrize("name, ok", [("a2", True), ("_x", False), ("int", False), ("for", False),
                                      ("x; system()", False), ("2a", False), ("l_2", True), ("é", False)])
def test_identifiers(name, ok):
    assert (check_identifier(name) is None) == ok


def test_show_value_uses_decimals():
    assert show_value(sp.Rational(2159, 5000)) == "0.4318"
    assert show_value(sp.pi / 2) == "pi/2"
    assert show_value(-L2 / 2) == "-0.5*l2"


def test_evaluate_gives_bounded_finite_real_floats():
    from kinegen.model.expr import evaluate
    assert evaluate(sp.cos(sp.Integer(32080368799))) == pytest.approx(np.cos(32080368799.0), abs=1e-6)
    assert evaluate(sp.Rational(1, 3)) == 1 / 3
    for bad, words in [(sp.I, "not real"), (sp.zoo, "infinite"), (sp.Integer(10) ** 31, "larger than"),
                       (L2, "undeclared"), (sp.sqrt(sp.cos(sp.pi / 7) ** 2 + sp.sin(sp.pi / 7) ** 2 - 1), "not real")]:
        with pytest.raises(ExprError, match=words):
            evaluate(bad)


def test_defaults_check_every_subexpression_of_parameters():
    defaults = {L2: sp.Rational(1, 2)}
    assert parse_value("sqrt(l2)", SYMS, defaults) == sp.sqrt(L2)
    assert parse_value("sqrt(-l2)", SYMS) == sp.sqrt(-L2)  # no defaults: nothing to evaluate
    with pytest.raises(ExprError, match="not real with the \\[parameters\\] at their defaults"):
        parse_value("sqrt(-l2) * 0 + 1", SYMS, defaults)
    with pytest.raises(ExprError, match="infinite or undefined"):
        parse_value("1/(2*l2 - 1)", SYMS, defaults)


@pytest.mark.parametrize("text", ["(l2**4)**4", "l2**16 * l2**16", "l2**pi"])
def test_powers_of_parameters_are_bounded_by_their_combined_exponent(text):
    assert parse_value(text, SYMS).free_symbols == {L2}


@pytest.mark.parametrize("text", ["(l2**16)**16", "((l2**4)**4)**8", "l2**17", "sqrt(2)**17", "(pi**16)**16"])
def test_large_powers_of_parameters_or_irrationals_are_refused(text):
    with pytest.raises(ExprError, match="exponent"):
        parse_value(text, SYMS)
