"""The kernel IR: named inputs and outputs with shapes, and an ordered list of scalar assignments."""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from math import prod

import sympy as sp


@dataclass(frozen=True)
class Tensor:
    """A named array; ``entries`` are row-major. For inputs they are Symbols, for outputs expressions."""
    name: str
    shape: tuple[int, ...]
    entries: tuple[sp.Expr, ...]

    def __post_init__(self):
        object.__setattr__(self, "entries", tuple(sp.sympify(e) for e in self.entries))
        if len(self.entries) != prod(self.shape):
            raise ValueError(f"tensor {self.name}: {len(self.entries)} entries for shape {self.shape}")

    @property
    def size(self) -> int:
        return prod(self.shape)


@dataclass(frozen=True)
class Kernel:
    """One generated function: ``outputs = f(inputs)`` through ``assignments`` (lhs symbol, rhs)."""
    name: str
    inputs: tuple[Tensor, ...]
    outputs: tuple[Tensor, ...]
    assignments: tuple[tuple[sp.Symbol, sp.Expr], ...] = ()
    doc: str = ""
    meta: dict = field(default_factory=dict, compare=False)

    def with_body(self, assignments, outputs) -> "Kernel":
        return replace(self, assignments=tuple(assignments), outputs=tuple(outputs))

    @property
    def input_symbols(self) -> set[sp.Symbol]:
        return {s for t in self.inputs for s in t.entries}

    def expressions(self):
        """Every right-hand side: assignments first, then output entries."""
        yield from (rhs for _, rhs in self.assignments)
        for t in self.outputs:
            yield from t.entries

    def inlined(self) -> list[sp.Matrix]:
        """Outputs with every intermediate substituted back (for closed forms and checks)."""
        values: dict[sp.Symbol, sp.Expr] = {}
        for lhs, rhs in self.assignments:
            values[lhs] = rhs.xreplace(values)
        return [sp.Matrix(t.entries).xreplace(values).reshape(*_matrix_shape(t.shape)) for t in self.outputs]


def _matrix_shape(shape: tuple[int, ...]) -> tuple[int, int]:
    if len(shape) == 1:
        return shape[0], 1
    return prod(shape[:-1]), shape[-1]


class Builder:
    """Collects assignments while a derivation runs: ``b.let(expr)`` names an intermediate."""

    def __init__(self, prefix: str = "_t"):
        self.assignments: list[tuple[sp.Symbol, sp.Expr]] = []
        self.prefix = prefix
        self._count = 0

    def let(self, expr: sp.Expr, name: str | None = None) -> sp.Expr:
        """Name ``expr`` unless it is an atom or a negated atom (those cost nothing to repeat)."""
        expr = sp.sympify(expr)
        if is_trivial(expr):
            return expr
        if name is None:
            name = f"{self.prefix}{self._count}"
            self._count += 1
        sym = sp.Symbol(name, real=True)
        self.assignments.append((sym, expr))
        return sym

    def let_matrix(self, m: sp.Matrix, name: str | None = None) -> sp.Matrix:
        return m.applyfunc(self.let)


def is_trivial(expr: sp.Expr) -> bool:
    """Atoms and negated atoms: copying them is free."""
    if expr.is_Atom:
        return True
    return expr.is_Mul and len(expr.args) == 2 and expr.args[0] == -1 and expr.args[1].is_Atom
