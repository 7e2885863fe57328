"""The Python wrappers that take batches (issue #20, API speed) give, on a batch, exactly what they
give one sample at a time: ``ik.analytic`` (vectorized flags, reasons, limits, arm names, worked
in blocks), the screened singularity check of ``ik.inverse_velocity`` / ``inverse_acceleration``,
``stewart.forward`` on many leg sets and the trajectory profiles. Speed itself is measured in
tools/bench.py, never here."""
import re
import sys

import numpy as np
import pytest

import kinegen
from kinegen import stewart, trajectory
from kinegen.errors import SingularError
from kinegen.identification.excitation import joint_ranges
from kinegen.model.numeric import joint_limits
from kinegen.trajectory.kernels import load as profile_kernels

ANALYTIC = sys.modules["kinegen.ik.analytic"]  # the module (kinegen.ik.analytic is the function)
# each test seeds its own generator: the session's ``rng`` stream stays as the other tests expect it
local_rng = np.random.default_rng

FIELDS = ("q", "valid", "reason", "arm", "within_limits", "wrist_lock", "elbow_lock", "shoulder_lock")


@pytest.fixture(scope="module", params=["puma560", "handbook6r"])
def arm(request):
    robot = kinegen.robot(request.param)
    return kinegen.load(robot, kernels=["fk", "link_transforms", "analytic_ik"])


def _hard_poses(k, rng, n=40):
    """Random poses with wrist locks, unreachable ones and wrist centres on axis 1 among them."""
    q = rng.uniform(-np.pi, np.pi, (n, 6))
    q[:8, 4] = 0.0
    T = k.fk(q)
    T[8:14, :3, 3] = [1e3, 2e2, 5e2]  # far beyond any reach
    T[14:17, :2, 3] = 0.0
    return T, rng.uniform(-1, 1, (n, 6))


@pytest.mark.parametrize("tols", [{}, {"lock_tol": 1e-3, "wrist_tol": 1e-3}])
def test_analytic_batch_in_blocks_equals_one_pose_at_a_time(arm, monkeypatch, tols):
    T, prev = _hard_poses(arm, local_rng(20))
    monkeypatch.setattr(ANALYTIC, "BLOCK", 7)  # several blocks and a partial last one
    many = kinegen.ik.analytic(arm, T, prev, **tols)
    assert many.q.shape == (40, 8, 6) and many.reason.shape == (40, 8)
    assert not many.valid[8:14].any() and many.valid[20:].mean() > 0.9
    assert {"out of reach", "same as row"} <= {w for x in many.reason.ravel() for w in ("out of reach", "same as row")
                                              if w in x}
    for i in range(len(T)):
        one = kinegen.ik.analytic(arm, T[i], prev[i], **tols)
        for field in FIELDS:
            a, b = getattr(many, field)[i], getattr(one, field)
            assert (np.array_equal(a, b, equal_nan=True) if a.dtype != object else list(a) == list(b)), (i, field)
    # the valid rows reach the pose, with distinct geometric names
    reached = arm.fk(many.q[20:].reshape(-1, 6)).reshape(-1, 8, 4, 4)
    assert np.abs(reached - T[20:, None])[many.valid[20:]].max() < 1e-10
    assert all(len(set(names[ok])) == ok.sum() for names, ok in zip(many.arm[20:], many.valid[20:]))


def test_within_limits_uses_the_one_joint_limits_function():
    rng = local_rng(21)
    robot = kinegen.robot("puma560")
    k = kinegen.load(robot, kernels=["fk", "link_transforms", "analytic_ik"])
    lo, hi = joint_limits(robot, k.params)
    assert np.isfinite(lo).all() and (lo < hi).all()
    sol = kinegen.ik.analytic(k, k.fk(rng.uniform(-2, 2, (30, 6))))
    expected = np.all((sol.q >= lo - 1e-12) & (sol.q <= hi + 1e-12), axis=-1)
    assert np.array_equal(sol.within_limits, expected) and 0 < expected.sum() < expected.size
    # identification's ranges are the same limits, with spans for the joints that have none
    assert all(np.array_equal(a, b) for a, b in zip(joint_ranges(robot), joint_limits(robot)))
    free = kinegen.robot("puma560_report")
    assert np.array_equal(joint_limits(free)[0], np.full(6, -np.inf))
    assert np.array_equal(joint_ranges(free)[1], np.full(6, np.pi))


@pytest.fixture(scope="module")
def puma_motion():
    return kinegen.load("puma560", kernels=["jacobian", "jacobian_det", "jacobian_bias", "inverse_velocity",
                                            "inverse_acceleration"])


