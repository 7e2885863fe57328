"""Measured data for identification from CSV: a header row naming the columns ``t``, ``q1..qN``,
optionally ``qd1..qN`` and ``qdd1..qN``, and ``tau1..tauN``. Missing rates are obtained from q by a
zero-phase low-pass filter (Butterworth, forward and backward with scipy.signal.filtfilt, so no
delay) followed by central differences (numpy.gradient), the usual identification practice
(Gautier 1997; Khalil & Dombre 2002, Sec. 12.5)."""
from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import IdentificationError, ModelError
from ..model.files import read_text_bounded

MAX_DATA_FILE = 256 * 1024 * 1024


@dataclass(frozen=True)
class Measurements:
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    differentiated: bool  # qd, qdd came from filtering and differentiating q


def read_measurements(path, dof: int, cutoff: float | None = None, order: int = 4) -> Measurements:
    """Read a CSV file (module docstring); ``cutoff`` (Hz) of the zero-phase filter applied to q
    before differentiating when the file has no qd/qdd columns (default: a fifth of the Nyquist rate)."""
    source = str(path)
    try:
        text = read_text_bounded(Path(path), MAX_DATA_FILE, what="identification data")
    except ModelError as exc:
        raise IdentificationError(str(exc)) from None
    rows = list(csv.reader(text.splitlines()))
    if len(rows) < 2:
        raise IdentificationError(f"{source}: expected a header row and at least one data row")
    head = [h.strip() for h in rows[0]]
    index = {h: i for i, h in enumerate(head)}
    need = ["t"] + [f"q{i}" for i in range(1, dof + 1)] + [f"tau{i}" for i in range(1, dof + 1)]
    missing = [c for c in need if c not in index]
    if missing:
        raise IdentificationError(f"{source}: missing column(s) {', '.join(missing)}; expected t, q1..q{dof}, "
                                  f"optionally qd1..qd{dof} and qdd1..qdd{dof}, and tau1..tau{dof}")
    data = np.empty((len(rows) - 1, len(head)))
    for r, row in enumerate(rows[1:], start=2):
        if len(row) != len(head):
            raise IdentificationError(f"{source}: row {r} has {len(row)} values; expected {len(head)} (the header's)")
        try:
            data[r - 2] = [float(v) for v in row]
        except ValueError:
            raise IdentificationError(f"{source}: row {r} holds a value that is not a number") from None
    col = lambda prefix: data[:, [index[f"{prefix}{i}"] for i in range(1, dof + 1)]]
    t, q, tau = data[:, index["t"]], col("q"), col("tau")
    has_rates = all(f"{p}{i}" in index for p in ("qd", "qdd") for i in range(1, dof + 1))
    if has_rates:
        return Measurements(t, q, col("qd"), col("qdd"), tau, False)
    qd, qdd = differentiate(t, q, cutoff, order, source)
    return Measurements(t, q, qd, qdd, tau, True)


def differentiate(t: np.ndarray, q: np.ndarray, cutoff: float | None = None, order: int = 4,
                  source: str = "data") -> tuple[np.ndarray, np.ndarray]:
    """qd, qdd from uniformly sampled q: zero-phase Butterworth low pass (``cutoff`` Hz), then
    central differences."""
    from scipy.signal import butter, filtfilt

    dt = np.diff(t)
    if t.size < 3 * (order + 1) or not np.all(np.isfinite(t)) or np.any(dt <= 0) \
            or np.ptp(dt) > 1e-6 * max(np.mean(dt), np.finfo(float).tiny):
        raise IdentificationError(f"{source}: differentiating q needs at least {3 * (order + 1)} samples at a "
                                  "uniform, increasing time step t; give qd and qdd columns otherwise")
    rate = 1.0 / np.mean(dt)
    cutoff = rate / 10 if cutoff is None else cutoff
    if not 0 < cutoff < rate / 2:
        raise IdentificationError(f"{source}: filter cutoff {cutoff} Hz; expected between 0 and the Nyquist "
                                  f"rate {rate / 2:g} Hz")
    b, a = butter(order, cutoff / (rate / 2))
    qf = filtfilt(b, a, q, axis=0)
    qd = np.gradient(qf, t, axis=0)
    return qd, np.gradient(qd, t, axis=0)
