"""DeNOC inverse dynamics of the planar 3-RRR against Lagrange multipliers on all seven bodies."""
import numpy as np
import pytest

import kinegen
from kinegen import planar
from kinegen.errors import ModelError, SingularError
from kinegen.kind import parse_robot
from kinegen.reference.planar import ThreeRRR

T = np.linspace(0.0, 3.0, 61)


@pytest.fixture(scope="module")
def robot():
    return kinegen.robot("planar3rrr")


@pytest.fixture(scope="module", params=["c", "numpy"])
def result(request, robot):
    return planar.inverse_dynamics(robot, T, backend=request.param)


def test_assumptions_reproduce_the_printed_initial_configuration(robot, result):
    """Geike-McPhee, as printed: theta4..6 = -0.865, -2.102, -0.976 rad; x7, y7 = 0.728, 0.233 m;
    theta7 = 3.916 rad (our base triangle, attachment angles and relative angles)."""
    assert np.allclose(result.passive[0, :, 0], [-0.865, -2.102, -0.976], atol=5e-4)
    assert np.allclose(result.pose[0], [0.728, 0.233, 3.916], atol=5e-4)
    assert np.allclose(result.theta[0], [np.pi / 3, 4 * np.pi / 3, 11 * np.pi / 6])


def test_torques_match_lagrange_multipliers_along_the_trajectory(robot, result):
    ref = ThreeRRR(robot.numbers)
    g = robot.numbers["gravity"]
    q = ref.initial(result.theta[0], np.array(robot.pose0))
    for i in range(len(T)):
        q = ref.solve_position(result.theta[i], q)
        assert np.abs(q.reshape(7, 3)[6] - result.pose[i]).max() < 1e-12
        qd, qdd = ref.state(q, result.theta_d[i], result.theta_dd[i])
        tau = ref.torques(q, qd, qdd, g)
        assert np.abs(result.tau[i] - tau).max() < 1e-8 * max(1.0, np.abs(tau).max())
        # the platform twist and twist rate, and the passive elbow rates, are the reference's too
        Q, Qd, Qdd = q.reshape(7, 3), qd.reshape(7, 3), qdd.reshape(7, 3)
        assert np.allclose(result.twist[i], [Qd[6, 2], *Qd[6, :2]], atol=1e-10)
        assert np.allclose(result.twist_rate[i], [Qdd[6, 2], *Qdd[6, :2]], atol=1e-9)
        assert np.allclose(result.passive_d[i, :, 0], Qd[3:6, 2] - Qd[0:3, 2], atol=1e-10)
        assert np.allclose(result.passive_dd[i, :, 1], Qdd[6, 2] - Qdd[3:6, 2], atol=1e-9)
        # power balance: sum tau thetad = d(T + V)/dt
        assert abs(tau @ result.theta_d[i] - ref.energy_rate(q, qd, qdd, g)) < 1e-9


def test_loop_closure_residual(result):
    assert result.closure.max() < 1e-12


def test_working_wrench_and_amplitudes(robot):
    ref = ThreeRRR(robot.numbers)
    wrench = np.array([0.5, 3.0, -2.0])
    res = planar.inverse_dynamics(robot, [0.0, 1.3], amplitude=[0.1, 0.1, 0.1], wrench=wrench)
    q = ref.initial(res.theta[0], np.array(robot.pose0))
    for i in range(2):
        q = ref.solve_position(res.theta[i], q)
        qd, qdd = ref.state(q, res.theta_d[i], res.theta_dd[i])
        assert np.allclose(res.tau[i], ref.torques(q, qd, qdd, robot.numbers["gravity"], wrench), atol=1e-9)


def test_times_in_any_order_follow_one_assembly_mode(robot, result):
    shuffled = planar.inverse_dynamics(robot, T[::-1])
    assert np.allclose(shuffled.tau[::-1], result.tau, atol=1e-10)
    one = planar.inverse_dynamics(robot, 1.5)
    assert one.tau.shape == (1, 3) and np.allclose(one.tau[0], result.tau[30], atol=1e-10)


def test_singular_configurations_raise_with_time_and_leg(robot):
    # huge amplitudes stretch a leg out (or reach a type II singularity) within the period
    with pytest.raises(SingularError, match=r"t = 1\.19 s: the loops cannot be closed .* K is singular"):
        planar.inverse_dynamics(robot, np.linspace(0, 3, 301), amplitude=[1.5, -1.5, 1.5])
    from kinegen.planar.solve import elbow_sines, why_stuck
    n = robot.numbers  # leg 1 folded back: elbow angle pi, the vertex on the proximal link
    theta = n["theta0"].copy()
    A, u = n["base"][0], np.array([np.cos(theta[0]), np.sin(theta[0])])
    vertex = A + (n["L1"] - n["L2"]) * u
    phi = 0.3
    pose = np.r_[vertex - n["r"] * np.array([np.cos(phi + n["attach"][0]), np.sin(phi + n["attach"][0])]), phi]
    assert abs(elbow_sines(robot, theta, pose)[0]) < 1e-12
    assert "leg 1 is stretched out or folded" in why_stuck(robot, theta, pose, "c")
    with pytest.raises(ValueError, match="t must be"):
        planar.inverse_dynamics(robot, [-1.0])


