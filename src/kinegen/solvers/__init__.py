"""Numeric algorithms that call the generated kernels."""
from .discrete import Step, euler_step, rk4_step
from .dynamics import forward_dynamics
from .simulate import Simulation, simulate

__all__ = ["Simulation", "Step", "euler_step", "forward_dynamics", "rk4_step", "simulate"]
