"""Khan et al. 2003, Fig. 4: the angle and the driving torque of each actuator over one period."""
from __future__ import annotations

import os

from ..trajectory.plots import _pyplot, _save
from .model import PlanarParallel
from .solve import InverseDynamics


def fig4_caption(p: PlanarParallel, amplitude=None) -> str:
    """What Fig. 4 of the paper does not give legibly and this picture assumes: the base (inferred
    from the Geike–McPhee initial configuration) and the drivers' amplitudes."""
    c = p.amplitude if amplitude is None else amplitude
    base = ", ".join(f"({x:.4g}, {y:.4g})" for x, y in p.numbers["base"])
    given = "given on the command line" if amplitude is not None else "the robot file's defaults: illegible in the paper"
    return (f"Assumed inputs — base pivots {base} {p.length_unit} (side inferred from the printed initial "
            f"configuration); driver amplitudes c = ({', '.join(f'{v:.4g}' for v in c)}) rad ({given}); "
            f"θ_k = θ_k0 + c_k (2πt/T − sin 2πt/T), T = {p.period:g} s.")


def plot_fig4(result: InverseDynamics, path: str | os.PathLike, title: str = "", caption: str = ""):
    """Three rows (actuators 1, 2, 3): θ_k(t) on the left, τ_k(t) on the right; ``caption`` (the
    assumed inputs, :func:`fig4_caption`) under the plots. Saves and returns the figure."""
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
    if caption:
        import textwrap
        fig.text(0.5, 0.01, textwrap.fill(caption, 120), ha="center", va="bottom", fontsize=7.5)
    fig.tight_layout(rect=(0, 0.07 if caption else 0, 1, 1))
    _save(fig, path)
    return fig
