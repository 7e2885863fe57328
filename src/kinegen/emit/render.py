"""Render kernels to C and NumPy source through the jinja2 templates (``kinegen/templates``)."""
from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import jinja2
import sympy as sp

from ..ir import Kernel
from ..opcount import OpCount, count_kernel
from .printers import CPrinter, NumpyPrinter


@dataclass(frozen=True)
class Arg:
    name: str
    size: int
    shape: tuple[int, ...]


@dataclass(frozen=True)
class KernelView:
    """What a template needs of one kernel."""
    name: str
    cname: str
    doc: str
    inputs: tuple[Arg, ...]
    outputs: tuple[Arg, ...]
    body: tuple[tuple[str, str], ...]  # (name, expression)
    stores: tuple[tuple[str, int, tuple[int, ...], str], ...]  # (array, flat index, index, expr)
    ops: OpCount
    pre: tuple[tuple[str, str], ...] = ()  # assignments the trig arguments need
    trig: tuple[tuple[str, str, str], ...] = ()  # (sin name or "", cos name or "", argument)
    post: tuple[tuple[str, str], ...] = ()  # the rest of the body
    pre_used_later: tuple[str, ...] = ()  # pre assignments the rest of the body reads
    trig_inputs: tuple[Arg, ...] = ()  # data inputs that the sin/cos arguments read
    body_inputs: tuple[Arg, ...] = ()  # data inputs that the arithmetic after sin/cos reads

    @property
    def pre_later(self) -> tuple[tuple[str, str], ...]:
        return tuple((n, e) for n, e in self.pre if n in self.pre_used_later)

    @property
    def without_pre(self) -> "KernelView":
        """The same kernel with its trig-argument assignments left out (already emitted)."""
        return replace(self, pre=())

    @property
    def for_block(self) -> "KernelView":
        """The kernel as the second loop of a batch sees it: only the pre assignments still read."""
        return replace(self, pre=self.pre_later)

    @staticmethod
    def sin_one(j: int) -> str:
        return f"kg_sin[{j}]"

    @staticmethod
    def cos_one(j: int) -> str:
        return f"kg_cos[{j}]"

    @staticmethod
    def sin_block(j: int) -> str:
        return f"kg_sin[{j} * KINEGEN_BLOCK + i]"

    @staticmethod
    def cos_block(j: int) -> str:
        return f"kg_cos[{j} * KINEGEN_BLOCK + i]"

    @property
    def trig_width(self) -> int:
        """Trig arguments padded to a multiple of 8 (one or two AVX-512 / AVX2 vectors)."""
        return -(-len(self.trig) // 8) * 8

    @property
    def data_inputs(self) -> tuple[Arg, ...]:
        return tuple(a for a in self.inputs if a.name != "params")


def template_dir() -> Path:
    """``kinegen/templates`` in an installed package, the top-level ``templates/`` in a checkout."""
    installed = Path(__file__).resolve().parents[1] / "templates"
    return installed if installed.is_dir() else Path(__file__).resolve().parents[3] / "templates"


def _environment() -> jinja2.Environment:
    return jinja2.Environment(loader=jinja2.FileSystemLoader(str(template_dir())),
                              undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                              trim_blocks=True, lstrip_blocks=True, autoescape=False)


_ENV = None


def environment() -> jinja2.Environment:
    global _ENV
    if _ENV is None:
        _ENV = _environment()
    return _ENV


def _unravel(flat: int, shape: tuple[int, ...]) -> tuple[int, ...]:
    idx = []
    for n in reversed(shape):
        idx.append(flat % n)
        flat //= n
    return tuple(reversed(idx))


def view(kernel: Kernel, prefix: str, language: str) -> KernelView:
    printer = CPrinter() if language == "c" else NumpyPrinter()
    mapping = {}
    for t in kernel.inputs:
        for i, s in enumerate(t.entries):
            if t.name == "params":
                mapping[s] = sp.Symbol(f"{t.name}[{i}]")
            elif language == "c":
                mapping[s] = sp.Symbol(f"{t.name}[{i}]")
            else:
                mapping[s] = sp.Symbol(f"{t.name}[..., {i}]")
    show = lambda e: printer.doprint(e.xreplace(mapping))
    body = tuple((lhs.name, show(rhs)) for lhs, rhs in kernel.assignments)
    stores = tuple((t.name, i, _unravel(i, t.shape), show(e)) for t in kernel.outputs for i, e in enumerate(t.entries))
    args = lambda ts: tuple(Arg(t.name, t.size, t.shape) for t in ts)
    pre, trig, post = _split_trig(kernel, show)
    later = _used_later(kernel, {name for name, _ in pre})
    owner = {sym: t for t in kernel.inputs if t.name != "params" for sym in t.entries}
    is_trig = lambda rhs: rhs.func in (sp.sin, sp.cos)
    last = max((i for i, (_, r) in enumerate(kernel.assignments) if is_trig(r)), default=-1)
    head = [r for _, r in kernel.assignments[:last + 1]]
    tail = [r for l, r in kernel.assignments[:last + 1] if l.name in later and not is_trig(r)] \
        + [r for _, r in kernel.assignments[last + 1:]] + [e for t in kernel.outputs for e in t.entries]
    reads = lambda exprs: {owner[x].name for e in exprs for x in e.free_symbols if x in owner}
    pick = lambda names: tuple(a for a in args(kernel.inputs) if a.name in names)
    return KernelView(kernel.name, f"{prefix}_{kernel.name}", kernel.doc, args(kernel.inputs),
                      args(kernel.outputs), body, stores, count_kernel(kernel), pre, trig, post,
                      later, pick(reads(head)), pick(reads(tail) if trig else reads(head + tail)))


def _used_later(kernel: Kernel, names: set[str]) -> tuple[str, ...]:
    """Those of ``names`` that right-hand sides after the sin/cos assignments still read."""
    used: set[str] = set()
    seen_trig = False
    for lhs, rhs in kernel.assignments:
        seen_trig = seen_trig or rhs.func in (sp.sin, sp.cos)
        if seen_trig and rhs.func not in (sp.sin, sp.cos):
            used |= {s.name for s in rhs.free_symbols}
    for t in kernel.outputs:
        for e in t.entries:
            used |= {s.name for s in e.free_symbols}
    return tuple(sorted(names & used))


def _split_trig(kernel: Kernel, show):
    """Split the body at its sin/cos assignments so one sample can evaluate them as one vector."""
    is_trig = lambda rhs: rhs.func in (sp.sin, sp.cos)
    last = max((i for i, (_, rhs) in enumerate(kernel.assignments) if is_trig(rhs)), default=-1)
    pre = tuple((l.name, show(r)) for l, r in kernel.assignments[:last + 1] if not is_trig(r))
    post = tuple((l.name, show(r)) for l, r in kernel.assignments[last + 1:])
    args: dict[sp.Expr, list[str]] = {}
    for lhs, rhs in kernel.assignments[:last + 1]:
        if is_trig(rhs):
            slot = args.setdefault(rhs.args[0], ["", ""])
            slot[0 if rhs.func is sp.sin else 1] = lhs.name
    trig = tuple((sn, cn, show(arg)) for arg, (sn, cn) in args.items())
    return pre, trig, post


def render(template: str, **context) -> str:
    return environment().get_template(template).render(**context)
