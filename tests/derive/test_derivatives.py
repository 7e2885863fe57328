"""Derivative kernels (issue 17) against central differences of the plain-NumPy reference, complex-step
differentiation of the emitted NumPy kernels, each other, and (optionally) Pinocchio."""
from __future__ import annotations

import inspect
import types
import xml.etree.ElementTree as ET
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest

import kinegen
from kinegen.kind import kind_of
from kinegen.model import numeric_chain
from kinegen.pipeline import derive
from kinegen.reference import dynamics as rd
from kinegen.reference import kinematics as rk

from helpers import relative_error

DATA = Path(__file__).resolve().parents[1] / "data"
ROBOTS = ["puma560", "planar2r", "panda", "ur5", str(DATA / "mixed_modified.toml")]
NEW = ["rnea_derivatives", "forward_dynamics_derivatives", "jacobian_derivative", "fk_derivatives"]
PRIMAL = ["rnea", "forward_dynamics", "jacobian", "fk", "jacobian_bias", "mass_matrix"]
H = 1e-6  # central-difference step: truncation ~1e-12, rounding ~1e-10 of the entries


@pytest.fixture(scope="module", params=ROBOTS, ids=lambda p: Path(p).stem)
def arm(request):
    """(robot, {backend: kernels}, reference chain, complex-step NumPy module), loaded once per robot."""
    robot = kinegen.robot(request.param)
    ks = {b: kinegen.load(robot, backend=b, kernels=NEW + PRIMAL) for b in ("c", "numpy")}
    return robot, ks, numeric_chain(robot), complex_module(ks["numpy"])


def complex_module(k) -> types.SimpleNamespace:
    """The emitted NumPy kernels, run with complex output arrays. As emitted they allocate float64
    outputs (``np.empty(shape)``), so a complex input loses its imaginary part there, and the
    runtime refuses complex inputs (InputTypeError); the arithmetic below is the emitted source,
    executed with ``np.empty`` allocating complex128 instead."""
    space: dict = {}
    exec(compile(k.bundle.numpy_source, "<kinegen numpy, complex outputs>", "exec"), space)
    space["np"] = types.SimpleNamespace(empty=lambda shape: np.empty(shape, dtype=complex))
    params = k.params
    wrap = lambda f: (lambda *xs: f(*xs, params)) if "params" in inspect.signature(f).parameters else f
    return types.SimpleNamespace(**{n: wrap(space[n]) for n in k.quantities})


def states(robot, rng, n=3):
    return rng.uniform(-1.5, 1.5, (n, 3, robot.dof))


def central(f, x, h=H):
    """d f / d x by central differences, the derivative index last."""
    cols = []
    for j in range(x.size):
        e = np.zeros_like(x)
        e[j] = h
        cols.append((np.asarray(f(x + e)) - np.asarray(f(x - e))) / (2 * h))
    return np.stack(cols, axis=-1)


def complex_step(f, x, h=1e-30):
    """d f / d x by complex steps (exact to rounding for analytic f), the derivative index last."""
    cols = []
    for j in range(x.size):
        z = x.astype(complex)
        z[j] += 1j * h
        cols.append(np.asarray(f(z)).imag / h)
    return np.stack(cols, axis=-1)


def ref_rnea(ch, q, qd, qdd):
    return rd.rnea(ch, ch.masses, ch.inertias, q, qd, qdd, ch.gravity)


def ref_fd(ch, q, qd, tau):
    M = rd.mass_matrix(ch, ch.masses, ch.inertias, q)
    return np.linalg.solve(M, tau - ref_rnea(ch, q, qd, np.zeros_like(q)))


