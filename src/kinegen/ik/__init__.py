"""Inverse kinematics: closed form (``analytic``), Newton–Raphson (``newton``), ZYZ Euler angles and
the tool-pose problems, inverse velocity and acceleration."""
from .analytic import LABELS, AnalyticSolution, analytic
from .differential import condition_number, inverse_acceleration, inverse_velocity
from .euler import joints_for_pose, matrix_to_zyz, pose_to_matrix, tool_pose, zyz_to_matrix
from .newton import NewtonResult, PrintedRun, nearest_rotation, newton, newton_as_printed, pose_error

__all__ = ["LABELS", "AnalyticSolution", "NewtonResult", "PrintedRun", "analytic", "nearest_rotation", "newton", "newton_as_printed",
           "pose_error", "condition_number", "inverse_acceleration", "inverse_velocity",
           "joints_for_pose", "matrix_to_zyz", "pose_to_matrix", "tool_pose", "zyz_to_matrix"]
