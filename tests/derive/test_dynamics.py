"""Serial dynamics kernels against the textbook Newton–Euler reference (plain NumPy)."""
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import kinegen
from kinegen.errors import SingularError
from kinegen.model import numeric_chain
from kinegen.pipeline import derive
from kinegen.reference import dynamics as rd

from helpers import relative_error

DATA = Path(__file__).resolve().parents[1] / "data"
WITH_INERTIA = ["puma560", "planar2r", str(DATA / "mixed_modified.toml"), str(DATA / "puma560_paul_schaffa.toml")]


@pytest.mark.parametrize("name", ["handbook6r", "puma560_report"])
def test_robots_without_inertial_data_have_zero_dynamics(name, rng):
    k = kinegen.load(name)
    q, qd, qdd = rng.uniform(-1, 1, (3, 6))
    assert not k.rnea(q, qd, qdd).any() and not k.mass_matrix(q).any()
    assert "forward_dynamics" not in k.quantities


@pytest.fixture(params=WITH_INERTIA, ids=lambda p: Path(p).stem)
def arm(request):
    return kinegen.robot(request.param)


def reference(chain, q, qd, qdd, gravity=None):
    return rd.rnea(chain, chain.masses, chain.inertias, q, qd, qdd, chain.gravity if gravity is None else gravity)


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_inverse_dynamics_terms_match_the_reference(arm, backend, rng):
    k = kinegen.load(arm, backend=backend)
    ch = numeric_chain(arm)
    zero = np.zeros(arm.dof)
    for q, qd, qdd in rng.uniform(-1.5, 1.5, (4, 3, arm.dof)):
        assert relative_error(k.rnea(q, qd, qdd), reference(ch, q, qd, qdd)) < 1e-10
        # the DeNOC (base-frame twists at the mass centres, Khan et al. Eq. 52) is the same torque
        assert relative_error(k.denoc(q, qd, qdd), reference(ch, q, qd, qdd)) < 1e-10
        assert relative_error(k.denoc(q, qd, qdd), k.rnea(q, qd, qdd)) < 1e-12
        assert relative_error(k.gravity(q), reference(ch, q, zero, zero)) < 1e-10
        assert relative_error(k.coriolis(q, qd), reference(ch, q, qd, zero, np.zeros(3))) < 1e-10
        M = k.mass_matrix(q)
        assert relative_error(M, rd.mass_matrix(ch, ch.masses, ch.inertias, q)) < 1e-10
        assert np.array_equal(M, M.T)  # symmetric by construction
        assert relative_error(k.kinetic_energy(q, qd)[0], rd.kinetic_energy(ch, ch.masses, ch.inertias, q, qd)) < 1e-10
        assert relative_error(k.rnea(q, qd, qdd), M @ qdd + k.coriolis(q, qd) + k.gravity(q)) < 1e-12
        assert relative_error(k.kinetic_energy(q, qd)[0], 0.5 * qd @ M @ qd) < 1e-12


def test_forward_dynamics_inverts_inverse_dynamics(arm, rng):
    k = kinegen.load(arm)
    q, qd, qdd = rng.uniform(-1.5, 1.5, (3, 8, arm.dof))
    tau = k.rnea(q, qd, qdd)
    assert relative_error(k.forward_dynamics(q, qd, tau), qdd) < 1e-9
    assert relative_error(kinegen.load(arm, backend="numpy").forward_dynamics(q, qd, tau), qdd) < 1e-9


def test_power_balance_along_random_trajectories(arm, rng):
    """dT/dt = qd^T (tau - g) for tau from rnea: the rate of kinetic energy is the power of the
    non-gravitational joint torques (the Coriolis terms do no work)."""
    k = kinegen.load(arm)
    for q0, qd0, qdd0 in rng.uniform(-1, 1, (3, 3, arm.dof)):
        traj = lambda t: (q0 + qd0 * t + qdd0 * t * t / 2, qd0 + qdd0 * t)
        energy = lambda t: k.kinetic_energy(*traj(t))[0]
        h = 1e-3
        rate = (energy(-2 * h) - 8 * energy(-h) + 8 * energy(h) - energy(2 * h)) / (12 * h)
        power = qd0 @ (k.rnea(q0, qd0, qdd0) - k.gravity(q0))
        assert abs(rate - power) < 1e-8 * max(1.0, abs(power))


