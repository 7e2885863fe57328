"""Pictures of planned motions (matplotlib, headless): joint q, q̇, q̈, jerk, the TCP path in 3D,
torques; and the three profiles side by side like the report's Fig. 3.3. Each function saves the
figure and returns it (its axes hold the plotted data)."""
from __future__ import annotations

import os

import numpy as np

from ..ik.common import kernels_for
from .planning import Profile


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise ImportError("plots need matplotlib: pip install matplotlib (or kinegen[plot])") from None
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path: str | os.PathLike) -> None:
    """Write to a temporary name and rename: a plot is never left half-written."""
    from pathlib import Path
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp{path.suffix}")
    fig.savefig(tmp, dpi=100)
    os.replace(tmp, path)


def plot_motion(robot, motion: Profile, path, n: int = 200, backend: str = "c"):
    """q, q̇, q̈, jerk per joint, the TCP path in 3D and the rnea torques of one profile."""
    plt = _pyplot()
    k = kernels_for(robot, backend)
    t = motion.times(n)
    q, qd, qdd, jerk = motion(t)
    tcp = k.fk(q)[:, :3, 3]
    tau = k.rnea(q, qd, qdd)
    fig = plt.figure(figsize=(15, 8))
    titles = ["q [rad]", "q̇ [rad/s]", "q̈ [rad/s²]", "jerk [rad/s³]"]
    for i, (title, data) in enumerate(zip(titles, (q, qd, qdd, jerk))):
        ax = fig.add_subplot(2, 3, i + 1)
        for j in range(data.shape[1]):
            ax.plot(t, data[:, j], label=f"q{j + 1}")
        ax.set_title(title)
        ax.set_xlabel("t [s]")
        ax.grid(True)
    fig.axes[0].legend(fontsize=7)
    ax = fig.add_subplot(2, 3, 5, projection="3d")
    ax.plot(tcp[:, 0], tcp[:, 1], tcp[:, 2])
    ax.scatter(*tcp[[0, -1]].T, c=["g", "r"])
    ax.set_title("TCP path")
    ax = fig.add_subplot(2, 3, 6)
    for j in range(tau.shape[1]):
        ax.plot(t, tau[:, j], label=f"τ{j + 1}")
    ax.set_title("rnea torques [N m]")
    ax.set_xlabel("t [s]")
    ax.grid(True)
    fig.suptitle(f"{k.robot.name}: {motion.name}, T = {motion.T:.4g} s")
    fig.tight_layout()
    _save(fig, path)
    return fig


def plot_comparison(robot, motions: list[Profile], path, n: int = 200, backend: str = "c"):
    """TCP x, y, z, speed and joint accelerations of several profiles over time (Fig. 3.3)."""
    plt = _pyplot()
    k = kernels_for(robot, backend)
    fig, axes = plt.subplots(2, 3, figsize=(15, 8))
    for m in motions:
        t = m.times(n)
        q, qd, qdd, _ = m(t)
        tcp = k.fk(q)[:, :3, 3]
        speed = np.linalg.norm(np.einsum("nij,nj->ni", k.jacobian(q)[:, :3], qd), axis=1)
        for i in range(3):
            axes[0, i].plot(t, tcp[:, i], label=m.name)
        axes[1, 0].plot(t, speed, label=m.name)
        axes[1, 1].plot(t, np.abs(qdd).max(axis=1), label=m.name)
        axes[1, 2].plot(t, np.linalg.norm(qd * qdd, axis=1), label=m.name)
    for ax, title in zip(axes.flat, ["TCP x [m]", "TCP y [m]", "TCP z [m]", "TCP speed [m/s]",
                                     "max |q̈| [rad/s²]", "|q̇ q̈| (specific power)"]):
        ax.set_title(title)
        ax.set_xlabel("t [s]")
        ax.grid(True)
        ax.legend(fontsize=8)
    fig.suptitle(f"{k.robot.name}: profiles compared")
    fig.tight_layout()
    _save(fig, path)
    return fig
