"""Khan et al. 2003, Fig. 4: the angle and the driving torque of each actuator over one period."""
from __future__ import annotations

import os

from ..trajectory.plots import _pyplot, _save
from .solve import InverseDynamics


def plot_fig4(result: InverseDynamics, path: str | os.PathLike, title: str = ""):
    """Three rows (actuators 1, 2, 3): θ_k(t) on the left, τ_k(t) on the right. Saves and returns the figure."""
    plt = _pyplot()
    fig, axes = plt.subplots(3, 2, figsize=(9, 8), sharex=True)
    for k in range(3):
        axes[k, 0].plot(result.t, result.theta[:, k], color="C0")
        axes[k, 0].set_ylabel(f"θ{k + 1} (rad)")
        axes[k, 1].plot(result.t, result.tau[:, k], color="C3")
        axes[k, 1].set_ylabel(f"τ{k + 1} (N·m)")
        for ax in axes[k]:
            ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(title or "Desired trajectory and required driving torques (Khan et al. 2003, Fig. 4)")
    fig.tight_layout()
    _save(fig, path)
    return fig