def test_planar2r_closed_form_is_the_corrected_handbook_formula():
    """Handbook Eqs. (4.23)-(4.24) with the two misprints corrected: in (4.23) the centrifugal term is
    1/2 m2 l1 l2 S2 qd1^2 (printed S1), and in (4.24) the inertia term is m2 l1^2 (printed m2 l2^2).
    The printed forms fail the Lagrangian check below; the corrected ones pass."""
    tau = kinegen.closed_form("planar2r", "rnea")
    lagrange = _lagrange_planar2r()
    t1, t2 = _handbook(corrected=True)
    assert sp.simplify(tau[0] - t1) == 0 and sp.simplify(tau[1] - t2) == 0
    assert sp.simplify(lagrange[0] - t1) == 0 and sp.simplify(lagrange[1] - t2) == 0
    p1, p2 = _handbook(corrected=False)
    assert sp.simplify(p2 - lagrange[1]) != 0 and sp.simplify(p1 - lagrange[0]) != 0


def _handbook(corrected: bool):
    """Eqs. (4.23) and (4.24) without tip loads; ``corrected=False`` keeps the two misprints."""
    l1, l2, m1, m2, I1, I2 = sp.symbols("l1 l2 m1 m2 I1 I2", real=True)
    q1, q2, qd1, qd2, qdd1, qdd2 = sp.symbols("q1 q2 qd1 qd2 qdd1 qdd2", real=True)
    C2, S2 = sp.cos(q2), sp.sin(q2)
    centrifugal = S2 if corrected else sp.sin(q1)
    inner = l1 if corrected else l2
    t2 = (m2 * l1 * l2 * C2 / 2 + m2 * l2 ** 2 / 4 + I2) * qdd1 + (m2 * l2 ** 2 / 4 + I2) * qdd2 \
        + m2 * l1 * l2 * centrifugal * qd1 ** 2 / 2
    t1 = t2 + (m1 * l1 ** 2 / 4 + m2 * inner ** 2 + m2 * l1 * l2 * C2 / 2 + I1) * qdd1 \
        + m2 * l1 * l2 * C2 / 2 * qdd2 - m2 * l1 * l2 * S2 * qd1 ** 2 / 2 - m2 * l1 * l2 * S2 * qd2 ** 2 / 2 \
        - m2 * l1 * l2 * S2 * qd1 * qd2
    return t1, t2


def _lagrange_planar2r():
    """Euler–Lagrange equations of the two-link arm written from scratch (no kinegen code)."""
    t = sp.Symbol("t")
    l1, l2, m1, m2, I1, I2 = sp.symbols("l1 l2 m1 m2 I1 I2", real=True)
    th1, th2 = sp.Function("th1")(t), sp.Function("th2")(t)
    x1, y1 = l1 / 2 * sp.cos(th1), l1 / 2 * sp.sin(th1)
    x2 = l1 * sp.cos(th1) + l2 / 2 * sp.cos(th1 + th2)
    y2 = l1 * sp.sin(th1) + l2 / 2 * sp.sin(th1 + th2)
    T = (m1 * (x1.diff(t) ** 2 + y1.diff(t) ** 2) + m2 * (x2.diff(t) ** 2 + y2.diff(t) ** 2)
         + I1 * th1.diff(t) ** 2 + I2 * (th1.diff(t) + th2.diff(t)) ** 2) / 2
    eqs = [sp.diff(T.diff(th.diff(t)), t) - T.diff(th) for th in (th1, th2)]
    q1, q2, qd1, qd2, qdd1, qdd2 = sp.symbols("q1 q2 qd1 qd2 qdd1 qdd2", real=True)
    subs = {th1.diff(t, 2): qdd1, th2.diff(t, 2): qdd2, th1.diff(t): qd1, th2.diff(t): qd2}
    return [sp.expand(e.subs(subs).subs({th1: q1, th2: q2})) for e in eqs]


