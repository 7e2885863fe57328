"""The former name of :mod:`kinegen.planar` (planar parallel manipulators by DeNOC), kept because
earlier READMEs promised ``kinegen.denoc.inverse_dynamics``."""
from .planar import InverseDynamics, PlanarParallel, drivers, inverse_dynamics, platform_pose

__all__ = ["InverseDynamics", "PlanarParallel", "drivers", "inverse_dynamics", "platform_pose"]
