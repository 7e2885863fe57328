"""The runtime: compile generated C through cffi into a cache (or execute the NumPy module), load it
once per process, and wrap kernels as Python callables on a handle per user."""
from .compile import build, build_key, compile_flags
from .function import KernelFunction
from .kernels import BACKENDS, KernelSet, load, load_bundle, shared

__all__ = ["BACKENDS", "KernelFunction", "KernelSet", "build", "build_key", "compile_flags", "load", "load_bundle", "shared"]