def test_lagrangian_check_of_a_spatial_three_link_arm():
    """M from Euler–Lagrange (kinetic energy of the dense FK) equals the CRBA kernel symbolically."""
    from kinegen.kind import parse_robot
    arm = parse_robot("""
        name = "spatial3"
        [parameters]
        a2 = 0.4
        [[joints]]
        type = "R"
        alpha = "pi/2"
        a = 0
        d = 0.3
        mass = 2
        com = [0, -0.1, 0]
        inertia = [0.02, 0.01, 0.02, 0, 0, 0]
        [[joints]]
        type = "R"
        alpha = 0
        a = "a2"
        d = 0
        mass = 1.5
        com = [-0.2, 0, 0]
        inertia = [0.001, 0.02, 0.02, 0, 0, 0]
        [[joints]]
        type = "P"
        alpha = 0
        a = 0
        theta = 0
        mass = 0.5
        com = [0, 0, -0.05]
        inertia = [0.002, 0.002, 0.001, 0, 0, 0]
    """)
    (M,) = derive(arm, "mass_matrix").inlined()
    (g,) = derive(arm, "gravity").inlined()
    q = arm.q
    from kinegen.derive.transforms import joint_matrix
    T = sp.eye(4)
    qd = sp.symbols("qd1:4", real=True)
    energy, potential = 0, 0
    for k, j in enumerate(arm.joints, start=1):
        T = T * joint_matrix(arm, k)
        c = T[:3, :3] * sp.Matrix(j.inertia.com) + T[:3, 3]
        J_v = c.jacobian(q)
        R = T[:3, :3]
        Rdot = sum((R.diff(qi) * qdi for qi, qdi in zip(q, qd)), sp.zeros(3, 3))
        W = Rdot * R.T
        w = sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])
        v = J_v * sp.Matrix(qd)
        energy += (j.inertia.mass * v.dot(v) + w.dot(R * j.inertia.matrix() * R.T * w)) / 2
        potential += -j.inertia.mass * sp.Matrix(arm.gravity).dot(c)
    hess = sp.hessian(energy, qd)
    values = {p.symbol: p.value for p in arm.parameters}
    diff = (hess - M).xreplace(values)
    assert all(sp.simplify(sp.trigsimp(e)) == 0 for e in diff)
    # Coriolis and centrifugal torques from the Christoffel symbols of the Lagrangian M
    ml = hess.xreplace(values).applyfunc(sp.simplify)
    c_lagrange = [sum(((ml[i, j].diff(q[k]) - ml[j, k].diff(q[i]) / 2) * qd[j] * qd[k]
                       for j in range(3) for k in range(3)), sp.Integer(0)) for i in range(3)]
    (c_kernel,) = derive(arm, "coriolis").inlined()
    subs_qd = {sp.Symbol(f"qd{i + 1}", real=True): qd[i] for i in range(3)}
    assert all(sp.simplify(sp.expand(c_lagrange[i] - c_kernel[i].xreplace(subs_qd).xreplace(values))) == 0
               for i in range(3))
    grav = sp.Matrix([potential.diff(qi) for qi in q]) - g
    assert all(sp.simplify(e.xreplace({p.symbol: p.value for p in arm.parameters})) == 0 for e in grav)


def test_massless_links_give_a_singular_error_naming_the_joint():
    with pytest.raises(SingularError, match="joint 1"):
        derive(kinegen.robot("puma560_report"), "forward_dynamics")
    k = kinegen.load("puma560_report")
    assert "forward_dynamics" not in k.quantities and "rnea" in k.quantities
    assert "forward_dynamics: not generated" in k.bundle.c_source




