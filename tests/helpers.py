"""Helpers shared by the tests (imported as ``from helpers import ...``; fixtures live in conftest.py)."""
from __future__ import annotations

import numpy as np


def relative_error(a, b) -> float:
    """max |a - b| / max(1, max |b|): the 'relative' tolerance of the brief for mixed-size entries."""
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


# a two-joint arm (R then P) that derives and compiles in seconds; a new ``d`` gives new C source
TINY_ARM = """
name = "{name}"
[parameters]
l = 0.5
[[joints]]
type = "R"
alpha = "pi/2"
a = "l"
d = {d}
[[joints]]
type = "P"
alpha = 0
a = 0.1
"""
