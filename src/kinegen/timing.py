"""Where generation time goes: named phases, timed only while a :class:`Recorder` is active.

``with phase("cse"):`` costs one list lookup when nothing records. Under a recorder
(``tools/profile_generation.py``), each phase's *exclusive* time (its own, minus the phases nested
in it) is added to the row of the kernel being derived (``with kernel_row("rnea"):``), so a
derivation that asks for another kernel (det J needs the link Jacobians) charges that one to its
own row. Nothing here changes what is derived: only the clock is read.
"""
from __future__ import annotations

import resource
import time
from collections import defaultdict
from contextlib import contextmanager

_ACTIVE: list["Recorder"] = []


class Recorder:
    """Exclusive seconds per (row, phase), the order rows first appeared and peak RSS after each."""

    def __init__(self) -> None:
        self.seconds: dict[str, dict[str, float]] = defaultdict(lambda: defaultdict(float))
        self.peak_kb: dict[str, int] = {}
        self._rows: list[str] = ["(other)"]
        self._stack: list[list[float]] = []  # [start, time spent in nested phases]

    def __enter__(self) -> "Recorder":
        _ACTIVE.append(self)
        return self

    def __exit__(self, *exc) -> None:
        _ACTIVE.remove(self)

    def _begin(self) -> None:
        self._stack.append([time.perf_counter(), 0.0])

    def _end(self, name: str) -> None:
        start, nested = self._stack.pop()
        spent = time.perf_counter() - start
        row = self._rows[-1]
        self.seconds[row][name] += spent - nested
        if self._stack:
            self._stack[-1][1] += spent
        self.peak_kb[row] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss

    @property
    def rows(self) -> list[str]:
        """The rows in the order they first recorded time."""
        return list(self.seconds)

    def export(self) -> list:
        """Plain data of what was recorded (to send from a worker process to the parent)."""
        return [(row, dict(self.seconds[row]), self.peak_kb.get(row, 0)) for row in self.rows]

    def merge(self, data: list) -> None:
        """Add what a worker recorded (``export()``) to this recorder's rows."""
        for row, phases, peak in data:
            for name, seconds in phases.items():
                self.seconds[row][name] += seconds
            self.peak_kb[row] = max(self.peak_kb.get(row, 0), peak)


def active() -> Recorder | None:
    """The recorder in use, or None (nothing is timed)."""
    return _ACTIVE[-1] if _ACTIVE else None


@contextmanager
def in_worker():
    """Record the enclosed block afresh (in a forked worker, whose copy of the parent's recorder
    would be lost): yields a list that receives ``export()`` of it, empty when nothing records."""
    out: list = []
    if not _ACTIVE:
        yield out
        return
    saved = _ACTIVE[:]
    _ACTIVE.clear()
    rec = Recorder()
    try:
        with rec:
            yield out
    finally:
        _ACTIVE[:] = saved
        out.extend(rec.export())


@contextmanager
def phase(name: str):
    """Time the enclosed block as phase ``name`` of the current row (when recording)."""
    if not _ACTIVE:
        yield
        return
    rec = _ACTIVE[-1]
    rec._begin()
    try:
        yield
    finally:
        rec._end(name)


@contextmanager
def kernel_row(name: str):
    """Charge the phases inside to row ``name`` (a quantity) instead of the enclosing one."""
    if not _ACTIVE:
        yield
        return
    rec = _ACTIVE[-1]
    rec._rows.append(name)
    try:
        yield
    finally:
        rec._rows.pop()