def quintic(q0, qf, T):
    """Rest-to-rest fifth-order polynomial: position, velocity, acceleration at time t."""
    d = qf - q0

    def at(t):
        s = t / T
        return (q0 + d * (10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5),
                d * (30 * s ** 2 - 60 * s ** 3 + 30 * s ** 4) / T,
                d * (60 * s - 180 * s ** 2 + 120 * s ** 3) / T ** 2)
    return at


@pytest.mark.parametrize("name", ["puma560", str(DATA / "mixed_modified.toml")])
def test_simulation_round_trip_of_a_quintic(name):
    """Torques from rnea along a quintic fed to kinegen.simulate give the trajectory back."""
    robot = kinegen.robot(name)
    k = kinegen.load(robot)
    q0, qf, T = np.zeros(robot.dof), np.linspace(0.3, -0.4, robot.dof), 1.5
    path = quintic(q0, qf, T)
    tau = lambda t, q, qd: k.rnea(*path(t))
    sim = kinegen.simulate(robot, tau, q0, np.zeros(robot.dof), (0.0, T), t_eval=np.linspace(0, T, 31))
    assert sim.success
    want = np.array([path(t)[0] for t in sim.t])
    err = np.abs(sim.q - want).max()
    assert err < 1e-7, err
    assert np.abs(sim.qd[-1]).max() < 1e-6


def test_simulation_rejects_massless_robots_and_bad_states():
    with pytest.raises(SingularError):
        kinegen.simulate("puma560_report", np.zeros(6), np.zeros(6), np.zeros(6), (0, 1))
    with pytest.raises(ValueError, match="shape"):
        kinegen.simulate("puma560", np.zeros(6), np.zeros(5), np.zeros(6), (0, 1))


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_drive_terms_match_the_reference(backend, rng):
    robot = kinegen.robot("puma560")
    k = kinegen.load(robot, backend=backend)
    ch = numeric_chain(robot)
    for q, qd, qdd in rng.uniform(-1, 1, (5, 3, 6)):
        qd[rng.integers(6)] = 0.0  # at rest: no Coulomb torque
        want = rd.drive_torques(ch, qd, qdd)
        assert relative_error(k.drive_torques(qd, qdd), want) < 1e-12
        assert relative_error(k.actuator_torques(q, qd, qdd), k.rnea(q, qd, qdd) + want) < 1e-12
    assert "drive_torques" not in kinegen.load("planar2r").quantities  # no drive data, no drive kernels


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_nan_in_nan_out_for_dynamics(backend):
    k = kinegen.load("puma560", backend=backend)
    q, qd, qdd = np.zeros((3, 3, 6))
    qd[1, 2] = np.nan
    for name in ("rnea", "actuator_torques", "forward_dynamics"):
        out = getattr(k, name)(q, qd, qdd)
        assert np.isnan(out[1]).any() and np.isfinite(out[[0, 2]]).all(), name


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_action_matrices_energies_and_equivalent_inertia(arm, backend, rng):
    k = kinegen.load(arm, backend=backend)
    ch = numeric_chain(arm)
    for q, qd, qdd in rng.uniform(-1.5, 1.5, (3, 3, arm.dof)):
        assert relative_error(k.rnea_action(q, qd, qdd), k.rnea(q, qd, qdd)) < 1e-12  # two derivations agree
        assert relative_error(k.link_kinetic_energy(q, qd),
                              rd.link_kinetic_energies(ch, ch.masses, ch.inertias, q, qd)) < 1e-10
        assert relative_error(k.equivalent_inertia(q), rd.equivalent_inertia(ch, ch.masses, ch.inertias, q)) < 1e-10


def test_action_matrix_torques_equal_newton_euler_symbolically():
    a = kinegen.closed_form("planar2r", "rnea_action")
    b = kinegen.closed_form("planar2r", "rnea")
    assert all(sp.simplify(x - y) == 0 for x, y in zip(a, b))