def ref_jacobian(robot, ch, q):
    """Geometric Jacobian at the tool point from the reference's dense link transforms:
    column k = [z_k x (p - o_k); z_k] (revolute), [z_k; 0] (prismatic), base frame."""
    T = [rk.base_matrix(ch)] + list(rk.link_transforms(ch, q))
    p = rk.fk(ch, q)[:3, 3]
    cols = []
    for k in range(1, robot.dof + 1):
        f = T[k - 1] if robot.convention == "standard" else T[k]
        z, o = f[:3, 2], f[:3, 3]
        cols.append(np.r_[np.cross(z, p - o), z] if robot.joints[k - 1].type == "R" else np.r_[z, np.zeros(3)])
    return np.array(cols).T


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_rnea_derivatives_match_central_differences_of_the_reference(arm, backend, rng):
    robot, ks, ch, _ = arm
    k = ks[backend]
    for q, qd, qdd in states(robot, rng):
        d = k.rnea_derivatives(q, qd, qdd)
        assert relative_error(d.dtau_dq, central(lambda x: ref_rnea(ch, x, qd, qdd), q)) < 1e-6
        assert relative_error(d.dtau_dqd, central(lambda x: ref_rnea(ch, q, x, qdd), qd)) < 1e-6


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_forward_dynamics_derivatives_match_central_differences_of_the_reference(arm, backend, rng):
    robot, ks, ch, _ = arm
    k = ks[backend]
    for q, qd, qdd in states(robot, rng):
        tau = ref_rnea(ch, q, qd, qdd)
        d = k.forward_dynamics_derivatives(q, qd, tau)
        assert relative_error(d.qdd, qdd) < 1e-9
        assert relative_error(d.dqdd_dq, central(lambda x: ref_fd(ch, x, qd, tau), q)) < 1e-6
        assert relative_error(d.dqdd_dqd, central(lambda x: ref_fd(ch, q, x, tau), qd)) < 1e-6
        assert relative_error(d.dqdd_dtau, central(lambda x: ref_fd(ch, q, qd, x), tau)) < 1e-6
        assert np.array_equal(d.dqdd_dtau, d.dqdd_dtau.T)  # M^-1 from its lower triangle
        assert relative_error(d.dqdd_dtau @ k.mass_matrix(q), np.eye(robot.dof)) < 1e-9


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_kinematic_derivatives_match_central_differences_of_the_reference(arm, backend, rng):
    robot, ks, ch, _ = arm
    k = ks[backend]
    for q, qd, _ in states(robot, rng, 2):
        assert relative_error(k.jacobian(q), ref_jacobian(robot, ch, q)) < 1e-10
        dJ = k.jacobian_derivative(q)  # (N, 6, N): dJ[i] = dJ/dq_i
        assert dJ.shape == (robot.dof, 6, robot.dof)
        assert relative_error(dJ, np.moveaxis(central(lambda x: ref_jacobian(robot, ch, x), q), -1, 0)) < 1e-6
        # Jdot = sum_i dJ/dq_i qd_i, and Jdot qd is the bias acceleration kernel
        assert relative_error(np.einsum("irc,i,c->r", dJ, qd, qd), k.jacobian_bias(q, qd)) < 1e-12
        f = k.fk_derivatives(q)
        assert relative_error(f.dT_dq, np.moveaxis(central(lambda x: rk.fk(ch, x), q), -1, 0)) < 1e-6
        h = 1e-4
        hess = np.empty((robot.dof, robot.dof, 4, 4))
        for i in range(robot.dof):
            for j in range(robot.dof):
                ei, ej = np.eye(robot.dof)[i] * h, np.eye(robot.dof)[j] * h
                hess[i, j] = (rk.fk(ch, q + ei + ej) - rk.fk(ch, q + ei - ej) - rk.fk(ch, q - ei + ej)
                              + rk.fk(ch, q - ei - ej)) / (4 * h * h)
        assert relative_error(f.d2T_dq2, hess) < 1e-6
        assert np.array_equal(f.d2T_dq2, np.swapaxes(f.d2T_dq2, 0, 1))


def test_derivatives_equal_complex_steps_of_the_numpy_kernels(arm, rng):
    """Complex-step differentiation (Squire & Trapp 1998) of the emitted primal NumPy kernels:
    every derivative kernel of the C backend to 1e-12."""
    robot, ks, _, z = arm
    k = ks["c"]
    for q, qd, qdd in states(robot, rng, 2):
        d = k.rnea_derivatives(q, qd, qdd)
        assert relative_error(d.dtau_dq, complex_step(lambda x: z.rnea(x, qd, qdd), q)) < 1e-12
        assert relative_error(d.dtau_dqd, complex_step(lambda x: z.rnea(q, x, qdd), qd)) < 1e-12
        tau = k.rnea(q, qd, qdd)
        f = k.forward_dynamics_derivatives(q, qd, tau)
        assert relative_error(f.dqdd_dq, complex_step(lambda x: z.forward_dynamics(x, qd, tau), q)) < 1e-12
        assert relative_error(f.dqdd_dqd, complex_step(lambda x: z.forward_dynamics(q, x, tau), qd)) < 1e-12
        assert relative_error(f.dqdd_dtau, complex_step(lambda x: z.forward_dynamics(q, qd, x), tau)) < 1e-12
        dJ = complex_step(lambda x: z.jacobian(x), q)
        assert relative_error(k.jacobian_derivative(q), np.moveaxis(dJ, -1, 0)) < 1e-12
        t = k.fk_derivatives(q)
        assert relative_error(t.dT_dq, np.moveaxis(complex_step(lambda x: z.fk(x), q), -1, 0)) < 1e-12
        second = complex_step(lambda x: z.fk_derivatives(x)[0], q)  # (N, 4, 4, N): [i, r, c, j]
        assert relative_error(t.d2T_dq2, np.moveaxis(second, -1, 1)) < 1e-12