def test_bad_planar_files_name_the_field():
    with pytest.raises(ModelError) as info:
        parse_robot('kind = "planar-parallel"\nname = "x"\nbase = [[0, 0], [1, 0]]\n')
    assert info.value.field == "base"
    text = (kinegen.robot("planar3rrr").text).replace("length = 0.4,", "length = -0.4,")
    with pytest.raises(ModelError, match="must be positive"):
        parse_robot(text)


def test_cli_plot_ops_and_show(tmp_path, capsys):
    from kinegen.cli import main
    assert main(["plot", "planar3rrr", "--out", str(tmp_path / "fig4.png"), "--samples", "31",
                 "--csv", str(tmp_path / "fig4.csv")]) == 0
    assert (tmp_path / "fig4.png").stat().st_size > 10_000
    data = np.loadtxt(tmp_path / "fig4.csv", delimiter=",", skiprows=1)
    assert data.shape == (31, 10)
    assert main(["ops", "planar3rrr"]) == 0
    assert "planar3rrr_inverse_dynamics" in capsys.readouterr().out
    assert main(["show", "planar3rrr"]) == 0
    assert "7*pi/6" in capsys.readouterr().out
    assert main(["plot", "puma560", "--out", str(tmp_path / "x.png")]) == 2


def _leg_inertia(n, q, alpha, h=1e-4):
    """I(θ) of one open leg from the COM Jacobians by central differences (independent of DeNOC)."""
    def coms(q):
        a1, a2, phi = q[0], q[0] + q[1], q[0] + q[1] + q[2]
        u = lambda a: np.array([np.cos(a), np.sin(a)])
        elbow = n["L1"] * u(a1)
        vertex = elbow + n["L2"] * u(a2)
        return [n["L1"] / 2 * u(a1), elbow + n["L2"] / 2 * u(a2), vertex - n["r"] * u(phi + alpha)]
    cols = []
    for k in range(3):
        e = np.eye(3)[k] * h
        p2, p1, m1, m2 = coms(q + 2 * e), coms(q + e), coms(q - e), coms(q - 2 * e)
        cols.append([(-a + 8 * b - 8 * c + d) / (12 * h) for a, b, c, d in zip(p2, p1, m1, m2)])
    J = [np.array([cols[k][i] for k in range(3)]).T for i in range(3)]  # (2, 3) per body
    ang = [np.array([1.0, 0, 0]), np.array([1.0, 1, 0]), np.array([1.0, 1, 1])]
    mass = [n["m1"], n["m2"], n["mp"] / 3]
    inert = [n["I1"], n["I2"], n["Ip"] / 3]
    return sum(m * Jb.T @ Jb + I * np.outer(a, a) for m, I, Jb, a in zip(mass, inert, J, ang))


def test_leg_generalized_inertia_and_coriolis_matrices(robot, rng):
    from kinegen.planar.solve import load
    k = load(robot)
    n = robot.numbers
    for _ in range(5):
        q, qd = rng.uniform(-2, 2, 3), rng.uniform(-1, 1, 3)
        alpha = rng.choice(n["attach"])
        I, C = k.leg_dynamics(np.r_[q, qd, alpha])
        assert np.allclose(I, _leg_inertia(n, q, alpha), atol=1e-10) and np.allclose(I, I.T, atol=1e-15)
        h = 1e-5  # dI/dt = C + C^T (M constant in the plane, W M = 0)
        Idot = (k.leg_dynamics(np.r_[q + h * qd, qd, alpha])[0] - k.leg_dynamics(np.r_[q - h * qd, qd, alpha])[0]) / (2 * h)
        assert np.allclose(Idot, C + C.T, atol=1e-8)
        # C qd is Lagrange's Coriolis vector: dI/dt qd - 1/2 d(qd^T I qd)/dq
        grad = np.array([(qd @ k.leg_dynamics(np.r_[q + h * e, qd, alpha])[0] @ qd
                          - qd @ k.leg_dynamics(np.r_[q - h * e, qd, alpha])[0] @ qd) / (2 * h) for e in np.eye(3)])
        assert np.allclose(C @ qd, Idot @ qd - grad / 2, atol=1e-8)
