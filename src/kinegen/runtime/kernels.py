"""Python callables over compiled (cffi) or NumPy kernels: one sample ``(dof,)`` or a batch ``(n, dof)``."""
from __future__ import annotations

import math
import os
import types

import numpy as np

from ..errors import InputTypeError, ShapeError
from ..model import Robot, load_robot, param_vector
from ..pipeline import Bundle, KernelInfo, cache_root, cached_bundle
from .compile import build

BACKENDS = ("c", "numpy")


class KernelFunction:
    """One quantity: ``f(q)`` with q of shape (dof,) gives one result, (n, dof) gives n results."""

    def __init__(self, owner: "Kernels", info: KernelInfo, one=None, batch=None, ffi=None, py=None):
        self.__name__ = self.name = info.name
        self._owner = owner
        self.info = info
        self.data_inputs = [(n, tuple(s)) for n, s in info.inputs if n != "params"]
        self.takes_params = any(n == "params" for n, _ in info.inputs)
        self.output_shape = tuple(info.outputs[0][1])
        self._one, self._batch, self._ffi, self._py = one, batch, ffi, py
        self._shape0 = self.data_inputs[0][1] if self.data_inputs else ()
        self._buf = ffi.from_buffer if ffi is not None else None
        self._extra: tuple = ()
        self._call = self._fast_call() if one is not None else None
        self.__doc__ = (f"{info.name}({', '.join(n for n, _ in self.data_inputs)}) -> array of shape "
                        f"{self.output_shape} (or (n, ...) for a batch); {info.ops['mul']} Mu, "
                        f"{info.ops['add']} Ad")

    def __repr__(self) -> str:
        return f"<kinegen kernel {self.info.cname} ({self._owner.backend})>"

    def _arrays(self, args) -> tuple[list[np.ndarray], int | None]:
        if len(args) != len(self.data_inputs):
            names = ", ".join(n for n, _ in self.data_inputs)
            raise TypeError(f"{self.name}() takes {len(self.data_inputs)} array(s) ({names}), got {len(args)}")
        arrays, batch = [], None
        for (name, shape), arg in zip(self.data_inputs, args):
            a = self._real(name, shape, arg)
            if a.shape == shape:
                n = None
            elif a.ndim == len(shape) + 1 and a.shape[1:] == shape:
                n = a.shape[0]
            else:
                raise ShapeError(f"{self.name}: {name} has shape {a.shape}; expected {shape} "
                                 f"or (n, {', '.join(map(str, shape))})")
            if arrays and n != batch:
                raise ShapeError(f"{self.name}: {name} has shape {a.shape} but the first input has "
                                 f"{'no batch axis' if batch is None else f'{batch} samples'}")
            batch = n
            arrays.append(a)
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
        shape = self.output_shape if n is None else (n,) + self.output_shape
        if out is None:
            return np.empty(shape)
        if not (isinstance(out, np.ndarray) and out.dtype == np.float64 and out.shape == shape
                and out.flags.c_contiguous and out.flags.writeable):
            raise ShapeError(f"{self.name}: out must be a writable C-contiguous float64 array of "
                             f"shape {shape}")
        return out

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
            if out is not None:
                self._out(out, n)[...] = result
                return out
            return result
        res = self._out(out, n)
        if out is not None:  # the C kernels take restrict pointers: no input may alias the output
            arrays = [a.copy() if np.may_share_memory(a, res) else a for a in arrays]
        buf = self._buf
        ptrs = [buf(x) for x in arrays]
        if n is None:
            self._one(*ptrs, *self._extra, buf(res))
        elif n:
            self._batch(n, *ptrs, *self._extra, buf(res))
        return res

    def _fast_call(self):
        """A closure for the common case: one float64 C-contiguous sample of every input.

        It keeps the cdata pointers of the last input arrays and ``out`` it saw, so a control loop
        that refills the same arrays pays for argument checks and the C call only (the arrays are
        held, so their memory cannot move while cached). The cached ``out`` shares no memory with
        the cached inputs: that is checked once, when one of them is new; a call whose ``out``
        overlaps an input takes the general path, which copies that input first.
        """
        general, buf, one, empty = self._general, self._buf, self._one, np.empty
        shapes = tuple(shape for _, shape in self.data_inputs)
        count, out_shape = len(shapes), self.output_shape
        seen: list = [_UNSET] * count  # last arrays (never ``is`` an argument at first)
        ptrs: list = [None] * count  # and their pointers
        last_out = [None, None, None]  # last out, its pointer and its end
        admit, admit_out = self._admitters(shapes, seen, ptrs, last_out)

        def call(*args, out=None):
            if len(args) != count:
                return general(args, out)
            pa = []
            for i, a in enumerate(args):
                p = ptrs[i] if a is seen[i] else admit(i, a, out)
                if p is None:
                    return general(args, out)
                pa.append(p)
            if out is None:
                res = empty(out_shape)
                one(*pa, *self._extra, buf(res))
                return res
            if out is not last_out[0] and admit_out(out) is None:
                return general(args, out)
            one(*pa, *self._extra, last_out[1])
            return out

        if count == 3:
            return self._fast_call3(general, seen, ptrs, last_out, admit, admit_out)
        if count != 1:
            return call

        def call1(*args, out=None):  # the one-input kernels (fk, jacobian, ...): no loop at all
            if len(args) != 1:
                return general(args, out)
            q = args[0]
            if q is seen[0]:
                pq = ptrs[0]
            else:
                pq = admit(0, q, out)
                if pq is None:
                    return general(args, out)
            if out is None:
                res = empty(out_shape)
                one(pq, *self._extra, buf(res))
                return res
            if out is not last_out[0] and admit_out(out) is None:
                return general(args, out)
            one(pq, *self._extra, last_out[1])
            return out

        return call1

    def _admitters(self, shapes, seen, ptrs, last_out):
        """The fast path's cache-miss steps: take a new input, take a new ``out``.

        Both keep the memory of ``last_out[0]`` apart from that of every array in ``seen``; either
        returns None to send the call to the general path (not one plain float64 sample, or an
        overlap). Every array here is C-contiguous, so comparing the byte ranges of the cdata
        pointers is exact (and several times cheaper than ``np.may_share_memory``).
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
            cached = last_out[0]
            if cached is not None:
                if out is not cached:
                    last_out[0] = None  # never checked against a: checked when it is next used
                elif p < last_out[2] and last_out[1] < p + sizes[i]:
                    return None
            seen[i], ptrs[i] = a, p
            return p

        def admit_out(out):
            """Cache ``out`` (validated) beside the cached inputs; its pointer, or None on overlap."""
            res = self._out(out, None)
            start = buf(res)
            end = start + out_size
            for p, size in zip(ptrs, sizes):
                if p < end and start < p + size:
                    return None
            last_out[:] = res, start, end
            return start

        return admit, admit_out

    def _fast_call3(self, general, seen, ptrs, last_out, admit, admit_out):
        """``_fast_call`` unrolled for the three-input kernels (rnea, forward dynamics, ...)."""
        buf, one, empty = self._buf, self._one, np.empty
        out_shape = self.output_shape

        def call3(*args, out=None):
            if len(args) != 3:
                return general(args, out)
            a, b, c = args
            pa = ptrs[0] if a is seen[0] else admit(0, a, out)
            pb = ptrs[1] if b is seen[1] else admit(1, b, out)
            pc = ptrs[2] if c is seen[2] else admit(2, c, out)
            if pa is None or pb is None or pc is None:
                return general(args, out)
            if out is None:
                res = empty(out_shape)
                one(pa, pb, pc, *self._extra, buf(res))
                return res
            if out is not last_out[0] and admit_out(out) is None:
                return general(args, out)
            one(pa, pb, pc, *self._extra, last_out[1])
            return out

        return call3


_F64 = np.dtype(np.float64)
_REAL_KINDS = frozenset("iuf")  # int, unsigned and float dtypes; bool is refused (True is no angle)
_UNSET = object()
_KIND_NAMES = {"U": "str", "S": "bytes", "V": "void", "O": "object"}


class Kernels:
    """The kernels of one robot: methods named after quantities (``fk``, ``link_transforms``, …)."""

    def __init__(self, robot: Robot, bundle: Bundle, backend: str, params=None, module=None, entry=None):
        self.robot = robot
        self.backend = backend
        self.numeric = bundle.numeric
        self.bundle = bundle
        self.cache_entry = entry
        self.quantities = [k.name for k in bundle.kernels]
        self._ffi = getattr(module, "ffi", None)
        self._functions: list[KernelFunction] = []
        namespace = None
        if backend == "numpy":
            namespace = types.ModuleType(f"kinegen_numpy_{robot.name}")
            exec(compile(bundle.numpy_source, f"<kinegen {robot.name}_numpy.py>", "exec"), namespace.__dict__)
        for info in bundle.kernels:
            if backend == "c":
                f = KernelFunction(self, info, getattr(module.lib, info.cname),
                                   getattr(module.lib, info.cname + "_batch"), self._ffi)
            else:
                f = KernelFunction(self, info, py=getattr(namespace, info.name))
            setattr(self, info.name, f.public())
            self._functions.append(f)
        self.params = params

    @property
    def params(self) -> np.ndarray:
        """Run-time parameter values in declaration order (a copy; assign to change them)."""
        return self._params.copy()

    @params.setter
    def params(self, value) -> None:
        vec = param_vector(self.robot, value)
        if self.numeric and value is not None and not np.array_equal(vec, param_vector(self.robot, None)):
            raise ValueError("these kernels were generated with numeric (baked-in) parameters; "
                             "load with numeric=False to change parameters at run time")
        self._params = vec
        if self._ffi is not None:
            ptr = self._ffi.from_buffer(self._params)
            for f in self._functions:
                f._extra = (ptr,) if f.takes_params else ()

    @property
    def param_names(self) -> list[str]:
        return [p.name for p in self.robot.parameters]

    @property
    def dof(self) -> int:
        return self.robot.dof

    @property
    def point_names(self) -> list[str]:
        """Names of the points of interest, in the order of the ``point_*`` kernels' first axis."""
        return [p.name for p in self.robot.points]

    def point_index(self, name: str) -> int:
        """Index of a named point: ``k.point_jacobians(q)[k.point_index("flange")]``."""
        names = self.point_names
        if name not in names:
            raise KeyError(f"robot '{self.robot.name}' has no point '{name}'; points: {', '.join(names) or 'none'}")
        return names.index(name)

    def __repr__(self) -> str:
        return (f"<kinegen kernels of {self.robot.name} ({self.backend}, "
                f"{'numeric' if self.numeric else 'symbolic'} parameters): {', '.join(self.quantities)}>")


