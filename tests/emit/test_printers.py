import math
import random

import numpy as np
import pytest
import sympy as sp

from kinegen.emit import CPrinter, NumpyPrinter, literal
from kinegen.opcount import count_expr

x, y, z = sp.symbols("x y z", real=True)


def random_expr(rnd: random.Random, depth: int = 0) -> sp.Expr:
    if depth > 3 or rnd.random() < 0.25:
        return rnd.choice([x, y, z, sp.Rational(rnd.randint(-9, 9), rnd.randint(1, 7)), sp.pi, sp.sqrt(2)])
    a, b = random_expr(rnd, depth + 1), random_expr(rnd, depth + 1)
    op = rnd.choice(["add", "sub", "mul", "div", "pow", "sin", "cos", "sqrt"])
    if op == "add":
        return a + b
    if op == "sub":
        return a - b
    if op == "mul":
        return a * b
    if op == "div":
        return a / (b ** 2 + 1)
    if op == "pow":
        return a ** rnd.choice([2, 3, -1, -2])
    if op == "sqrt":
        return sp.sqrt(a ** 2 + 1)
    return getattr(sp, op)(a)


def test_numpy_printer_evaluates_like_sympy():
    rnd = random.Random(7)
    env = {"sin": np.sin, "cos": np.cos, "sqrt": np.sqrt, "power": np.power, "arctan2": np.arctan2}
    values = {x: sp.Float(0.37), y: sp.Float(-1.21), z: sp.Float(2.03)}
    checked = 0
    for _ in range(300):
        e = random_expr(rnd)
        want = complex(sp.sympify(e).xreplace(values).evalf())
        if e.has(sp.zoo, sp.nan) or not math.isfinite(abs(want)) or want.imag or abs(want.real) > 1e6:
            continue
        text = NumpyPrinter().doprint(e)
        got = eval(text, env, {"x": 0.37, "y": -1.21, "z": 2.03})  # noqa: S307 - printer output under test
        assert got == pytest.approx(want.real, rel=1e-12, abs=1e-12), (e, text)
        count_expr(e)  # every printable expression is countable
        checked += 1
    assert checked > 150


def test_c_printer_forms():
    p = CPrinter()
    assert p.doprint(x ** 2 * y) == "(x*x)*y"
    assert p.doprint(-2 * x / y ** 2) == "-2.0*x/(y*y)"
    assert p.doprint(sp.sqrt(x)) == "sqrt(x)"
    assert p.doprint(sp.Rational(1, 3) * x) == "0.3333333333333333*x"
    assert "M_PI" not in p.doprint(sp.pi * x)


def test_literals_round_trip():
    for v in (sp.Rational(2159, 5000), sp.pi, -sp.sqrt(3) / 7, sp.Integer(2)):
        assert float(literal(v)) == float(v)
    assert literal(sp.Integer(2)) == "2.0"
