"""Pictures of planned motions (matplotlib, headless): joint q, q̇, q̈, jerk, the TCP path in 3D,
torques; and the three profiles side by side like the report's Fig. 3.3. Each function saves the
figure and returns it (its axes hold the plotted data)."""
from __future__ import annotations

import os

import numpy as np

from ..ik.common import kernels_for
from ..model.numeric import numeric_chain
from .planning import Profile
from .profiles import pieces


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


def _units(robot, degrees: bool) -> tuple[np.ndarray, str]:
    """Per-joint factor to the shown unit and the unit word: degrees for revolute joints when
    ``degrees``, else rad (prismatic joints stay in the robot's length unit)."""
    revolute = np.array([j.type == "R" for j in robot.joints])
    factor = np.where(revolute & degrees, 180 / np.pi, 1.0)
    word = "deg" if degrees else "rad"
    return factor, word if revolute.all() else f"{word} | {robot.length_unit}"


def impulses(motion: Profile) -> tuple[np.ndarray, np.ndarray]:
    """Times t_k (k,) and jumps Δq̈ (k, dof) where the profile's acceleration jumps: there the jerk
    is a Dirac impulse Δq̈ δ(t − t_k) (the constant-acceleration profile at t = 0, T/3, 2T/3, T;
    none for the smooth profiles)."""
    lams = sorted({0.0, 1.0} | {float(b) for _, _, b in pieces(motion.name)})
    t = np.array(lams) * motion.T
    eps = 1e-9 * motion.T
    jump = motion(t + eps)[2] - motion(t - eps)[2]
    scale = np.abs(motion(motion.times(201))[2]).max()
    keep = np.abs(jump).max(axis=1) > 1e-6 * max(scale, 1e-300)
    return t[keep], jump[keep]


def _no_inertia(k) -> bool:
    """True when the robot file gives no link masses (its rnea torques are all zero)."""
    return bool(np.all(numeric_chain(k.robot, k.params).masses == 0))


def plot_motion(robot, motion: Profile, path, n: int = 200, backend: str = "c", degrees: bool = False):
    """q, q̇, q̈, jerk per joint (degrees or rad), the TCP path in 3D with its start and end, and
    the rnea torques of one profile; the jerk's impulses (where q̈ jumps) are drawn as stems
    labelled with the jump. One legend for the figure."""
    plt = _pyplot()
    k = kernels_for(robot, backend)
    t = motion.times(n)
    q, qd, qdd, jerk = motion(t)
    tcp = k.fk(q)[:, :3, 3]
    factor, word = _units(k.robot, degrees)
    unit = k.robot.length_unit
    fig = plt.figure(figsize=(15, 9))
    titles = [f"q [{word}]", f"q̇ [{word}/s]", f"q̈ [{word}/s²]", f"jerk [{word}/s³]"]
    for i, (title, data) in enumerate(zip(titles, (q, qd, qdd, jerk))):
        ax = fig.add_subplot(2, 3, i + 1)
        for j in range(data.shape[1]):
            ax.plot(t, data[:, j] * factor[j], color=f"C{j}", label=f"joint {j + 1}")
        ax.set_title(title)
        ax.set_xlabel("t [s]")
        ax.grid(True)
    tk, jumps = impulses(motion)
    if len(tk):
        ax = fig.axes[3]
        for j in range(jumps.shape[1]):
            ax.stem(tk, jumps[:, j] * factor[j], linefmt=f"C{j}-", markerfmt=f"C{j}^", basefmt=" ")
        ax.set_title(f"jerk [{word}/s³] + impulses Δq̈·δ(t − t_k) (stems: Δq̈ [{word}/s²])", fontsize=10)
        for tt, row in zip(tk, jumps):
            big = int(np.argmax(np.abs(row * factor)))
            ax.annotate(f"{row[big] * factor[big]:+.3g}", (tt, row[big] * factor[big]), fontsize=7,
                        textcoords="offset points", xytext=(3, 3))
    ax = fig.add_subplot(2, 3, 5, projection="3d")
    ax.plot(tcp[:, 0], tcp[:, 1], tcp[:, 2], color="k", label="TCP path")
    ax.scatter(*tcp[0], color="g", s=40, label="start")
    ax.scatter(*tcp[-1], color="r", s=40, label="end")
    ax.set_xlabel(f"x [{unit}]")
    ax.set_ylabel(f"y [{unit}]")
    ax.set_zlabel(f"z [{unit}]")
    ax.set_title("TCP path")
    ax = fig.add_subplot(2, 3, 6)
    ax.set_title("rnea torques [N m]")
    ax.set_xlabel("t [s]")
    if _no_inertia(k):
        ax.text(0.5, 0.5, f"no inertial data in the robot file\n('{k.robot.name}' has no link masses):\n"
                "torques not computed", ha="center", va="center", transform=ax.transAxes)
        ax.set_yticks([])
        ax.set_xlim(t[0], t[-1])
    else:
        tau = k.rnea(q, qd, qdd)
        for j in range(tau.shape[1]):
            ax.plot(t, tau[:, j], color=f"C{j}")
        ax.grid(True)
    handles = fig.axes[0].get_lines() + [h for h in fig.axes[4].get_children() if h.get_label() in ("start", "end")]
    fig.legend(handles, [h.get_label() for h in handles], loc="lower center", ncol=len(handles), fontsize=9)
    fig.suptitle(f"{k.robot.name}: {motion.name}, T = {motion.T:.4g} s")
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    _save(fig, path)
    return fig


