"""DeNOC (decoupled natural orthogonal complement) kinematics and inverse dynamics of planar
parallel manipulators: Khan, Krovi, Saha & Angeles (2003)."""
from .model import PlanarParallel
from .solve import InverseDynamics, drivers, inverse_dynamics, platform_pose

__all__ = ["InverseDynamics", "PlanarParallel", "drivers", "inverse_dynamics", "platform_pose"]
