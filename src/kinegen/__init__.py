"""kinegen: exact, fast kinematics and dynamics code for robots.

``kinegen.robot(name_or_path)`` parses a robot file, ``kinegen.load(robot)`` builds and loads its
kernels, ``kinegen.count(robot, quantity)`` gives the operation count, and
``kinegen.closed_form(robot, quantity)`` the simplified SymPy matrix.
"""
__version__ = "0.1.0"

from . import errors  # noqa: E402
from . import kinds  # noqa: E402,F401  (registers the robot kinds)
from .api import closed_form, count, load, robot, singularities  # noqa: E402
from . import denoc, ik, planar, stewart, trajectory  # noqa: E402
from .solvers import simulate  # noqa: E402
from .identification import base_parameters, identify  # noqa: E402

__all__ = ["__version__", "base_parameters", "identify", "closed_form", "count", "denoc", "errors", "ik", "planar", "stewart", "trajectory", "load", "robot", "simulate", "singularities"]