class _NoParams:
    """The owner of kernels without run-time parameters (trajectory profiles, platforms)."""
    def __init__(self, backend: str):
        self.backend, self.params = backend, np.zeros(0)


def load_standalone(bundle: Bundle, backend: str) -> tuple[dict[str, KernelFunction], object, object]:
    """{kernel name: KernelFunction} of a parameterless bundle, the cffi module and its cache entry
    (both None for NumPy)."""
    owner = _NoParams(backend)
    if backend == "c":
        module, entry = build(bundle.robot, bundle.c_source, bundle.cdef, cache_root())
        return {i.name: KernelFunction(owner, i, getattr(module.lib, i.cname), getattr(module.lib, i.cname + "_batch"),
                                       module.ffi) for i in bundle.kernels}, module, entry
    if backend == "numpy":
        ns = types.ModuleType(f"kinegen_numpy_{bundle.robot}")
        exec(compile(bundle.numpy_source, f"<kinegen {bundle.robot}_numpy.py>", "exec"), ns.__dict__)
        return {i.name: KernelFunction(owner, i, py=getattr(ns, i.name)) for i in bundle.kernels}, None, None
    raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")


class StandaloneKernels:
    """The kernels of a robot without run-time parameters (Gough–Stewart platforms, planar parallel
    manipulators): one attribute per kernel, one sample or a batch; ``robot``, ``backend``,
    ``quantities``, ``bundle`` and ``cache_entry`` as for serial robots."""

    def __init__(self, robot, backend: str):
        self.robot, self.backend = robot, backend
        self.bundle = cached_bundle(robot)
        funcs, self._module, self.cache_entry = load_standalone(self.bundle, backend)
        self.quantities = list(funcs)
        for name, f in funcs.items():
            setattr(self, name, f.public())

    def __repr__(self) -> str:
        return f"<kinegen kernels of {self.robot.kind} robot {self.robot.name} ({self.backend}): {', '.join(self.quantities)}>"


_STANDALONE: dict[tuple[str, str, type], StandaloneKernels] = {}


def load_standalone_kernels(cls: type, robot, backend: str):
    """``cls(robot, backend)`` built once per robot fingerprint and backend."""
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    key = (robot.fingerprint, backend, cls)
    if key not in _STANDALONE:
        _STANDALONE[key] = cls(robot, backend)
    return _STANDALONE[key]


def load(robot: Robot | str, backend: str = "c", params=None, numeric: bool = False) -> Kernels:
    """``kinegen.load``: generate (cached), compile (cached) and wrap the kernels of ``robot``."""
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if isinstance(robot, (str, os.PathLike)):
        robot = load_robot(robot)
    if getattr(robot, "kind", None) == "gough-stewart":
        from ..stewart.kernels import load as load_platform
        return load_platform(robot, backend)
    if getattr(robot, "kind", None) == "planar-parallel":
        from ..denoc.solve import load as load_planar
        return load_planar(robot, backend)
    bundle = cached_bundle(robot, numeric)
    if backend == "numpy":
        return Kernels(robot, bundle, backend, params)
    module, entry = build(robot.name, bundle.c_source, bundle.cdef, cache_root())
    return Kernels(robot, bundle, backend, params, module, entry)
