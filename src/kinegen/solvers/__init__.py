"""Numeric algorithms that call the generated kernels."""
from .simulate import Simulation, simulate

__all__ = ["Simulation", "simulate"]
