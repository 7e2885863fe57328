"""The kernel IR: named inputs and outputs with shapes, and an ordered list of scalar assignments."""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from math import prod
import re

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


# names a derivation may not give an intermediate: what the emitted C and NumPy code already use
RESERVED_NAMES = frozenset("""
np arctan2 copysign cos sin sqrt maximum minimum power fabs fmax fmin atan2 params out n i j m ks
auto break case char const continue default do double else enum extern float for goto if inline int long
register restrict return short signed sizeof static struct switch typedef union unsigned void volatile while
and as assert async await class def del elif except finally from global import in is lambda nonlocal not or
pass raise try with yield None True False size_t
""".split())
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")
AXES = "xyz"


class Builder:
    """Collects assignments while a derivation runs: ``b.let(expr)`` names an intermediate.

    Intermediates get generated names (``_t0``, …) that the renaming pass turns into ``t0``, …;
    an intermediate given a ``name`` from the paper (``b.let(e, "F2_y")``, ``b.let_vector(w, "w3")``)
    keeps it through the passes, so the emitted code reads like the equations (a name used twice
    gets a suffix: ``F2_y_2``).
    """

    def __init__(self, prefix: str = "_t"):
        self.assignments: list[tuple[sp.Symbol, sp.Expr]] = []
        self.prefix = prefix
        self._count = 0
        self._names: set[str] = set()

    def let(self, expr: sp.Expr, name: str | None = None) -> sp.Expr:
        """Name ``expr`` unless it is an atom or a negated atom (those cost nothing to repeat)."""
        expr = sp.sympify(expr)
        if is_trivial(expr):
            return expr
        if name is None:
            sym = sp.Symbol(f"{self.prefix}{self._count}", real=True)
            self._count += 1
        else:  # a Dummy: never equal to a robot's parameter symbol of the same name (renaming makes it plain)
            sym = sp.Dummy(self._unique(name), real=True)
        self.assignments.append((sym, expr))
        return sym

    def _unique(self, name: str) -> str:
        if not _NAME.match(name) or name in RESERVED_NAMES:
            raise ValueError(f"intermediate name {name!r}: expected an identifier that does not start with '_' "
                             "and is not a keyword or a name the emitted code uses")
        base, k = name, 1
        while name in self._names:
            k += 1
            name = f"{base}_{k}"
        self._names.add(name)
        return name

    def let_vector(self, v: sp.Matrix, name: str | None = None) -> sp.Matrix:
        """Each entry named; ``name`` gives ``name_x``, ``name_y``, ``name_z`` for a 3-vector,
        ``name_0``, ``name_1``, … otherwise."""
        if name is None:
            return v.applyfunc(self.let)
        tags = AXES if len(v) == 3 else [str(i) for i in range(len(v))]
        return sp.Matrix(v.shape[0], v.shape[1], [self.let(e, f"{name}_{t}") for e, t in zip(v, tags)])

    def let_matrix(self, m: sp.Matrix, name: str | None = None) -> sp.Matrix:
        """Each entry named; ``name`` gives ``name_ij`` (row i, column j from 1)."""
        if name is None:
            return m.applyfunc(self.let)
        return sp.Matrix(m.shape[0], m.shape[1],
                         lambda i, j: self.let(m[i, j], f"{name}_{i + 1}{j + 1}"))


def is_trivial(expr: sp.Expr) -> bool:
    """Atoms and negated atoms: copying them is free."""
    if expr.is_Atom:
        return True
    return expr.is_Mul and len(expr.args) == 2 and expr.args[0] == -1 and expr.args[1].is_Atom
