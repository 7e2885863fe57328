"""Constrained serial robots (kinegen.constrained_forward_dynamics / _inverse_dynamics, kinegen.impact),
and the 3-RRR cut open into three serial chains and reclosed by constraints (the DeNOC torques)."""
import numpy as np
import pytest
import scipy.linalg

import kinegen
from kinegen.errors import ModelError
from kinegen.kind import parse_robot
from kinegen.solvers.constrained import kkt_inverse_dynamics

ARM = ["fk", "jacobian", "jacobian_bias", "mass_matrix", "rnea"]
PLANE = {"type": "plane", "normal": [0, 1, 2], "point": [0, 0, 0.4]}
POINT = {"type": "point", "point": [0.3, 0.2, 0.5]}


@pytest.fixture(scope="module")
def puma():
    return kinegen.load("puma560", backend="numpy", kernels=ARM)


@pytest.mark.parametrize("constraints", [[PLANE], [POINT], [PLANE, {"type": "plane", "normal": [1, 0, 0]}]])
def test_constraint_accelerations_vanish_and_inverse_dynamics_round_trips(puma, constraints):
    rng = np.random.default_rng(3)
    q, qd, tau = rng.uniform(-1, 1, (3, 10, 6))
    qdd, lam = kinegen.constrained_forward_dynamics(puma, q, qd, tau, constraints)
    rows = [np.asarray(c["normal"], float)[None] / np.linalg.norm(c["normal"]) if c["type"] == "plane" else np.eye(3)
            for c in constraints]
    N = np.vstack(rows)
    acc = np.einsum("nij,nj->ni", puma.jacobian(q)[:, :3], qdd) + puma.jacobian_bias(q, qd)[:, :3]
    assert np.abs(acc @ N.T).max() < 1e-10  # the constrained directions of the tool acceleration
    M, h = puma.mass_matrix(q), puma.rnea(q, qd, np.zeros_like(q))
    A = np.einsum("kj,njd->nkd", N, puma.jacobian(q)[:, :3])
    residual = np.einsum("nij,nj->ni", M, qdd) + h - tau - np.einsum("nkd,nk->nd", A, lam)
    assert np.abs(residual).max() < 1e-10
    tau2, lam2 = kinegen.constrained_inverse_dynamics(puma, q, qd, qdd, constraints)
    assert np.abs(np.einsum("nij,nj->ni", M, qdd) + h - tau2 - np.einsum("nkd,nk->nd", A, lam2)).max() < 1e-10
    q1, l1 = kinegen.constrained_forward_dynamics(puma, q[0], qd[0], tau[0], constraints)  # one sample
    assert q1.shape == (6,) and np.abs(q1 - qdd[0]).max() < 1e-12


def test_callable_constraint_and_baumgarte(puma):
    def elbow_fixed(q, qd):  # joint 3 held at 0.2 rad: h = q3 - 0.2, A = e3, Adot qd = 0
        return np.array([q[2] - 0.2]), np.eye(6)[2:3], np.zeros(1)
    q, qd, tau = np.random.default_rng(4).uniform(-1, 1, (3, 6))
    qdd, lam = kinegen.constrained_forward_dynamics(puma, q, qd, tau, elbow_fixed, alpha=2.0, beta=3.0)
    assert abs(qdd[2] - (-2 * 2.0 * qd[2] - 9.0 * (q[2] - 0.2))) < 1e-10


def test_impact_restitution_and_energy(puma):
    rng = np.random.default_rng(5)
    q, qd = rng.uniform(-1, 1, (2, 10, 6))
    M = puma.mass_matrix(q)
    energy = lambda v: 0.5 * np.einsum("ni,nij,nj->n", v, M, v)
    A = np.einsum("kj,njd->nkd", np.eye(3)[2:], puma.jacobian(q)[:, :3])  # tool hits a horizontal floor
    elastic = kinegen.impact(puma, q, qd, A, 1.0)
    assert np.abs(energy(elastic) - energy(qd)).max() < 1e-10 * energy(qd).max()
    plastic = kinegen.impact(puma, q, qd, [{"type": "plane", "normal": [0, 0, 1]}], 0.0)
    assert np.abs(np.einsum("nkd,nd->nk", A, plastic)).max() < 1e-10 and (energy(plastic) <= energy(qd)).all()


def test_bad_constraints_are_named_errors(puma):
    q = np.zeros(6)
    for bad, field in (({"type": "line"}, "constraints[0].type"), ({"type": "plane", "normal": [0, 0, 0]},
                       "constraints[0].normal"), ({"type": "point", "point": [0, "x", 1]}, "constraints[0].point"),
                       ({"type": "point", "at": "nowhere"}, "constraints.at")):
        with pytest.raises(ModelError) as info:
            kinegen.constrained_forward_dynamics(puma, q, q, q, [bad])
        assert info.value.field == field


LEG = """
name = "{name}"
gravity = [0, -9.81, 0]
inertia_check = "psd"
[base]
xyz = [{ax!r}, {ay!r}, 0]
[[joints]]
type = "R"
alpha = 0
a = {L1!r}
d = 0
mass = {m1!r}
com = [{c1!r}, 0, 0]
inertia = [0, 0, {I1!r}, 0, 0, 0]
[[joints]]
type = "R"
alpha = 0
a = {L2!r}
d = 0
mass = {m2!r}
com = [{c2!r}, 0, 0]
inertia = [0, 0, {I2!r}, 0, 0, 0]
"""
PLATFORM = """
[[joints]]
type = "R"
alpha = 0
a = 0
d = 0
mass = {mp!r}
com = [{px!r}, {py!r}, 0]
inertia = [0, 0, {Ip!r}, 0, 0, 0]
[[points]]
name = "v2"
link = 3
xyz = [{u2x!r}, {u2y!r}, 0]
[[points]]
name = "v3"
link = 3
xyz = [{u3x!r}, {u3y!r}, 0]
"""


