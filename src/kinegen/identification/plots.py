"""Pictures of an identification (matplotlib, headless): measured and predicted torque of every joint,
the histogram of the residuals and the relative standard deviation of every base parameter."""
from __future__ import annotations

import numpy as np

from ..trajectory.plots import _pyplot, _save


def plot_identification(result, t, tau, q, qd, qdd, path, backend: str = "c") -> None:
    """One PNG: per joint tau measured vs Y_b beta; residual histogram; %sigma bar chart (log scale)."""
    plt = _pyplot()
    tau = np.asarray(tau, dtype=float)
    pred = result.predict(q, qd, qdd, backend=backend)
    n = tau.shape[1]
    fig = plt.figure(figsize=(11, 2.2 * ((n + 1) // 2) + 3.5))
    grid = fig.add_gridspec((n + 1) // 2 + 1, 2)
    for j in range(n):
        ax = fig.add_subplot(grid[j // 2, j % 2])
        ax.plot(t, tau[:, j], lw=1.0, label="measured")
        ax.plot(t, pred[:, j], lw=1.0, ls="--", label="predicted $Y_b\\hat\\beta$")
        ax.set_ylabel(f"$\\tau_{j + 1}$")
        if j == 0:
            ax.legend(fontsize=8)
    row = (n + 1) // 2
    ax = fig.add_subplot(grid[row, 0])
    ax.hist((tau - pred).ravel(), bins=40)
    ax.set_title("residuals $\\tau - Y_b\\hat\\beta$", fontsize=9)
    ax = fig.add_subplot(grid[row, 1])
    ax.bar(range(len(result.names)), np.nan_to_num(result.sigma_rel, nan=0.0, posinf=1e6))
    ax.set_yscale("log")
    ax.set_xticks(range(len(result.names)), result.names, rotation=90, fontsize=6)
    ax.set_title(f"relative standard deviation %$\\sigma$ ({result.method})", fontsize=9)
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


def plot_excitation(traj, path, samples: int = 500) -> None:
    """q, qd, qdd of an excitation trajectory over one period."""
    plt = _pyplot()
    t = np.linspace(0, traj.period, samples)
    values = traj.evaluate(t)
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for ax, v, label in zip(axes, values, ("q (rad)", "qd (rad/s)", "qdd (rad/s²)")):
        ax.plot(t, v, lw=1.0)
        ax.set_ylabel(label)
    axes[0].legend([f"q{i + 1}" for i in range(values[0].shape[1])], fontsize=7, ncol=4)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(f"Fourier excitation: {traj.harmonics} harmonics, period {traj.period:g} s")
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)