_STYLES = (("k", "-"), ("0.4", "--"), ("0.65", ":"))


def plot_comparison(robot, motions: list[Profile], path, n: int = 200, backend: str = "c", degrees: bool = False):
    """Several profiles over time (report Fig. 3.3): TCP x, y, z and speed, the largest |q̈_j| and
    |q̇_j| over all joints, and per joint the specific power q̇_j q̈_j of each profile (one panel
    per profile). One legend for the figure: profiles by line style, joints by colour."""
    plt = _pyplot()
    k = kernels_for(robot, backend)
    factor, word = _units(k.robot, degrees)
    unit = k.robot.length_unit
    dof = k.robot.dof
    cols = max(3, len(motions))
    fig, axes = plt.subplots(3, cols, figsize=(5 * cols, 11), squeeze=False)
    for m, (colour, style) in zip(motions, _STYLES * len(motions)):
        t = m.times(n)
        q, qd, qdd, _ = m(t)
        tcp = k.fk(q)[:, :3, 3]
        speed = np.linalg.norm(np.einsum("nij,nj->ni", k.jacobian(q)[:, :3], qd), axis=1)
        for i in range(3):
            axes[0, i].plot(t, tcp[:, i], color=colour, linestyle=style, label=m.name)
        axes[1, 0].plot(t, speed, color=colour, linestyle=style)
        axes[1, 1].plot(t, np.abs(qdd * factor).max(axis=1), color=colour, linestyle=style)
        axes[1, 2].plot(t, np.abs(qd * factor).max(axis=1), color=colour, linestyle=style)
    for ax, title in zip(axes[:2, :3].flat, [f"TCP x [{unit}]", f"TCP y [{unit}]", f"TCP z [{unit}]",
                                            f"TCP speed [{unit}/s]", f"max over joints 1–{dof} of |q̈_j| [{word}/s²]",
                                            f"max over joints 1–{dof} of |q̇_j| [{word}/s]"]):
        ax.set_title(title, fontsize=10)
    for ax, m in zip(axes[2], motions):
        t = m.times(n)
        _, qd, qdd, _ = m(t)
        for j in range(dof):
            ax.plot(t, qd[:, j] * qdd[:, j] * factor[j] ** 2, color=f"C{j}", label=f"joint {j + 1}")
        ax.set_title(f"specific power q̇_j q̈_j [{word}²/s³]: {m.name}", fontsize=10)
    for ax in axes.flat:
        if ax.has_data():
            ax.set_xlabel("t [s]")
            ax.grid(True)
        else:
            ax.set_visible(False)
    handles = axes[0, 0].get_lines() + axes[2, 0].get_lines()
    fig.legend(handles, [h.get_label() for h in handles], loc="lower center", ncol=len(handles), fontsize=9)
    fig.suptitle(f"{k.robot.name}: profiles compared")
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    _save(fig, path)
    return fig
