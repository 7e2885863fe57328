"""Robot model: parse and validate serial robot files into frozen dataclasses (robot files of every
kind are read through :func:`kinegen.robot` / :mod:`kinegen.kind`)."""
from .loader import parse_serial, parse_urdf_wrapper
from .numeric import NumericChain, numeric_chain, param_vector
from .types import Drive, Frame, Inertia, Joint, Parameter, Point, Robot

__all__ = ["Drive", "Frame", "Inertia", "Joint", "NumericChain", "Parameter", "Point", "Robot",
           "numeric_chain", "param_vector", "parse_serial", "parse_urdf_wrapper"]
