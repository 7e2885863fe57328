"""Robot model: parse and validate robot files into frozen dataclasses."""
from .loader import builtin_names, load_robot, parse_robot
from .numeric import NumericChain, numeric_chain, param_vector
from .types import Drive, Frame, Inertia, Joint, Parameter, Point, Robot

__all__ = ["Drive", "Frame", "Inertia", "Joint", "NumericChain", "Parameter", "Point", "Robot",
           "builtin_names", "load_robot", "numeric_chain", "param_vector", "parse_robot"]
