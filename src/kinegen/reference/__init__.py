"""Independent plain-NumPy implementations used as the oracle by tests and tools/bench.py.

Never imports derive, ir or SymPy: robots come in as a ``NumericChain`` of floats.
"""
from . import differential, dynamics, kinematics, parallel
from .kinematics import dh, fk, frame, link_transforms, points

__all__ = ["dh", "differential", "dynamics", "parallel", "fk", "frame", "kinematics", "link_transforms", "points"]
