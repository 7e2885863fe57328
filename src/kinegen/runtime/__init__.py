"""Compile generated C through cffi into a cache, load it, and wrap kernels as Python callables."""
from .compile import build, build_key, compile_flags
from .runtime import Kernels, load

__all__ = ["Kernels", "build", "build_key", "compile_flags", "load"]
