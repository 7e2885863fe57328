"""Operation counts of kernels, by the conventions of the architecture page."""
from .count import OpCount, cheapest, count_expr, count_kernel

__all__ = ["OpCount", "cheapest", "count_expr", "count_kernel"]
