"""Kernel IR and the passes over it."""
from .kernel import Builder, Kernel, Tensor, is_trivial
from .passes import cse, optimize, propagate_copies, remove_dead, rename, schedule, share_trig

__all__ = ["Builder", "Kernel", "Tensor", "cse", "is_trivial", "optimize", "propagate_copies",
           "remove_dead", "rename", "schedule", "share_trig"]
