"""One generated quantity as a Python callable over its compiled (cffi) or NumPy kernel: one
sample ``(dof,)`` or a batch ``(n, dof)`` (a single sample of one input beside batches of the others
is broadcast to every sample), with ``out=`` to write into given arrays. A kernel with
several outputs returns a named tuple of arrays (``result.tau``, ``result.detK``)."""
from __future__ import annotations

import math
from collections import namedtuple
from functools import lru_cache

import numpy as np

from ..emit.bundle import KernelInfo
from ..errors import InputTypeError, ShapeError


class KernelFunction:
    """One quantity: ``f(q)`` with q of shape (dof,) gives one result, (n, dof) gives n results."""

    def __init__(self, owner, info: KernelInfo, one=None, batch=None, ffi=None, py=None):
        self.__name__ = self.name = info.name
        self._owner = owner
        self.info = info
        self.data_inputs = [(n, tuple(s)) for n, s in info.inputs if n != "params"]
        self.takes_params = any(n == "params" for n, _ in info.inputs)
        self.outputs = [(n, tuple(s)) for n, s in info.outputs]
        self.output_shape = self.outputs[0][1]
        self.result = namedtuple(f"{info.name}_result", [n for n, _ in self.outputs]) if len(self.outputs) > 1 else None
        self._one, self._batch, self._py = one, batch, py
        self._buf = ffi.from_buffer if ffi is not None else None
        self._extra: tuple = ()
        self._call = self._fast_call() if one is not None and self.data_inputs else None
        returns = (f"array of shape {self.output_shape}" if self.result is None else
                   f"({', '.join(f'{n} {s}' for n, s in self.outputs)}), a named tuple")
        self.__doc__ = (f"{info.name}({', '.join(n for n, _ in self.data_inputs)}) -> {returns} "
                        f"(or (n, ...) for a batch); {info.ops['mul']} Mu, {info.ops['add']} Ad")

    def __repr__(self) -> str:
        return f"<kinegen kernel {self.info.cname} ({self._owner.backend})>"

    def _arrays(self, args) -> tuple[list[np.ndarray], int | None]:
        """The inputs as float64 arrays and the batch size (None: one sample). Inputs broadcast like
        NumPy's: one sample of an input beside batches of the others is used for every sample
        (``rnea_base(q, qd, qdd, beta)`` with one identified ``beta`` for a whole trajectory)."""
        if len(args) != len(self.data_inputs):
            names = ", ".join(n for n, _ in self.data_inputs)
            raise TypeError(f"{self.name}() takes {len(self.data_inputs)} array(s) ({names}), got {len(args)}")
        arrays, batch, first = [], None, None
        for (name, shape), arg in zip(self.data_inputs, args):
            a = self._real(name, shape, arg)
            if a.shape == shape:
                n = None
            elif a.ndim == len(shape) + 1 and a.shape[1:] == shape:
                n = a.shape[0]
            else:
                raise ShapeError(f"{self.name}: {name} has shape {a.shape}; expected {shape} "
                                 f"or (n, {', '.join(map(str, shape))})")
            if n is not None and batch is not None and n != batch:
                raise ShapeError(f"{self.name}: {name} has {n} samples but {first} has {batch}")
            if n is not None and batch is None:
                batch, first = n, name
            arrays.append(a)
        if batch is not None:
            arrays = [a if a.ndim == len(shape) + 1 else np.ascontiguousarray(np.broadcast_to(a, (batch,) + shape))
                      for a, (_, shape) in zip(arrays, self.data_inputs)]
        return arrays, batch

    def _real(self, name: str, shape: tuple, arg) -> np.ndarray:
        """``arg`` as a C-contiguous float64 array of one dimension or more: int and float dtypes only."""
        expected = f"{shape} or (n, {', '.join(map(str, shape))})"
        try:
            a = np.asarray(arg)
        except (TypeError, ValueError):  # ragged nesting, objects numpy cannot take
            raise ShapeError(f"{self.name}: {name} must be an array of real numbers of shape {expected}") from None
        if a.dtype.kind not in _REAL_KINDS:
            raise InputTypeError(f"{self.name}: {name} must be an array of real numbers, got "
                                 f"{_KIND_NAMES.get(a.dtype.kind, a.dtype.name)}")
        if a.ndim == 0:
            raise ShapeError(f"{self.name}: {name} is a scalar; expected shape {expected}")
        return np.ascontiguousarray(a, dtype=np.float64)

    def _out(self, out, n: int | None) -> np.ndarray:
        """``out`` checked for a single-output kernel (a new array when None)."""
        return self._outs(out, n)[0]

    def _outs(self, out, n: int | None) -> list[np.ndarray]:
        """The output arrays: new ones when ``out`` is None, else ``out`` checked (one array, or a
        sequence of arrays in output order for a kernel with several outputs)."""
        shapes = [s if n is None else (n,) + s for _, s in self.outputs]
        if out is None:
            return [np.empty(s) for s in shapes]
        given = [out] if self.result is None else out
        if self.result is not None and not (isinstance(out, (tuple, list)) and len(out) == len(shapes)):
            raise ShapeError(f"{self.name}: out must be a sequence of {len(shapes)} arrays "
                             f"({', '.join(n for n, _ in self.outputs)})")
        for (name, _), o, shape in zip(self.outputs, given, shapes):
            if not (isinstance(o, np.ndarray) and o.dtype == np.float64 and o.shape == shape
                    and o.flags.c_contiguous and o.flags.writeable):
                raise ShapeError(f"{self.name}: out{'' if self.result is None else f' ({name})'} must be a "
                                 f"writable C-contiguous float64 array of shape {shape}")
        for i in range(len(given)):  # the C kernels take restrict pointers: outputs may not overlap
            for j in range(i):
                if np.may_share_memory(given[i], given[j]):
                    raise ShapeError(f"{self.name}: out arrays {self.outputs[j][0]} and {self.outputs[i][0]} "
                                     "share memory; give each output its own array")
        return list(given)

    def __call__(self, *args, out: np.ndarray | None = None) -> np.ndarray:
        """Evaluate; ``out`` (optional) receives the result without allocating."""
        return self._general(args, out)

    def public(self):
        """The callable users get as ``kernels.<quantity>``: the fast closure where there is one."""
        f = self._call or self
        if f is not self:
            f.__name__ = f.__qualname__ = self.name
            f.__doc__ = self.__doc__
            f.kernel = self
        return f

    def _general(self, args, out):
        arrays, n = self._arrays(args)
        if self._py is not None:
            result = self._py(*arrays, *((self._owner.params,) if self.takes_params else ()))
            results = (result,) if self.result is None else result
            if out is None:
                return results[0] if self.result is None else self.result(*results)
            for o, r in zip(self._outs(out, n), results):
                o[...] = r
            return out
        outs = self._outs(out, n)
        if out is not None:  # the C kernels take restrict pointers: no input may alias an output
            arrays = [a.copy() if any(np.may_share_memory(a, o) for o in outs) else a for a in arrays]
        buf = self._buf
        ptrs = [buf(x) for x in arrays] + list(self._extra) + [buf(o) for o in outs]
        if n is None:
            self._one(*ptrs)
        elif n:
            self._batch(n, *ptrs)
        if out is not None:
            return out
        return outs[0] if self.result is None else self.result(*outs)

    def _fast_call(self):
        """A closure for the common case: one float64 C-contiguous sample of every input.

        It keeps the cdata pointers of the last input arrays and ``out`` it saw, so a control loop
        that refills the same arrays pays for argument checks and the C call only (the arrays are
        held, so their memory cannot move while cached). The cached ``out`` shares no memory with
        the cached inputs: that is checked once, when one of them is new; a call whose ``out``
        overlaps an input takes the general path, which copies that input first. The closure is
        :data:`FAST_CALL` specialized to the kernel's numbers of inputs and outputs, so every kernel shares one
        output path without paying a Python call for it (that costs ~100 ns, a sixth of a call).
        """
        shapes = tuple(shape for _, shape in self.data_inputs)
        slots: list = [(_UNSET, None)] * len(shapes)  # (last array, its pointer) per input, one tuple each
        last: list = [(None, None, None)]  # (last out, its pointer, its end), one tuple
        admit, admit_out = self._admitters(shapes, slots, last)
        scope = {"general": self._general, "buf": self._buf, "one": self._one, "empty": np.empty,
                 "out_shapes": [s for _, s in self.outputs], "result": self.result, "slots": slots,
                 "last": last, "admit": admit, "admit_out": admit_out, "kernel": self}
        exec(_fast_call_code(len(shapes), len(self.outputs)), scope)  # kinegen's own template, specialized by ints
        return scope["call"]

    def _admitters(self, shapes, slots, last):
        """The fast path's cache-miss steps: take a new input, take a new ``out``.

        Both keep the memory of the cached ``out`` apart from that of every cached input; either
        returns None to send the call to the general path (not one plain float64 sample, or an
        overlap). Every array here is C-contiguous, so comparing the byte ranges of the cdata
        pointers is exact (and several times cheaper than ``np.may_share_memory``). An array and its
        pointer are stored as one tuple, so no thread ever pairs an array with another's pointer.
        """
        buf, f64, ndarray = self._buf, _F64, np.ndarray
        sizes = [8 * math.prod(shape) for shape in shapes]
        out_size = 8 * math.prod(self.output_shape)

        def admit(i: int, a, out):
            """Cache input ``a`` in slot ``i``; its pointer, or None."""
            if type(a) is not ndarray or a.dtype is not f64 or a.shape != shapes[i]:
                return None
            try:
                p = buf(a)  # raises for a non-contiguous view
            except (BufferError, ValueError, TypeError):
                return None
            cached, start, end = last[0]
            if cached is not None:
                if out is not cached:
                    last[0] = (None, None, None)  # never checked against a: checked when it is next used
                elif p < end and start < p + sizes[i]:
                    return None
            slots[i] = (a, p)
            return p

        def admit_out(out):
            """Cache ``out`` (validated) beside the cached inputs; its pointer, or None on overlap."""
            res = self._out(out, None)
            start = buf(res)
            end = start + out_size
            for (_, p), size in zip(slots, sizes):
                if p is not None and p < end and start < p + size:
                    return None
            last[0] = (res, start, end)
            return start

        return admit, admit_out


