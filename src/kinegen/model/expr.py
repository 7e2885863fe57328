"""Whitelist parser for value expressions in robot files.

Robot files are untrusted: a value is either a TOML number or a string in a tiny language
(numbers, declared parameter names, ``+ - * / **``, parentheses, ``pi``, ``sqrt``, ``sin``,
``cos``, ``deg(...)``). The text is parsed by :mod:`ast` and every node is checked against the
whitelist before a SymPy object is built from it; nothing is ever evaluated by ``eval``,
``sympify`` or ``parse_expr``. Decimal literals become exact rationals, so ``0.5`` is 1/2 and
zeros and ones stay exact for the folding passes.

Limits are on the size of results, checked after every operation while the value is built:
an exact number may not have more than :data:`MAX_DIGITS` digits in its numerator or
denominator (a power is refused *before* it is computed when its result would), and every
constant subexpression (with the parameters at their defaults, when given) must evaluate to a
finite real number of magnitude at most 10**MAX_DIGITS. So ``((2**16)**16)**16`` or
``(-8)**(1/3)`` are refused in milliseconds, and no value can overflow a double later.
"""
from __future__ import annotations

import ast
import keyword
import math
import re
from collections.abc import Mapping
from typing import Callable

import sympy as sp

MAX_TEXT = 400
MAX_DEPTH = 40
MAX_EXPONENT = 16  # the exponent of a power of a parameter expression or of an irrational base
MAX_DEGREE = 64  # the same after SymPy combines powers ((l**4)**4 is l**16)
MAX_DIGITS = 30  # digits of an exact numerator or denominator, and log10 of the largest magnitude
MAX_INTEGER = 10 ** MAX_DIGITS
MAX_MAGNITUDE = sp.Integer(MAX_INTEGER)
DIGITS = 20  # precision of the numeric checks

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
# names of the generated kernels' inputs (joint rates, torques, wrenches, twists, poses, base parameters): a parameter
# of one of these names would be the same SymPy symbol as that input
KERNEL_INPUT = re.compile(r"((q|qd|qdd|tau|f|V|A|g|beta)\d+|w\d+_\d+|T_\d+_\d+)\Z")
LANGUAGE = "numbers, parameter names, + - * / **, (), pi, sqrt, sin, cos, deg"
BOUNDED = f"numerator and denominator at most 10**{MAX_DIGITS} (fewer digits, or another unit)"
UNDEFINED = (sp.zoo, sp.oo, -sp.oo, sp.nan)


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
        if abs(value) > MAX_INTEGER:
            raise ExprError(f"integer with more than {MAX_DIGITS} digits", BOUNDED)
        return sp.Integer(value)
    if not math.isfinite(value):
        raise ExprError("not a finite number", "a finite number")
    number = sp.Rational(repr(value))
    check_exact(number)
    return number


def check_exact(e: sp.Expr) -> None:
    """Refuse an expression holding an exact number with an over-long numerator or denominator."""
    for r in e.atoms(sp.Rational):
        if abs(r.p) > MAX_INTEGER or r.q > MAX_INTEGER:
            raise ExprError(f"an exact number with more than {MAX_DIGITS} digits in its numerator or "
                            "denominator", BOUNDED)


def evaluate(e: sp.Expr, *, at_defaults: bool = False) -> float:
    """The value of the constant ``e`` as a float; ExprError unless it is a finite real number
    of magnitude at most 10**MAX_DIGITS (``at_defaults``: say so in the reason)."""
    if e.free_symbols:
        raise ExprError("the value depends on undeclared names", "a constant")
    where = " with the [parameters] at their defaults" if at_defaults else ""
    if e.is_Rational:
        value = e
    else:
        try:
            value = sp.N(e, DIGITS)
        except (ArithmeticError, ValueError, TypeError, RecursionError, MemoryError):
            raise ExprError(f"the expression cannot be evaluated{where}", "a finite real value") from None
        if value.has(*UNDEFINED):
            raise ExprError(f"the expression is infinite or undefined{where}", "a finite real value")
        real, imag = value.as_real_imag()
        if imag != 0:
            raise ExprError(f"the expression is not real{where}", "a real value")
        value = real
    if not value.is_Number or not value.is_finite:
        raise ExprError(f"the expression does not evaluate to a finite number{where}", "a finite real value")
    if abs(value) > MAX_MAGNITUDE:
        raise ExprError(f"the value is larger than 10**{MAX_DIGITS} in magnitude{where}",
                        f"a value of magnitude at most 10**{MAX_DIGITS}")
    return float(value)