def test_tool_wrench_adds_jacobian_transpose_times_wrench(arm, rng):
    k = kinegen.load(arm)
    for q, qd, qdd in rng.uniform(-1, 1, (3, 3, arm.dof)):
        f = rng.normal(size=6)
        assert relative_error(k.rnea_tool(q, qd, qdd, f), k.rnea(q, qd, qdd) + k.jacobian(q).T @ f) < 1e-12


def test_planar2r_tip_loads_are_the_handbook_terms():
    """The tip force/torque terms of Eqs. (4.23)-(4.24): T23 + l2 C12 F23y - l2 S12 F23x on joint 2 and
    T23 + (l1 C1 + l2 C12) F23y - (l1 S1 + l2 S12) F23x on joint 1 (F23, T23: what link 2 exerts on
    the environment)."""
    l1, l2 = sp.symbols("l1 l2", real=True)
    q1, q2 = sp.symbols("q1 q2", real=True)
    fx, fy, _, _, _, mz = sp.symbols("f1:7", real=True)
    tau = kinegen.closed_form("planar2r", "rnea_tool")
    rigid = kinegen.closed_form("planar2r", "rnea")
    c1, s1, c12, s12 = sp.cos(q1), sp.sin(q1), sp.cos(q1 + q2), sp.sin(q1 + q2)
    assert sp.simplify(tau[1] - rigid[1] - (mz + l2 * c12 * fy - l2 * s12 * fx)) == 0
    assert sp.simplify(tau[0] - rigid[0] - (mz + (l1 * c1 + l2 * c12) * fy - (l1 * s1 + l2 * s12) * fx)) == 0


def test_grouped_parameters_leave_every_torque_unchanged():
    """Moving each revolute link's axisymmetric inertia onto its parent is exact (base parameters)."""
    from kinegen.derive import dynamics as dy
    from kinegen.model.types import joint_symbols
    r = kinegen.robot("planar2r")
    qd, qdd = joint_symbols("qd", 2), joint_symbols("qdd", 2)
    plain = kernel_inline(dy, r, qd, qdd, "origin")
    grouped = kernel_inline(dy, r, qd, qdd, "grouped")
    assert all(sp.simplify(a - b) == 0 for a, b in zip(plain, grouped))
    links = dy.group_parameters(r, dy.link_inertias(r, None))
    assert all(m == 0 for _, jtype, m, _, _ in links)  # all-revolute: every mass moves to the base


def kernel_inline(dy, robot, qd, qdd, form):
    from kinegen.ir import Builder
    b = Builder()
    tau = dy.rnea_torques(b, robot, None, qd, qdd, form=form)
    values = {}
    for lhs, rhs in b.assignments:
        values[lhs] = rhs.xreplace(values)
    return [sp.expand(t.xreplace(values)) for t in tau]


def test_puma560_rnea_below_the_published_customized_counts():
    # ARM's symbolically simplified PUMA RNE: 224 Mu / 174 Ad (Corke's manual); kinegen with the
    # Armstrong parameters baked in and the inertial parameters regrouped must do better
    c = kinegen.count("puma560", "rnea", numeric=True)
    assert c.mul < 224 and c.add < 174 and c.div == 0


def test_simulate_accepts_tau_of_t_feedback_laws_and_constants():
    robot = kinegen.robot("planar2r")
    k = kinegen.load(robot)
    q0, qd0 = np.array([0.1, -0.2]), np.zeros(2)
    path = quintic(q0, np.array([0.5, 0.3]), 1.0)
    of_t = kinegen.simulate(robot, lambda t: k.rnea(*path(t)), q0, qd0, (0, 1.0), t_eval=[1.0])
    assert np.abs(of_t.q[-1] - [0.5, 0.3]).max() < 1e-7
    held = kinegen.simulate(robot, np.zeros(2), q0, qd0, (0, 0.5))  # horizontal arm, no torque: stays
    assert np.abs(held.q[-1] - q0).max() < 1e-12
    with pytest.raises(ValueError, match="constant torques"):
        kinegen.simulate(robot, np.zeros(3), q0, qd0, (0, 1))