def test_screened_singularity_check_names_the_same_first_sample_as_the_exact_one(puma_motion):
    rng = local_rng(22)
    k = puma_motion
    q = rng.uniform(-np.pi, np.pi, (400, 6))
    q[37, 4] = 1e-9  # wrist lock: cond ~ 1e9
    V = rng.uniform(-1, 1, (400, 6))
    cond = np.linalg.cond(k.jacobian(q))
    for limit in (30.0, 300.0, 1e4, 1e8):
        first = np.nonzero(cond > limit)[0]
        for solve in (lambda: kinegen.ik.inverse_velocity(k, q, V, max_condition=limit),
                      lambda: kinegen.ik.inverse_acceleration(k, q, V, V, max_condition=limit)):
            with pytest.raises(SingularError, match=re.escape(f"at sample {first[0]}: condition number {cond[first[0]]:.3g}")):
                solve()
    ok = cond <= 1e8
    qd = kinegen.ik.inverse_velocity(k, q[ok], V[ok])
    assert np.abs(np.einsum("nij,nj->ni", k.jacobian(q[ok]), qd) - V[ok]).max() < 1e-8


@pytest.fixture(scope="module")
def platform():
    return stewart.load(kinegen.robot("tssm_merlet"))


def test_stewart_forward_on_many_leg_sets_equals_one_at_a_time(platform):
    rng = local_rng(23)
    n = 30
    X = np.column_stack([rng.uniform(-4, 4, (n, 2)), rng.uniform(37, 46, n), np.radians(rng.uniform(3, 15, (n, 3)))])
    T = stewart.pose_from_euler(X)
    rho = stewart.inverse(platform, T)
    rho[4, 1] = 1e3  # outside the leg limits
    guess = stewart.pose_from_euler(X + np.c_[rng.uniform(-0.3, 0.3, (n, 3)), np.radians(rng.uniform(-1, 1, (n, 3)))])
    for method in ("newton", "euler-constant"):
        many = stewart.forward(platform, rho, guess, method)
        assert isinstance(many, stewart.DirectResults) and len(many) == n and many.pose.shape == (n, 4, 4)
        assert not many.converged[4] and "outside limits" in many.reason[4] and many.converged.sum() >= n - 3
        for i in range(n):
            one = stewart.forward(platform, rho[i], guess[i], method)
            got = many[i]
            assert np.array_equal(got.pose, one.pose) and got.iterations == one.iterations
            assert got.converged == one.converged and got.reason == one.reason
            assert got.residual == one.residual or (np.isnan(got.residual) and np.isnan(one.residual))
        ok = many.converged
        assert np.abs(stewart.inverse(platform, many.pose[ok]) - rho[ok]).max() < 0.01  # the paper's leg tolerance


@pytest.mark.parametrize("name", trajectory.PROFILES)
def test_profile_call_is_its_kernel_at_rest_outside(name):
    q0, qf, T = np.linspace(-1, 0.5, 6), np.linspace(1, -0.5, 6), 2.0
    t = np.linspace(-0.5, 2.5, 301)
    x = np.empty((301, 6, 3))
    x[..., 0], x[..., 1], x[..., 2] = np.clip(t, 0, T)[:, None], T, qf - q0
    y = profile_kernels("c")[name](x.reshape(-1, 3)).reshape(301, 6, 4)
    inside = ((t >= 0) & (t <= T))[:, None]
    out = trajectory.profile(name, q0, qf, T)(t)
    assert np.array_equal(out[0], q0 + y[..., 0])
    for d in (1, 2, 3):
        assert np.array_equal(out[d], y[..., d] * inside) and out[d].flags.c_contiguous
    assert np.abs(out[0][-1] - qf).max() < 1e-12 and not out[1][t < 0].any()


@pytest.mark.parametrize("tol", [0.0, 1e-6, 1e-3, 0.3, 3.0, 4.0])
def test_margin_decisions_are_the_angle_decisions_even_at_the_thresholds(tol):
    real = np.sin(min(tol, np.pi) / 2) ** 2
    imag = np.sinh(tol / 2) ** 2
    edges = [x for v in (real, -imag) for x in (v, np.nextafter(v, 2), np.nextafter(v, -2), v * (1 + 1e-10),
                                                 v * (1 - 1e-10))]
    m = np.array(edges + list(local_rng(24).uniform(-2, 1.5, 2000)) + [0.0, 1.0, 1.5, np.nan, -np.inf])
    lock, out = ANALYTIC._decide(m, tol)
    sep = ANALYTIC.root_separation(m)
    with np.errstate(invalid="ignore"):
        assert np.array_equal(lock, np.abs(sep) <= tol) and np.array_equal(out, sep < -tol)