def parse_value(value: object, symbols: Mapping[str, sp.Symbol],
                defaults: Mapping[sp.Symbol, sp.Expr] | None = None) -> sp.Expr:
    """Parse a TOML value into an exact SymPy expression over the given parameter symbols.

    ``defaults`` (parameter values) make the size and reality checks of every subexpression
    that depends on parameters use those values, so ``sqrt(-l)`` with ``l = 0.5`` is refused."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return exact_number(value)
    if not isinstance(value, str):
        raise ExprError(f"a {type(value).__name__} is not a value", "a number or an expression string")
    if len(value) > MAX_TEXT:
        raise ExprError(f"expression longer than {MAX_TEXT} characters", "a short expression")
    try:
        tree = ast.parse(value.strip(), mode="eval")
    except (SyntaxError, ValueError):  # ValueError: a NUL character
        raise ExprError("not a valid expression", LANGUAGE) from None
    except (RecursionError, MemoryError):
        raise ExprError("expression nested too deeply", f"at most {MAX_DEPTH} levels") from None
    result = _Builder(symbols, defaults or {}).build(tree.body, 0)
    if result.has(*UNDEFINED):
        raise ExprError("the expression is infinite or undefined (division by zero?)", "a finite value")
    if result.has(sp.I):
        raise ExprError("the expression is not real", "a real value")
    return result


class _Builder:
    """Builds the SymPy value of a checked :mod:`ast` tree, bounding every intermediate result."""

    def __init__(self, symbols: Mapping[str, sp.Symbol], defaults: Mapping[sp.Symbol, sp.Expr]):
        self.symbols, self.defaults = symbols, defaults

    def build(self, node: ast.AST, depth: int) -> sp.Expr:
        if depth > MAX_DEPTH:
            raise ExprError("expression nested too deeply", f"at most {MAX_DEPTH} levels")
        if isinstance(node, ast.Constant):
            if isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
                return exact_number(node.value)
            raise ExprError(f"literal {node.value!r} is not a number"[:120], LANGUAGE)
        if isinstance(node, ast.Name):
            return self.name(node.id)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            operand = self.build(node.operand, depth + 1)
            return -operand if isinstance(node.op, ast.USub) else operand
        if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow)):
            left, right = self.build(node.left, depth + 1), self.build(node.right, depth + 1)
            return self.checked(self.binary(node.op, left, right))
        if isinstance(node, ast.Call):
            function = self.function(node)
            return self.checked(function(self.build(node.args[0], depth + 1)))
        raise ExprError(f"'{ast.unparse(node)[:60]}' is not allowed", LANGUAGE)

    def name(self, name: str) -> sp.Expr:
        if name == "pi":
            return sp.pi
        if name in self.symbols:
            return self.symbols[name]
        if JOINT_VARIABLE.match(name):
            raise ExprError(f"joint variable '{name}' is not allowed in a constant field",
                            "a constant: numbers and declared parameters only")
        known = ", ".join(sorted(self.symbols)) or "none declared"
        raise ExprError(f"unknown parameter name '{name[:60]}'", f"one of the [parameters] ({known})")

    @staticmethod
    def function(node: ast.Call) -> Callable[[sp.Expr], sp.Expr]:
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            name = node.func.id if isinstance(node.func, ast.Name) else ast.unparse(node.func)
            raise ExprError(f"function '{name[:40]}' is not allowed", "one of sqrt, sin, cos, deg")
        if len(node.args) != 1 or node.keywords:
            raise ExprError(f"{node.func.id}() takes exactly one argument", "f(x)")
        return FUNCTIONS[node.func.id]

    def binary(self, op: ast.operator, left: sp.Expr, right: sp.Expr) -> sp.Expr:
        if isinstance(op, ast.Add):
            return left + right
        if isinstance(op, ast.Sub):
            return left - right
        if isinstance(op, ast.Mult):
            return left * right
        if isinstance(op, ast.Div):
            if right == 0:
                raise ExprError("division by zero", "a non-zero divisor")
            return left / right
        return self.power(left, right)

    def power(self, base: sp.Expr, exponent: sp.Expr) -> sp.Expr:
        """``base ** exponent``, refused before SymPy computes it when the result would be too big."""
        if exponent.free_symbols or not exponent.is_number:
            raise ExprError("exponent must be a number", f"a numeric exponent |e| <= {MAX_EXPONENT}")
        e = float(exponent)  # a checked constant: finite, real, |e| <= 10**MAX_DIGITS
        if base == 0 and e < 0:
            raise ExprError("zero to a negative power", "a non-zero base")
        if not base.is_Rational:
            if abs(e) > MAX_EXPONENT:
                raise ExprError(f"exponent of magnitude above {MAX_EXPONENT} on a parameter or irrational base",
                                f"a numeric exponent |e| <= {MAX_EXPONENT}")
        elif abs(e) * math.log10(max(abs(base.p), base.q)) > MAX_DIGITS:
            raise ExprError(f"the power's exact result would have more than {MAX_DIGITS} digits "
                            "(exponent too large for this base)", f"a power with at most {MAX_DIGITS} digits")
        return base ** exponent

    def checked(self, e: sp.Expr) -> sp.Expr:
        """``e`` if it is small enough: bounded exact numbers and powers of parameters, and a finite
        real value of bounded magnitude (parameters at their defaults) when it can be evaluated."""
        if e.has(*UNDEFINED):
            raise ExprError("the expression is infinite or undefined (division by zero?)", "a finite value")
        check_exact(e)
        for p in e.atoms(sp.Pow):
            if not p.base.is_Rational and not (p.exp.is_number and abs(float(p.exp)) <= MAX_DEGREE):
                raise ExprError(f"a power of a parameter or irrational number with an exponent above {MAX_DEGREE} "
                                "(nested exponents multiply)", f"such exponents |e| <= {MAX_DEGREE}")
        if e.is_Rational:
            return e
        value, at_defaults = e, False
        if e.free_symbols and self.defaults:
            value, at_defaults = e.xreplace(self.defaults), True
        if not value.free_symbols:
            evaluate(value, at_defaults=at_defaults)
        return e


def show_value(e: object) -> str:
    """A value for people: exact rationals as decimals (0.4318, not 2159/5000), the rest as SymPy prints it."""
    if isinstance(e, sp.Basic):
        if e.is_Rational and not e.is_Integer:
            return repr(float(e))
        if not e.has(sp.pi) and e.atoms(sp.Rational) - e.atoms(sp.Integer):
            e = e.xreplace({r: sp.Float(float(r), 15) for r in e.atoms(sp.Rational) if not r.is_Integer})
        return sp.sstr(e)
    return str(e)