FAST_CALL = """
def call(*args, out=None):
    if len(args) != {n}:
        return general(args, out)
    {names}, = args
{pointers}
    if {missing}:
        return general(args, out)
    if out is None:
{allocate}
        one({ptrs}, *kernel._extra, {buffers})
        return {result}
    cached = last[0]
    if out is cached[0] and not {several}:
        po = cached[1]
    else:
        po = None if {several} else admit_out(out)
        if po is None:
            return general(args, out)
    one({ptrs}, *kernel._extra, po)
    return out
"""


@lru_cache(maxsize=None)
def _fast_call_code(n: int, m: int):
    """The fast closure's code for a kernel of ``n`` data inputs (n >= 1) and ``m`` outputs: the one
    output path, with the inputs and outputs unrolled (compiled once per (n, m)); ``out=`` of a
    kernel with several outputs takes the general path."""
    source = FAST_CALL.format(
        n=n, names=", ".join(f"a{i}" for i in range(n)),
        pointers="\n".join(f"    s{i} = slots[{i}]\n    p{i} = s{i}[1] if a{i} is s{i}[0] else admit({i}, a{i}, out)"
                           for i in range(n)),
        missing=" or ".join(f"p{i} is None" for i in range(n)), ptrs=", ".join(f"p{i}" for i in range(n)),
        allocate="\n".join(f"        r{j} = empty(out_shapes[{j}])" for j in range(m)),
        buffers=", ".join(f"buf(r{j})" for j in range(m)),
        result="r0" if m == 1 else "result(" + ", ".join(f"r{j}" for j in range(m)) + ")",
        several="True" if m > 1 else "False")
    return compile(source, f"<kinegen fast call, {n} inputs, {m} outputs>", "exec")


_F64 = np.dtype(np.float64)
_REAL_KINDS = frozenset("iuf")  # int, unsigned and float dtypes; bool is refused (True is no angle)
_UNSET = object()
_KIND_NAMES = {"U": "str", "S": "bytes", "V": "void", "O": "object"}
