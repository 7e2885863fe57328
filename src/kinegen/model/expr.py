"""Whitelist parser for value expressions in robot files.

Robot files are untrusted: a value is either a TOML number or a string in a tiny language
(numbers, declared parameter names, ``+ - * / **``, parentheses, ``pi``, ``sqrt``, ``sin``,
``cos``, ``deg(...)``). The text is parsed by :mod:`ast` and every node is checked against the
whitelist before a SymPy object is built from it; nothing is ever evaluated by ``eval``,
``sympify`` or ``parse_expr``. Decimal literals become exact rationals, so ``0.5`` is 1/2 and
zeros and ones stay exact for the folding passes.
"""
from __future__ import annotations

import ast
import keyword
import re
from collections.abc import Mapping
from typing import Callable

import sympy as sp

MAX_TEXT = 400
MAX_DEPTH = 40
MAX_EXPONENT = 16

IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
C_KEYWORDS = frozenset("""
auto break case char const continue default do double else enum extern float for goto if inline
int long register restrict return short signed sizeof static struct switch typedef union unsigned
void volatile while _Bool _Complex _Imaginary _Alignas _Alignof _Atomic _Generic _Noreturn
_Static_assert _Thread_local bool true false NULL size_t
""".split())
FUNCTIONS: dict[str, Callable[[sp.Expr], sp.Expr]] = {
    "sqrt": sp.sqrt,
    "sin": sp.sin,
    "cos": sp.cos,
    "deg": lambda x: x * sp.pi / 180,
}
RESERVED = frozenset({"pi", "params", "out", "n", "i", "np", "math"} | set(FUNCTIONS))
JOINT_VARIABLE = re.compile(r"(q|qd|qdd)\d+\Z")


class ExprError(ValueError):
    """Raised with a short reason; the loader wraps it into a ModelError with the location."""

    def __init__(self, reason: str, expected: str):
        super().__init__(reason)
        self.reason, self.expected = reason, expected


def check_identifier(name: object) -> str | None:
    """Return why ``name`` cannot be used as a C/Python identifier in generated code, or None."""
    if not isinstance(name, str) or not IDENTIFIER.match(name):
        return "not an identifier"
    if name in C_KEYWORDS or keyword.iskeyword(name):
        return "a C or Python keyword"
    if name.startswith("_"):
        return "starting with '_' (reserved for generated names)"
    return None


def exact_number(value: int | float) -> sp.Expr:
    """An exact SymPy number for a TOML number: floats go through their shortest decimal repr."""
    if isinstance(value, bool):
        raise ExprError("a boolean is not a number", "a number or an expression")
    if isinstance(value, int):
        return sp.Integer(value)
    if value != value or value in (float("inf"), float("-inf")):
        raise ExprError("not a finite number", "a finite number")
    return sp.Rational(repr(value))


def parse_value(value: object, symbols: Mapping[str, sp.Symbol]) -> sp.Expr:
    """Parse a TOML value into an exact SymPy expression over the given parameter symbols."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return exact_number(value)
    if not isinstance(value, str):
        raise ExprError(f"a {type(value).__name__} is not a value", "a number or an expression string")
    if len(value) > MAX_TEXT:
        raise ExprError(f"expression longer than {MAX_TEXT} characters", "a short expression")
    try:
        tree = ast.parse(value.strip(), mode="eval")
    except SyntaxError:
        raise ExprError("not a valid expression", "numbers, parameter names, + - * / **, (), pi, "
                        "sqrt, sin, cos, deg") from None
    result = _build(tree.body, symbols, 0)
    if result.has(sp.zoo, sp.oo, -sp.oo, sp.nan):
        raise ExprError("the expression is infinite or undefined (division by zero?)", "a finite value")
    if result.has(sp.I):
        raise ExprError("the expression is not real", "a real value")
    return result


def _build(node: ast.AST, symbols: Mapping[str, sp.Symbol], depth: int) -> sp.Expr:
    if depth > MAX_DEPTH:
        raise ExprError("expression nested too deeply", f"at most {MAX_DEPTH} levels")
    expected = "numbers, parameter names, + - * / **, (), pi, sqrt, sin, cos, deg"
    if isinstance(node, ast.Constant):
        if isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            return exact_number(node.value)
        raise ExprError(f"literal {node.value!r} is not a number", expected)
    if isinstance(node, ast.Name):
        if node.id == "pi":
            return sp.pi
        if node.id in symbols:
            return symbols[node.id]
        if JOINT_VARIABLE.match(node.id):
            raise ExprError(f"joint variable '{node.id}' is not allowed in a constant field",
                            "a constant: numbers and declared parameters only")
        known = ", ".join(sorted(symbols)) or "none declared"
        raise ExprError(f"unknown parameter name '{node.id}'", f"one of the [parameters] ({known})")
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        operand = _build(node.operand, symbols, depth + 1)
        return -operand if isinstance(node.op, ast.USub) else operand
    if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow)):
        left = _build(node.left, symbols, depth + 1)
        right = _build(node.right, symbols, depth + 1)
        if isinstance(node.op, ast.Add):
            return left + right
        if isinstance(node.op, ast.Sub):
            return left - right
        if isinstance(node.op, ast.Mult):
            return left * right
        if isinstance(node.op, ast.Div):
            if right == 0:
                raise ExprError("division by zero", "a non-zero divisor")
            return left / right
        if not right.is_number or abs(float(right)) > MAX_EXPONENT:
            raise ExprError("exponent must be a number of magnitude at most 16",
                            f"a numeric exponent |e| <= {MAX_EXPONENT}")
        if left == 0 and float(right) < 0:
            raise ExprError("zero to a negative power", "a non-zero base")
        return left ** right
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            name = node.func.id if isinstance(node.func, ast.Name) else ast.dump(node.func)[:40]
            raise ExprError(f"function '{name}' is not allowed", "one of sqrt, sin, cos, deg")
        if len(node.args) != 1 or node.keywords:
            raise ExprError(f"{node.func.id}() takes exactly one argument", "f(x)")
        return FUNCTIONS[node.func.id](_build(node.args[0], symbols, depth + 1))
    raise ExprError(f"'{ast.unparse(node)[:60]}' is not allowed", expected)


def show_value(e: object) -> str:
    """A value for people: exact rationals as decimals (0.4318, not 2159/5000), the rest as SymPy prints it."""
    if isinstance(e, sp.Basic):
        if e.is_Rational and not e.is_Integer:
            return repr(float(e))
        if not e.has(sp.pi) and e.atoms(sp.Rational) - e.atoms(sp.Integer):
            e = e.xreplace({r: sp.Float(float(r), 15) for r in e.atoms(sp.Rational) if not r.is_Integer})
        return sp.sstr(e)
    return str(e)
