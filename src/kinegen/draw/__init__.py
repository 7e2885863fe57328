"""Pictures of robots: ``draw`` (a PNG of one configuration), ``animate`` (a GIF or MP4 of a
motion) and ``view`` (sliders), for every kind that gives a skeleton (see :mod:`.skeleton`)."""
from .figures import animate, draw, read_motion, view
from .skeleton import Coordinate, Skeleton

__all__ = ["Coordinate", "Skeleton", "animate", "draw", "read_motion", "view"]
