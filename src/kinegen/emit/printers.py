"""Expression printers for C and NumPy that emit exactly the operations opcount counts.

Constant subexpressions print as one double literal (shortest round-trip repr); integer powers
print as repeated products; negative powers as one division.
"""
from __future__ import annotations

from functools import lru_cache

import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.numpy import NumPyPrinter
from sympy.printing.precedence import precedence


@lru_cache(maxsize=1 << 16)
def _ordered_terms(expr: sp.Expr, order: str) -> tuple:
    """SymPy's print order of an Add's terms, computed once for the C and the NumPy printer."""
    return tuple(expr.as_ordered_terms(order=order))


_precedence = lru_cache(maxsize=1 << 17)(precedence)


def literal(value: sp.Expr) -> str:
    x = float(sp.N(value, 20))
    text = repr(x)
    if text in ("inf", "-inf", "nan"):
        raise ValueError(f"constant {value} is not finite")
    if "e" not in text and "." not in text:
        text += ".0"
    return text


class _PowMixin:
    def _handle_UnevaluatedExpr(self, expr):  # rewrites re(); kernels hold none, and replace() is slow
        return super()._handle_UnevaluatedExpr(expr) if expr.has(sp.re) else expr

    def _as_ordered_terms(self, expr, order=None):  # SymPy's own order, memoized (printing's main cost)
        order = order or self.order
        return super()._as_ordered_terms(expr, order) if order in ("old", "none") else list(_ordered_terms(expr, order))

    def parenthesize(self, item, level, strict=False):  # StrPrinter.parenthesize with a memoized precedence
        prec = _precedence(item)
        return f"({self._print(item)})" if prec < level or (not strict and prec <= level) else self._print(item)

    def _print_Add(self, expr, order=None):  # StrPrinter._print_Add, with the memoized precedence
        prec = _precedence(expr)
        parts = []
        for term in self._as_ordered_terms(expr, order=order):
            t = self._print(term)
            sign = "-" if t.startswith("-") and not term.is_Add else "+"
            t = t[1:] if sign == "-" else t
            parts += [sign, f"({t})" if _precedence(term) < prec or term.is_Add else t]
        sign = parts.pop(0)
        return ("" if sign == "+" else sign) + " ".join(parts)

    def _print(self, expr, **kwargs):
        if isinstance(expr, sp.Basic) and expr.is_number and not isinstance(expr, sp.Tuple):
            text = literal(expr)
            return f"({text})" if text.startswith("-") and kwargs.get("_wrap_negative") else text
        return super()._print(expr, **kwargs)

    def _print_Mul(self, expr):
        consts = [a for a in expr.args if a.is_number]
        if consts:
            rest = [a for a in expr.args if not a.is_number]
            c = sp.Mul(*consts)
            prod = sp.Mul(*rest)
            body = self.parenthesize(prod, sp.printing.precedence.PRECEDENCE["Mul"], strict=True) \
                if rest else "1.0"
            if c == 1:
                return body
            if c == -1:
                return "-" + body
            return f"{literal(c)}*{body}" if not body.startswith("-") else f"{literal(-c)}*{body[1:]}"
        return super()._print_Mul(expr)

    def _print_Pow(self, expr, rational=False):
        base, exp = expr.base, expr.exp
        b = self.parenthesize(base, sp.printing.precedence.PRECEDENCE["Mul"] + 1)
        if exp.is_Integer and int(exp) > 0:
            return "(" + "*".join([b] * int(exp)) + ")"
        if exp.is_Integer and int(exp) < 0:
            return f"1.0/({'*'.join([b] * -int(exp))})"
        if exp == sp.Rational(1, 2):
            return f"{self._sqrt}({self._print(base)})"
        if exp == sp.Rational(-1, 2):
            return f"1.0/{self._sqrt}({self._print(base)})"
        return f"{self._pow}({self._print(base)}, {self._print(exp)})"


class CPrinter(_PowMixin, C99CodePrinter):
    """C99 with plain double literals and no pow() for integer powers."""
    _sqrt = "sqrt"
    _pow = "pow"

    def __init__(self):
        super().__init__({"math_macros": {}})

    def _print_sign(self, e):
        x = self._print(e.args[0])
        return f"((double)(({x}) > 0.0) - (double)(({x}) < 0.0))"  # 0 for 0 and NaN


    def _print_copysign(self, e):
        return f"copysign({self._print(e.args[0])}, {self._print(e.args[1])})"


class NumpyPrinter(_PowMixin, NumPyPrinter):
    """NumPy source with short names (``from numpy import sin, cos, ...`` in the module)."""
    _sqrt = "sqrt"
    _pow = "power"

    def __init__(self):
        super().__init__({"fully_qualified_modules": False, "allow_unknown_functions": False})

    def _print_sin(self, e):
        return f"sin({self._print(e.args[0])})"

    def _print_cos(self, e):
        return f"cos({self._print(e.args[0])})"

    def _print_atan2(self, e):
        return f"arctan2({self._print(e.args[0])}, {self._print(e.args[1])})"

    def _print_copysign(self, e):
        return f"copysign({self._print(e.args[0])}, {self._print(e.args[1])})"

    def _print_Max(self, e):
        return self._fold("maximum", e)

    def _print_Min(self, e):
        return self._fold("minimum", e)

    def _fold(self, fn: str, e) -> str:
        args = [self._print(a) for a in e.args]
        out = args[0]
        for a in args[1:]:
            out = f"{fn}({out}, {a})"
        return out

    def _print_sign(self, e):
        return f"np.nan_to_num(np.sign({self._print(e.args[0])}))"  # 0 for 0 and NaN, as in C
