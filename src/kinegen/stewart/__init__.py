"""Gough–Stewart platforms (Merlet 1993): inverse kinematics, inverse Jacobians, direct kinematics.

``inverse(platform, pose)`` gives the leg lengths, ``forward(platform, rho, guess, method)`` the
pose (methods "newton", "newton-constant", "euler-constant", "reduced", "all").
"""
from .assembly import AssemblyModes
from .direct import METHODS, DirectResult, euler_inverse_jacobian, forward, inverse, inverse_jacobian
from .newton import DirectResults
from .kernels import PlatformKernels, load
from .model import Platform
from .poses import euler_from_pose, pose_from_euler

__all__ = ["AssemblyModes", "DirectResult", "DirectResults", "METHODS", "Platform", "PlatformKernels", "euler_from_pose",
           "euler_inverse_jacobian", "forward", "inverse", "inverse_jacobian", "load", "pose_from_euler"]