def _format(template: str, **values) -> str:
    return template.format(**{k: v if isinstance(v, str) else round(float(v), 15) for k, v in values.items()})


def test_three_rrr_cut_open_and_reclosed_reproduces_the_denoc_torques():
    """Leg 1 carries the platform (3 joints), legs 2 and 3 are 2R arms whose tips are held on the
    platform's vertices 2 and 3 (four constraint rows); the passive joints carry no torque, so
    kkt_inverse_dynamics gives the loop forces and the three actuator torques."""
    p = kinegen.robot("planar3rrr")
    g = p.numbers
    res = kinegen.planar.inverse_dynamics(p, np.linspace(0.2, 2.8, 5), backend="numpy")
    a, r = g["attach"], g["r"]
    vertex = lambda k: r * np.array([np.cos(a[k]) - np.cos(a[0]), np.sin(a[k]) - np.sin(a[0])])
    common = dict(L1=g["L1"], L2=g["L2"], m1=g["m1"], m2=g["m2"], I1=g["I1"], I2=g["I2"], c1=-g["L1"] / 2,
                  c2=-g["L2"] / 2)
    legs = []
    for k in range(3):
        text = _format(LEG, name=f"leg{k + 1}", ax=g["base"][k][0], ay=g["base"][k][1], **common)
        if k == 0:
            text += _format(PLATFORM, mp=g["mp"], Ip=g["Ip"], px=-r * np.cos(a[0]), py=-r * np.sin(a[0]),
                            u2x=vertex(1)[0], u2y=vertex(1)[1], u3x=vertex(2)[0], u3y=vertex(2)[1])
        legs.append(kinegen.load(parse_robot(text, source=f"<leg {k + 1}>"), backend="numpy",
                                 kernels=["fk", "mass_matrix", "rnea", "jacobian", "jacobian_bias"]
                                 + (["points", "point_jacobians", "point_accelerations"] if k == 0 else [])))
    for i in range(len(res.t)):
        # leg coordinates: [actuated angle, elbow] (+ [platform joint] on leg 1), relative angles
        qs = [np.r_[res.theta[i, k], res.passive[i, k, :2 if k == 0 else 1]] for k in range(3)]
        qds = [np.r_[res.theta_d[i, k], res.passive_d[i, k, :2 if k == 0 else 1]] for k in range(3)]
        qdds = [np.r_[res.theta_dd[i, k], res.passive_dd[i, k, :2 if k == 0 else 1]] for k in range(3)]
        M = scipy.linalg.block_diag(*(leg.mass_matrix(q) for leg, q in zip(legs, qs)))
        h = np.concatenate([leg.rnea(q, qd, np.zeros_like(q)) for leg, q, qd in zip(legs, qs, qds)])
        A, bias = np.zeros((4, 7)), np.zeros(4)
        lead = legs[0]
        for c, (leg, cols) in enumerate(((legs[1], slice(3, 5)), (legs[2], slice(5, 7)))):
            rows = slice(2 * c, 2 * c + 2)  # tip of leg c+2 minus vertex c+2 of the platform, x and y
            A[rows, cols] = leg.jacobian(qs[c + 1])[:2]
            A[rows, :3] = -lead.point_jacobians(qs[0])[c, :2]
            bias[rows] = leg.jacobian_bias(qs[c + 1], qds[c + 1])[:2] \
                - lead.point_accelerations(qs[0], qds[0], np.zeros(3))[c, :2]
            assert np.abs(leg.fk(qs[c + 1])[:2, 3] - lead.points(qs[0])[c, :2]).max() < 1e-9  # loops closed
        qdd = np.concatenate(qdds)
        assert np.abs(A @ qdd + bias).max() < 1e-9  # DeNOC's passive accelerations keep the loops closed
        passive = np.array([False, True, True, False, True, False, True])
        tau, lam = kkt_inverse_dynamics(M, h, qdd, A, tau_free=passive)
        assert np.abs(tau[passive]).max() < 1e-12
        assert np.abs(tau[~passive] - res.tau[i]).max() < 1e-9 * max(1.0, np.abs(res.tau[i]).max())


def test_robot_file_constraints_are_parsed_and_used():
    text = (kinegen.robot("planar2r").text
            + '\n[[constraints]]\ntype = "plane"\nnormal = [1, 0, 0]\npoint = [0.5, 0, 0]\n')
    robot = parse_robot(text, source="arm.toml")
    assert len(robot.constraints) == 1 and robot.constraints[0].type == "plane"
    assert robot.fingerprint == kinegen.robot("planar2r").fingerprint  # constraints are not in the kernels
    k = kinegen.load(robot, backend="numpy", kernels=ARM)
    q, qd, tau = np.array([0.3, 0.4]), np.array([0.1, -0.2]), np.array([1.0, 0.5])
    qdd, lam = kinegen.constrained_forward_dynamics(k, q, qd, tau)
    assert lam.shape == (1,) and abs(k.jacobian(q)[0] @ qdd + k.jacobian_bias(q, qd)[0]) < 1e-10
    with pytest.raises(ModelError) as info:
        parse_robot(text.replace('normal = [1, 0, 0]', 'normal = [1, 0]'), source="arm.toml")
    assert info.value.source == "arm.toml" and info.value.field == "constraints[0].normal"
