"""Progress lines on standard error while a robot's kernels are derived and compiled.

One line per kernel (``kinegen: generic6r: deriving jacobian_det (15/28)``) and one per compile,
so that a robot that takes minutes says what it is doing. Shown when standard error is a
terminal, or when asked (``KINEGEN_PROGRESS=1`` or :func:`configure`); never when stderr is
piped, with ``KINEGEN_PROGRESS=0`` or ``kinegen --quiet``. Derivation lines start only once the
run has taken ``DELAY`` seconds, so quick robots stay silent. Only what is printed depends on
the clock: the derived kernels and emitted files never do.
"""
from __future__ import annotations

import os
import sys
import time

DELAY = 2.0  # seconds of deriving before the per-kernel lines start

_forced: bool | None = None  # configure(): True always, False never, None: environment / terminal


def configure(show: bool | None) -> None:
    """Show progress always (True), never (False) or when stderr is a terminal (None)."""
    global _forced
    _forced = show


def enabled() -> bool:
    """Whether progress lines are printed now (see the module docstring for the rule)."""
    if _forced is not None:
        return _forced
    env = os.environ.get("KINEGEN_PROGRESS", "").strip()
    if env in ("0", "1"):
        return env == "1"
    stream = sys.stderr
    return bool(stream is not None and hasattr(stream, "isatty") and stream.isatty())


def say(line: str) -> None:
    """Print ``kinegen: line`` on stderr when progress is enabled."""
    if enabled():
        print(f"kinegen: {line}", file=sys.stderr, flush=True)


class Steps:
    """Numbered steps of one run (the quantities of a bundle): ``step(name)`` announces the next
    one, once the run has lasted ``delay`` seconds."""

    def __init__(self, robot: str, total: int, delay: float = DELAY):
        self.robot, self.total, self.delay = robot, total, delay
        self.start = time.monotonic()
        self.done = 0

    def step(self, verb: str, name: str) -> None:
        self.done += 1
        if time.monotonic() - self.start >= self.delay:
            say(f"{self.robot}: {verb} {name} ({self.done}/{self.total})")
