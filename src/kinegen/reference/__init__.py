"""Independent plain-NumPy implementations used as the oracle by tests and tools/bench.py.

Never imports derive, ir or SymPy: robots come in as a ``NumericChain`` of floats.
"""
from . import differential, dynamics, kinematics
from .kinematics import dh, fk, frame, link_transforms, points

__all__ = ["dh", "differential", "dynamics", "fk", "frame", "kinematics", "link_transforms", "points"]
