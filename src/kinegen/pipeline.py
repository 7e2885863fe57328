"""Robot → kernels → sources for any registered kind: the generate step of the CLI, tools and tests.

Each step lives with its job: derivations in :mod:`kinegen.derive` (memoized in ``derive.memo``),
rendering in :mod:`kinegen.emit.bundle`, the caches in :mod:`kinegen.cache`; the model's kind
(:mod:`kinegen.kind`) says which quantities it has and how its header reads.
"""
from __future__ import annotations

from .cache import cached_bundle as _cached_bundle, write_bundle
from .emit.bundle import Bundle
from .ir import Kernel
from .kind import kind_of

__all__ = ["Bundle", "cached_bundle", "derive", "generate", "quantities", "write_bundle"]


def quantities(model) -> list[str]:
    """The quantities kinegen derives for this model, in a fixed order."""
    return kind_of(model).quantities(model)


def derive(model, quantity: str, numeric: bool = False) -> Kernel:
    """The optimized kernel of one quantity (memoized by model fingerprint and options)."""
    return kind_of(model).derive(model, quantity, numeric)


def generate(model, numeric: bool = False, kernels=None) -> Bundle:
    """The kernels of ``model`` (default set, or those named) rendered as C, header, cffi declarations
    and NumPy; deterministic."""
    return kind_of(model).generate(model, numeric, kernels)


def cached_bundle(model, numeric: bool = False, kernels=None) -> Bundle:
    """``generate`` through the on-disk bundle cache."""
    kind = kind_of(model)
    chosen = None if kernels is None else kind.selection(model, kernels)
    return _cached_bundle(model, numeric or kind.numeric_only, kind.generate, chosen)
