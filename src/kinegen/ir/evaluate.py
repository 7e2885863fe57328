"""Numeric evaluation of a kernel's straight-line program at derivation time (NumPy, vectorized over
samples): what a derivation needs when a structural decision rests on values, such as the rank of a
regressor stacked over random states (Gautier 1991). Not the runtime: kernels users call are the
emitted C and NumPy code."""
from __future__ import annotations

import numpy as np
import sympy as sp
from sympy.printing.numpy import NumPyPrinter

from .kernel import Kernel


def evaluator(kernel: Kernel, values: dict[sp.Symbol, float] | None = None):
    """A function ``f(**inputs) -> list of output arrays`` for the kernel: each input named as the
    kernel's input tensors, shaped (samples, *tensor shape); each output (samples, *shape).
    ``values`` gives symbols that are not passed (parameters at their defaults): an input tensor
    left out takes them."""
    printer = NumPyPrinter({"fully_qualified_modules": False, "inline": True, "allow_unknown_functions": False})
    names: dict[sp.Symbol, str] = {}
    lines = []
    for t in kernel.inputs:
        for i, s in enumerate(t.entries):
            names[s] = f"_i{len(names)}"
            lines.append(f"    {names[s]} = _in_{t.name}[:, {i}]")
    fixed = {s: sp.Float(v) for s, v in (values or {}).items()}
    ident = lambda k: f"_v{k}"
    for k, (lhs, rhs) in enumerate(kernel.assignments):
        lines.append(f"    {ident(k)} = {_code(printer, rhs, names, fixed)}")
        names[lhs] = ident(k)
    outs = []
    for t in kernel.outputs:
        entries = ", ".join(_code(printer, e, names, fixed) + " + _zero" for e in t.entries)
        outs.append(f"np.stack([{entries}], axis=-1).reshape((_n,) + {tuple(t.shape)!r})")
    args = ", ".join(f"_in_{t.name}" for t in kernel.inputs)
    source = (f"def _f({args}):\n    _n = _in_{kernel.inputs[0].name}.shape[0]\n    _zero = np.zeros(_n)\n"
              + "\n".join(lines) + f"\n    return [{', '.join(outs)}]\n")
    namespace = {**{k: v for k, v in vars(np).items() if not k.startswith("_")}, "np": np}
    exec(compile(source, f"<kinegen evaluate {kernel.name}>", "exec"), namespace)
    f = namespace["_f"]

    def run(**inputs):
        n = next(np.asarray(v).reshape(-1, t.size).shape[0] for t in kernel.inputs
                 if (v := inputs.get(t.name)) is not None)
        arrays = [np.asarray(inputs[t.name], dtype=float).reshape(-1, t.size) if t.name in inputs
                  else np.tile([float(fixed[s]) for s in t.entries], (n, 1)) for t in kernel.inputs]
        return f(*arrays)
    return run


def _code(printer: NumPyPrinter, expr: sp.Expr, names: dict[sp.Symbol, str], fixed: dict) -> str:
    expr = expr.xreplace(fixed) if fixed else expr
    placeholders = {s: sp.Symbol(names[s]) for s in expr.free_symbols if s in names}
    missing = expr.free_symbols - placeholders.keys()
    if missing:
        raise ValueError(f"evaluate: symbols {sorted(map(str, missing))} are neither inputs nor given values")
    return f"({printer.doprint(expr.xreplace(placeholders))})"
