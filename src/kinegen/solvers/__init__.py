"""Numeric algorithms that call the generated kernels."""
from .dynamics import forward_dynamics
from .simulate import Simulation, simulate

__all__ = ["Simulation", "forward_dynamics", "simulate"]
