"""``kinegen.trajectory``: the report's rest-to-rest profiles (Peisekah, Gutman, piecewise constant
acceleration) as derived closed forms and generated kernels, their minimum durations, synchronised
joint plans, point-to-point motion between tool poses, straight TCP lines, dynamics along a motion
and plots."""
from . import plots  # noqa: F401  (kinegen.trajectory.plots)
from .dynamics import Loads, Tracking, loads, replay
from .planning import (PointToPoint, Profile, TaskMotion, min_duration, point_to_point, profile, sum_abs,
                       synchronized, task_line)
from .profiles import PRINTED, PROFILES, constants, shape

__all__ = ["Loads", "PRINTED", "PROFILES", "PointToPoint", "Profile", "TaskMotion", "Tracking", "constants",
           "loads", "min_duration", "point_to_point", "profile", "replay", "shape", "sum_abs", "synchronized",
           "task_line"]
