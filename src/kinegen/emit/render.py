"""Render kernels to C and NumPy source through the jinja2 templates (``kinegen/templates``)."""
from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

import jinja2
import sympy as sp

from ..ir import Kernel
from ..opcount import OpCount, count_kernel
from .printers import CPrinter, NumpyPrinter
from .templates import template_dir
from .safe_text import Safe, UnsafeTextError, c_comment, code, identifier, py_comment, py_docstring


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
    stores: tuple[tuple[str, int, str, str], ...]  # (array, flat index, "i, j" index, expr)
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
    def for_block(self) -> "KernelView":
        """The kernel as its shared core sees it: only the pre assignments still read after sin/cos."""
        return replace(self, pre=self.pre_later)

    @staticmethod
    def sin_core(j: int) -> Safe:
        return code(f"kg_sin[{j} * ks]")

    @staticmethod
    def cos_core(j: int) -> Safe:
        return code(f"kg_cos[{j} * ks]")

    def c_params(self, suffix: str) -> Safe:
        """The C parameter list: const inputs (``suffix`` after each but ``params``), then the outputs."""
        ins = [f"const double *restrict {a.name}{'' if a.name == 'params' else suffix}" for a in self.inputs]
        outs = [f"double *restrict {a.name}{suffix}" for a in self.outputs]
        return code(", ".join(ins + outs))

    @property
    def trig_width(self) -> int:
        """Trig arguments padded to a multiple of 8 (one or two AVX-512 / AVX2 vectors)."""
        return -(-len(self.trig) // 8) * 8


def _template_literals(env: jinja2.Environment) -> frozenset[str]:
    """Every string literal written in kinegen's own templates (``{{ ", " if not loop.last }}``)."""
    literals = set()
    for name in env.list_templates(extensions=["j2"]):
        source = env.loader.get_source(env, name)[0]
        literals.update(c.value for c in env.parse(source).find_all(jinja2.nodes.Const) if isinstance(c.value, str))
    return frozenset(literals)


def _environment() -> jinja2.Environment:
    """The templates' environment: every ``{{ … }}`` must print a :class:`Safe` string, a number,
    a sequence of numbers, an operation count or a literal of the templates themselves; free text
    goes through the ``c_comment``, ``py_comment`` and ``py_docstring`` filters."""
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(template_dir())),
                             undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                             trim_blocks=True, lstrip_blocks=True, autoescape=False)
    env.filters.update(c_comment=c_comment, py_comment=py_comment, py_docstring=py_docstring)
    literals = _template_literals(env)

    def checked(value):
        if isinstance(value, Safe) or isinstance(value, jinja2.Undefined) or value is None:
            return value
        if isinstance(value, bool):
            raise UnsafeTextError(f"a template printed a bool ({value}); print text or numbers")
        if isinstance(value, (int, OpCount)) or (isinstance(value, str) and type(value) is str and value in literals):
            return value
        if isinstance(value, (tuple, list)) and all(isinstance(v, int) and not isinstance(v, bool) for v in value):
            return value
        raise UnsafeTextError(f"a template printed {type(value).__name__} {str(value)[:80]!r}: only Safe text "
                              "(identifier(), code(), the comment filters), numbers and template literals may be printed")

    env.finalize = checked
    return env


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


