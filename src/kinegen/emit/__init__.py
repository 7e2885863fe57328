"""Emit kernels as C and NumPy source through jinja2 templates."""
from .printers import CPrinter, NumpyPrinter, literal
from .render import KernelView, render, view

__all__ = ["CPrinter", "KernelView", "NumpyPrinter", "literal", "render", "view"]
