"""Point-to-point between tool poses, straight TCP lines, dynamics along motions, plots, CLI."""
import numpy as np
import pytest

import kinegen
from kinegen import trajectory as tr
from kinegen.cli import main
from kinegen.errors import SingularError, UnreachableError
from kinegen.ik import pose_to_matrix

Q_IN = np.radians([-35, -85, 0, 0, 0, 0])
TCP_FINAL = pose_to_matrix([-0.15, 0.4, 0.1], np.radians([0, 90, 0]))  # the report's example (Section 3.4)


@pytest.mark.parametrize("name", tr.PROFILES)
def test_report_example_ends_on_the_pose_by_the_cheapest_branch(name):
    k = kinegen.load("puma560_report")
    plan = tr.point_to_point(k, Q_IN, TCP_FINAL, name, vmax=np.radians(90), amax=np.radians(180))
    q, qd, _, _ = plan.profile(np.array([0.0, plan.profile.T]))
    assert np.allclose(q[0], Q_IN) and np.abs(k.fk(q[1]) - TCP_FINAL).max() < 1e-10
    assert plan.costs[plan.branch] == np.min(plan.costs)
    tv, ta = tr.min_duration(name, plan.profile.qf - Q_IN, np.radians(90), np.radians(180))
    assert plan.profile.T == pytest.approx(np.max(np.maximum(tv, ta)))


def test_other_criteria_plug_in():
    k = kinegen.load("puma560_report")
    wrist_last = lambda q_in, c: np.abs(c - q_in)[..., 3:].sum(axis=-1) * 100 + np.abs(c - q_in).sum(axis=-1)
    plan = tr.point_to_point(k, Q_IN, TCP_FINAL, "gutman", criterion=wrist_last)
    assert plan.costs[plan.branch] == np.min(plan.costs)


def test_unreachable_and_bad_targets():
    T = TCP_FINAL.copy()
    T[:3, 3] = [5.0, 0.0, 0.0]
    with pytest.raises(UnreachableError, match="out of reach"):
        tr.point_to_point("puma560_report", Q_IN, T)
    with pytest.raises(ValueError, match="NaN"):
        tr.point_to_point("puma560_report", Q_IN, np.full((4, 4), np.nan))


def test_task_line_test_matches_task():
    k = kinegen.load("puma560_report")
    q0 = np.radians([10, -60, 20, 10, 40, 5])
    T0 = k.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += [0.1, -0.05, 0.08]
    m = tr.task_line(k, T0, T1, 2.0, q_start=q0, n=120)
    assert m.error_position < 1e-9 and m.error_orientation < 1e-9 and m.error_velocity < 1e-9
    assert np.abs(m.q[0] - q0).max() < 1e-9 and m.t[-1] == 2.0


def test_task_line_through_a_singularity_is_a_clear_error():
    k = kinegen.load("puma560_report")
    T0 = k.fk(np.radians([10, -60, 20, 10, 40, 5]))
    T1 = T0.copy()
    T1[:3, 3] = [0.0, 0.0, 1.2]  # through the shoulder's dead zone to the top
    with pytest.raises(SingularError, match="crosses a singularity"):
        tr.task_line(k, T0, T1, 2.0, n=50)


def test_dynamics_along_profiles_and_replay():
    errors = {}
    for name in tr.PROFILES:
        m = tr.synchronized(name, np.zeros(6), np.linspace(0.2, 1.2, 6), 1.0, 2.0)
        loads = tr.loads("puma560", m, n=50)
        k = kinegen.load("puma560")
        q, qd, qdd, _ = m(loads.t)
        assert loads.tau.shape == (50, 6)
        start = k.gravity(np.zeros(6)) + (k.mass_matrix(np.zeros(6)) @ qdd[0])  # at rest: no Coriolis
        assert np.allclose(loads.tau[0], start, atol=1e-10)
        assert np.allclose(loads.equivalent_inertia, k.equivalent_inertia(q))
        assert loads.kinetic_energy[0] == 0 and np.all(loads.kinetic_energy >= 0)
        errors[name] = tr.replay("puma560", m, n=50)
        tight = tr.replay("puma560", m, n=50, rtol=1e-10, atol=1e-12)
        # the open-loop replay follows the plan to the integrator's tolerance: 100x tighter, >= 30x closer
        assert errors[name].error < 1e-4 and tight.error < 1e-7 and tight.error < errors[name].error / 30, name
    # the piecewise profile's jumps in acceleration cost the integrator the most work
    assert errors["const-accel"].evaluations > max(errors["peisekah"].evaluations, errors["gutman"].evaluations)


def test_plan_cli_writes_csv_and_plots(tmp_path, capsys):
    png, cmp, csv = tmp_path / "plan.png", tmp_path / "cmp.png", tmp_path / "plan.csv"
    rc = main(["plan", "puma560_report", "--from", "-35", "-85", "0", "0", "0", "0", "--to", "-0.15", "0.4", "0.1",
               "0", "90", "0", "--profile", "gutman", "--samples", "80", "--plot", str(png), "--compare", str(cmp),
               "--csv", str(csv)])
    out = capsys.readouterr()
    assert rc == 0 and "T_e" in out.out and "[plan]" in out.err
    data = np.genfromtxt(csv, delimiter=",", names=True)
    assert len(data) == 80 and data["t"][-1] > 0 and abs(data["x"][-1] + 0.15) < 1e-9
    import matplotlib.image
    for path in (png, cmp):
        img = matplotlib.image.imread(path)
        assert img.shape[0] >= 600 and img.shape[1] >= 1000
        assert img[..., :3].std() > 0.05  # not blank
    rc = main(["plan", "puma560_report", "--from", "0", "0", "--to", "0", "0", "0", "0", "0", "0"])
    assert rc == 2 and "--from" in capsys.readouterr().err


def test_plot_functions_hold_the_curves(tmp_path):
    m = tr.synchronized("peisekah", np.zeros(6), np.linspace(0.2, 1.2, 6), 1.0, 2.0)
    fig = tr.plots.plot_motion("puma560", m, tmp_path / "m.png", n=40)
    q = m(m.times(40))[0]
    assert np.allclose(fig.axes[0].lines[2].get_ydata(), q[:, 2])
    assert len(fig.axes) == 6 and all(ax.has_data() for ax in fig.axes)


def test_between_two_tool_poses_both_ends_are_solved():
    k = kinegen.load("puma560_report")
    start = k.fk(Q_IN)
    plan = tr.point_to_point(k, start, TCP_FINAL, "const-accel")
    q, _, _, _ = plan.profile(np.array([0.0, plan.profile.T]))
    assert np.abs(k.fk(q[0]) - start).max() < 1e-10 and np.abs(k.fk(q[1]) - TCP_FINAL).max() < 1e-10
    from_joints = tr.point_to_point(k, Q_IN, TCP_FINAL, "const-accel")
    assert np.abs(q[1] - q[0]).sum() <= np.abs(from_joints.profile.qf - Q_IN).sum() + 1e-12