@lru_cache(maxsize=512)
def view(kernel: Kernel, prefix: str, language: str) -> KernelView:
    """What the templates need of one kernel in one language (printed once per kernel, prefix and
    language: regenerating a bundle with another header reuses the printed arithmetic)."""
    printer = CPrinter() if language == "c" else NumpyPrinter()
    mapping = {}
    for t in kernel.inputs:
        for i, s in enumerate(t.entries):
            if t.name == "params":
                mapping[s] = sp.Symbol(f"{t.name}[{i}]")
            elif language == "c":
                mapping[s] = sp.Symbol(f"{t.name}[{i}]")
            else:
                index = ", ".join(map(str, _unravel(i, t.shape)))
                mapping[s] = sp.Symbol(f"{t.name}[..., {index}]")
    printed: dict[sp.Expr, str] = {}  # body and pre/trig/post print the same right-hand sides: once each

    def show(e: sp.Expr) -> str:
        text = printed.get(e)
        if text is None:
            text = printed[e] = code(printer.doprint(e.xreplace(mapping)))
        return text
    body = tuple((identifier(lhs.name), show(rhs)) for lhs, rhs in kernel.assignments)
    stores = tuple((identifier(t.name), i, code(", ".join(map(str, _unravel(i, t.shape)))), show(e))
                   for t in kernel.outputs for i, e in enumerate(t.entries))
    args = lambda ts: tuple(Arg(identifier(t.name), t.size, t.shape) for t in ts)
    # split at the last sin/cos assignment: 'pre' feeds the trig arguments, 'post' is the rest
    last = max((i for i, (_, r) in enumerate(kernel.assignments) if _is_trig(r)), default=-1)
    head, tail = kernel.assignments[:last + 1], kernel.assignments[last + 1:]
    pre_defs = {l: r for l, r in head if not _is_trig(r)}
    later = _needed(pre_defs, [r for _, r in tail] + [e for t in kernel.outputs for e in t.entries])
    owner = {sym: t.name for t in kernel.inputs if t.name != "params" for sym in t.entries}
    reads = lambda exprs: {owner[x] for e in exprs for x in e.free_symbols if x in owner}
    pick = lambda names: tuple(a for a in args(kernel.inputs) if a.name in names)
    tail_exprs = [pre_defs[l] for l in later] + [r for _, r in tail] + [e for t in kernel.outputs for e in t.entries]
    return KernelView(identifier(kernel.name), identifier(f"{prefix}_{kernel.name}"), kernel.doc, args(kernel.inputs),
                      args(kernel.outputs), body, stores, count_kernel(kernel),
                      pre=tuple((identifier(l.name), show(r)) for l, r in pre_defs.items()),
                      trig=_trig_slots(head, show),
                      post=tuple((identifier(l.name), show(r)) for l, r in tail),
                      pre_used_later=tuple(sorted(l.name for l in later)),
                      trig_inputs=pick(reads(r for _, r in head)),
                      body_inputs=pick(reads(tail_exprs) if last >= 0 else reads([r for _, r in head] + tail_exprs)))


def _is_trig(rhs: sp.Expr) -> bool:
    return rhs.func in (sp.sin, sp.cos)


def _needed(defs: dict, exprs) -> list:
    """The symbols of ``defs`` that ``exprs`` read, directly or through each other (in defs order)."""
    need: set = set()
    stack = [x for e in exprs for x in e.free_symbols if x in defs]
    while stack:
        x = stack.pop()
        if x not in need:
            need.add(x)
            stack.extend(y for y in defs[x].free_symbols if y in defs)
    return [x for x in defs if x in need]


def _trig_slots(head, show) -> tuple[tuple[str, str, str], ...]:
    """(sin name, cos name, argument) per distinct angle among the sin/cos assignments."""
    slots: list[tuple[sp.Expr, list[str]]] = []
    for lhs, rhs in head:
        if _is_trig(rhs):
            side = 0 if rhs.func is sp.sin else 1
            # the slot of this argument whose sin (cos) is still free; a second sin of the same argument
            # under another name gets a slot of its own, so every name is declared
            slot = next((names for arg, names in slots if arg == rhs.args[0] and not names[side]), None)
            if slot is None:
                slot = ["", ""]
                slots.append((rhs.args[0], slot))
            slot[side] = lhs.name
    return tuple((Safe(sn and identifier(sn)), Safe(cn and identifier(cn)), show(arg)) for arg, (sn, cn) in slots)


def render(template: str, **context) -> str:
    return environment().get_template(template).render(**context)