def test_batches_and_backends_agree(arm, rng):
    robot, ks, _, _ = arm
    q, qd, qdd = rng.uniform(-2, 2, (3, 5, robot.dof))
    for name, args in (("rnea_derivatives", (q, qd, qdd)), ("forward_dynamics_derivatives", (q, qd, qdd)),
                       ("jacobian_derivative", (q,)), ("fk_derivatives", (q,))):
        batch = {b: getattr(ks[b], name)(*args) for b in ks}
        parts = lambda r: r if isinstance(r, tuple) else (r,)
        for i in range(len(q)):
            one = parts(getattr(ks["c"], name)(*(a[i] for a in args)))
            for got, want in zip(parts(batch["c"]), one):
                assert np.array_equal(got[i], want)
        for c, n in zip(parts(batch["c"]), parts(batch["numpy"])):
            assert relative_error(n, c) < 1e-12


def test_exact_zero_structure_survives():
    """The PUMA 560's first axis is vertical and gravity points along it: no torque depends on q1,
    so the first column of d tau / d q is the literal 0 in the kernel (never computed); and every
    d tau_i / d q_j whose closed form tau_i does not contain q_j is a literal 0 too."""
    robot = kinegen.robot("puma560")
    k = derive(robot, "rnea_derivatives")
    dq = np.array(k.outputs[0].entries, dtype=object).reshape(6, 6)
    assert all(e == 0 for e in dq[:, 0])
    (inlined,) = derive(robot, "rnea").inlined()
    for i in range(6):
        for j in range(6):
            if not inlined[i].has(robot.q[j]):
                assert dq[i, j] == 0, (i, j)


def test_counts_and_selection():
    robot = kinegen.robot("planar2r")
    kind = kind_of(robot)
    assert not set(NEW) & set(kind.selection(robot))  # optional: built only when asked for
    assert set(NEW) <= set(kind.quantities(robot))
    for name in NEW:
        k = derive(robot, name)
        assert k.meta["method"] in ("tangent", "adjoint", "jacobian")
        assert kinegen.count(robot, name).flops > 0


def _pinocchio_panda(pin):
    text = (files("kinegen.robots") / "panda.urdf").read_text(encoding="utf-8")
    root = ET.fromstring(text)  # Pinocchio keeps the fingers; kinegen's chain leaves them out
    for el in list(root):
        if "finger" in el.get("name", ""):
            root.remove(el)
    return pin.buildModelFromXML(ET.tostring(root, encoding="unicode"))


def _pinocchio_joint_frames(pin, robot):
    """The robot as Pinocchio joints about z of its exported link frames (as tools/bench.py builds it)."""
    from kinegen.model.export import pinocchio_model
    return pinocchio_model(robot)[0]


@pytest.mark.parametrize("name", ["puma560", "panda"])
def test_against_pinocchio_derivatives(name, rng):
    """computeRNEADerivatives and computeABADerivatives (Carpentier & Mansard 2018) to 1e-9."""
    pin = pytest.importorskip("pinocchio")
    robot = kinegen.robot(name)
    model = _pinocchio_panda(pin) if name == "panda" else _pinocchio_joint_frames(pin, robot)
    data = model.createData()
    k = kinegen.load(robot, kernels=NEW[:2] + ["rnea"])
    for q, qd, qdd in rng.uniform(-1.5, 1.5, (3, 3, robot.dof)):
        dq, dv, _ = pin.computeRNEADerivatives(model, data, q, qd, qdd)
        ours = k.rnea_derivatives(q, qd, qdd)
        assert relative_error(ours.dtau_dq, dq) < 1e-9 and relative_error(ours.dtau_dqd, dv) < 1e-9
        tau = k.rnea(q, qd, qdd)
        aq, av, minv = pin.computeABADerivatives(model, data, q, qd, tau)
        f = k.forward_dynamics_derivatives(q, qd, tau)
        assert relative_error(f.dqdd_dq, aq) < 1e-9 and relative_error(f.dqdd_dqd, av) < 1e-9
        assert relative_error(np.triu(f.dqdd_dtau), np.triu(minv)) < 1e-9
