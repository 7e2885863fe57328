"""`kinegen plan --plot/--compare` pictures a reader can use (issue #20): units on every axis, one
legend per figure, degrees when asked, the constant-acceleration jerk impulses drawn as stems, a
torque panel that says when the robot file has no inertial data, specific power per joint."""
import numpy as np
import pytest

pytest.importorskip("matplotlib")

from matplotlib.container import StemContainer  # noqa: E402

import kinegen  # noqa: E402
from kinegen import trajectory as tr  # noqa: E402
from kinegen.trajectory.plots import impulses  # noqa: E402

Q0, QF = np.zeros(6), np.radians([-30, 60, 20, -45, 90, 10])


def test_constant_acceleration_jumps_are_the_impulses_of_the_jerk():
    m = tr.synchronized("const-accel", Q0, QF, 1.0, 2.0)
    t, jumps = impulses(m)
    assert np.allclose(t, np.array([0, 1, 2, 3]) * m.T / 3)
    a = m(m.T / 6)[2]  # the constant acceleration of the first third
    assert np.allclose(jumps, [a, -a, -a, a], rtol=1e-6, atol=1e-9)
    for name in ("peisekah", "gutman"):  # smooth: q̈ is continuous, from rest to rest
        assert impulses(tr.synchronized(name, Q0, QF, 1.0, 2.0))[0].size == 0


def test_motion_plot_units_legend_impulses_and_missing_inertia(tmp_path):
    m = tr.synchronized("const-accel", Q0, QF, 1.0, 2.0)
    report = kinegen.load("puma560_report", kernels=["fk"])  # no torques to compute: no inertial data
    fig = tr.plots.plot_motion(report, m, tmp_path / "m.png", n=60, degrees=True)
    q_ax, _, _, jerk_ax, path_ax, tau_ax = fig.axes
    assert q_ax.get_title() == "q [deg]" and "deg/s³" in jerk_ax.get_title()
    assert np.allclose(q_ax.lines[1].get_ydata(), np.degrees(m(m.times(60))[0][:, 1]))
    stems = [c for c in jerk_ax.containers if isinstance(c, StemContainer)]
    assert len(stems) == 6 and np.allclose(stems[1].markerline.get_ydata(), np.degrees(impulses(m)[1][:, 1]))
    assert (path_ax.get_xlabel(), path_ax.get_ylabel(), path_ax.get_zlabel()) == ("x [m]", "y [m]", "z [m]")
    assert "no inertial data" in " ".join(t.get_text() for t in tau_ax.texts) and not tau_ax.lines
    assert len(fig.legends) == 1 and not any(ax.get_legend() for ax in fig.axes)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == [f"joint {j}" for j in range(1, 7)] + ["start", "end"]
    # a robot with inertial data gets its torques
    fig = tr.plots.plot_motion(kinegen.load("puma560", kernels=["fk", "rnea"]), m, tmp_path / "p.png", n=60)
    assert len(fig.axes[5].lines) == 6 and not fig.axes[5].texts and fig.axes[0].get_title() == "q [rad]"


def test_comparison_names_the_joints_and_gives_specific_power_per_joint(tmp_path):
    motions = [tr.synchronized(name, Q0, QF, 1.0, 2.0) for name in tr.PROFILES]
    k = kinegen.load("puma560_report", kernels=["fk", "jacobian"])
    fig = tr.plots.plot_comparison(k, motions, tmp_path / "c.png", n=50, degrees=True)
    titles = [ax.get_title() for ax in fig.axes if ax.get_visible()]
    assert "max over joints 1–6 of |q̈_j| [deg/s²]" in titles
    power = [ax for ax in fig.axes if ax.get_title().startswith("specific power")]
    assert len(power) == 3 and "[deg²/s³]" in power[0].get_title()
    _, qd, qdd, _ = motions[1](motions[1].times(50))
    assert len(power[1].lines) == 6
    assert np.allclose(power[1].lines[3].get_ydata(), np.degrees(1) ** 2 * qd[:, 3] * qdd[:, 3])
    assert len(fig.legends) == 1 and not any(ax.get_legend() for ax in fig.axes)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels[:3] == list(tr.PROFILES) and labels[3:] == [f"joint {j}" for j in range(1, 7)]


def test_fig4_caption_names_the_assumed_inputs(tmp_path):
    from kinegen import planar
    from kinegen.planar.plots import fig4_caption, plot_fig4
    robot = kinegen.robot("planar3rrr")
    res = planar.inverse_dynamics(robot, np.linspace(0, robot.period, 7))
    fig = plot_fig4(res, tmp_path / "fig4.png", caption=fig4_caption(robot, [0.1, 0.2, 0.3]))
    text = " ".join(t.get_text() for t in fig.texts).replace("\n", " ")
    assert "Assumed inputs" in text and "(0, 0), (1, 0), (0.5, 0.866) m" in text
    assert "c = (0.1, 0.2, 0.3) rad (given on the command line)" in text
    assert "illegible in the paper" in fig4_caption(robot)
