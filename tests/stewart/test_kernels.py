"""The generated platform kernels (C and NumPy) against kinegen.reference.parallel."""
import numpy as np
import pytest

from kinegen import stewart
from kinegen.reference import parallel as ref

from helpers import relative_error
from platforms import random_platform, random_poses

BACKENDS = ("tssm_c", "tssm_numpy")


@pytest.fixture(params=BACKENDS)
def k(request):
    return request.getfixturevalue(request.param)


def test_inverse_kinematics_matches_reference(k, rng):
    X = random_poses(rng, 40, tilt=30)
    T = np.array([ref.pose_zxz(np.r_[x[:3], np.radians(x[3:])]) for x in X])
    legs = k.inverse_kinematics(T)
    for Ti, li in zip(T, legs):
        rho = ref.leg_lengths(k.platform.base, k.platform.platform, Ti)
        assert relative_error(li[:, 3], rho) < 1e-13
        assert np.allclose(np.linalg.norm(li[:, :3], axis=1), li[:, 3], rtol=1e-14)
    assert relative_error(stewart.inverse(k, T), legs[..., 3]) == 0


def test_inverse_jacobian_matches_finite_differences(k, rng):
    for x in random_poses(rng, 8, tilt=30):
        T = ref.pose_zxz(np.r_[x[:3], np.radians(x[3:])])
        J = k.inverse_jacobian(T)
        assert relative_error(J, ref.inverse_jacobian(k.platform.base, k.platform.platform, T)) < 1e-9


def test_euler_kernels_match_finite_differences(k, rng):
    for x in random_poses(rng, 8, tilt=30):
        X = np.r_[x[:3], np.radians(x[3:])]
        p = k.platform
        assert relative_error(k.euler_leg_lengths(X), ref.leg_lengths(p.base, p.platform, ref.pose_zxz(X))) < 1e-13
        assert relative_error(k.euler_inverse_jacobian(X), ref.euler_inverse_jacobian(p.base, p.platform, X)) < 1e-9


def test_pose_helpers_round_trip(rng):
    X = np.column_stack([rng.normal(size=(20, 3)), rng.uniform(-3, 3, 20), rng.uniform(0.1, 3, 20),
                         rng.uniform(-3, 3, 20)])
    T = stewart.pose_from_euler(X)
    assert np.allclose(T, np.array([ref.pose_zxz(x) for x in X]), atol=1e-14)
    assert np.allclose(stewart.pose_from_euler(stewart.euler_from_pose(T)), T, atol=1e-13)
    flat = stewart.euler_from_pose(stewart.pose_from_euler([1, 2, 3, 0.4, 0, 0.3]))
    assert np.allclose(flat, [1, 2, 3, 0.7, 0, 0], atol=1e-12)  # gimbal lock: psi carries psi + phi


def test_reduced_position_recovers_the_position(k, rng):
    for x in random_poses(rng, 20, tilt=30):
        X = np.r_[x[:3], np.radians(x[3:])]
        rho = k.euler_leg_lengths(X)
        roots = k.reduced_position(np.r_[X[3:], rho])
        assert np.all(roots[:, 3] > 0)
        assert np.min(np.abs(roots[:, :3] - X[:3]).max(axis=1)) < 1e-9 * 40
        for r in roots:  # both roots satisfy legs 1, 3, 5 exactly (Merlet Eqs. 10-11)
            legs = ref.leg_lengths(k.platform.base, k.platform.platform, ref.pose_zxz(np.r_[r[:3], X[3:]]))
            assert relative_error(legs[[0, 2, 4]], rho[[0, 2, 4]]) < 1e-10


def test_parallel_plates_do_not_break_the_elimination(k):
    """Both plates planar and parallel: Eq. 11 is free of z, the quadratic still gives z = ±40."""
    rho = k.euler_leg_lengths(np.array([3.0, 3, 40, 0, 0, 0]))
    roots = k.reduced_position(np.r_[0, 0, 0, rho])
    assert np.allclose(roots[:, :3], [[3, 3, 40], [3, 3, -40]], atol=1e-10)


def test_backends_agree_on_batches(tssm_c, tssm_numpy, rng):
    X = random_poses(rng, 50, tilt=30)
    X[:, 3:] = np.radians(X[:, 3:])
    T = stewart.pose_from_euler(X)
    for name, arg in (("inverse_kinematics", T), ("inverse_jacobian", T), ("euler_leg_lengths", X),
                      ("euler_inverse_jacobian", X)):
        assert relative_error(getattr(tssm_c, name)(arg), getattr(tssm_numpy, name)(arg)) < 1e-13


def test_random_six_six_platform_kernels_match_reference(rng):
    p = random_platform(7, paired=False)
    k = stewart.load(p, "numpy")
    T = ref.pose_zxz([1, -2, 38, 0.2, 0.3, -0.1])
    assert relative_error(k.inverse_kinematics(T)[:, 3], ref.leg_lengths(p.base, p.platform, T)) < 1e-13
    assert relative_error(k.inverse_jacobian(T), ref.inverse_jacobian(p.base, p.platform, T)) < 1e-9


def test_compiled_newton_checks_its_arrays(tssm_c):
    import pytest
    from kinegen.errors import ShapeError
    opts = tssm_c.newton_options(0.01, 10)
    rho, T0, T, info = np.full(6, 40.0), np.eye(4), np.empty((4, 4)), np.empty(3)
    for bad in (dict(T=np.empty(3)), dict(info=np.empty(1)), dict(rho=np.full(6, 40, dtype=np.int64)),
                dict(T0=np.eye(4)[:, ::-1])):
        args = dict(rho=rho, T0=T0, opts=opts, T=T, info=info) | bad
        with pytest.raises(ShapeError):
            tssm_c.newton_c(**args)
