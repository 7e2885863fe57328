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
