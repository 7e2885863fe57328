"""Direct kinematics by every method: round trips, failures as results, C and NumPy solvers agree."""
import numpy as np
import pytest

from kinegen import stewart
from kinegen.errors import PoseError, ShapeError
from kinegen.reference import parallel as ref

from platforms import random_poses

ITERATIVE = ("newton", "newton-constant", "euler-constant", "reduced")


def _pose(x):
    return ref.pose_zxz(np.r_[x[:3], np.radians(x[3:])])


@pytest.mark.parametrize("backend", ["c", "numpy"])
@pytest.mark.parametrize("method", ITERATIVE)
def test_round_trip_from_nearby_guesses(tssm, method, backend, rng):
    k = stewart.load(tssm, backend)
    for x in random_poses(rng, 12):
        T = _pose(x)
        rho = stewart.inverse(k, T)
        guess = _pose(x + np.r_[rng.uniform(-0.3, 0.3, 3), rng.uniform(-1, 1, 3)])
        r = stewart.forward(k, rho, guess, method, tol=1e-9, max_iter=500)
        assert r.converged, (method, x, r)
        assert r.residual < 1e-9 and r.reason == "" and r.method == method
        assert np.abs(ref.leg_lengths(tssm.base, tssm.platform, r.pose) - rho).max() < 1e-9
        assert np.abs(r.pose - T).max() < 1e-6  # the pose is determined by the legs near the guess


def test_default_tolerance_is_the_papers(tssm_c):
    T = _pose([3, 3, 40, 0, 0, 0])
    rho = stewart.inverse(tssm_c, T)
    r = stewart.forward(tssm_c, rho, _pose([2.9, 2.9, 39.9, 0.5, -0.5, 0.5]))
    assert r.converged and 1e-6 < r.residual < 0.01


def test_compiled_and_numpy_newton_agree(tssm_c, tssm_numpy, rng):
    for x in random_poses(rng, 10):
        rho = stewart.inverse(tssm_c, _pose(x))
        guess = _pose(x + 0.5)
        a = stewart.forward(tssm_c, rho, guess, "newton", tol=1e-12)
        b = stewart.forward(tssm_numpy, rho, guess, "newton", tol=1e-12)
        assert a.iterations == b.iterations and np.abs(a.pose - b.pose).max() < 1e-10


@pytest.mark.parametrize("method", ITERATIVE)
def test_legs_outside_limits_or_negative_are_a_result(tssm_c, method):
    guess = _pose([0, 0, 40, 0, 0, 0])
    for rho, word in (([40, 41, 42, 43, 44, 70], "leg 6 = 70"), ([-40, 41, 42, 43, 44, 45], "leg 1 = -40"),
                      ([40, 41, np.nan, 43, 44, 45], "not finite")):
        r = stewart.forward(tssm_c, rho, guess, method)
        assert not r.converged and word in r.reason and r.iterations == 0


@pytest.mark.parametrize("method", ITERATIVE)
def test_inconsistent_legs_fail_with_a_reason(tssm_c, method):
    """Legs 1 and 2 (base points 6 cm apart) cannot meet at one platform point with 31 and 45 cm."""
    r = stewart.forward(tssm_c, [31, 45, 40, 40, 40, 40], _pose([0, 0, 40, 0, 0, 0]), method, max_iter=50)
    assert not r.converged and r.reason and r.residual > 0.01


@pytest.mark.parametrize("method", ["newton"])
@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_guess_at_a_singular_pose(tssm, method, backend):
    """The plate in the base plane: every leg horizontal, J⁻¹ has no z column."""
    k = stewart.load(tssm, backend)
    rho = stewart.inverse(k, _pose([1, 2, 40, 5, 10, 5]))
    guess = _pose([0, 0, 0, 0, 0, 0])
    r = stewart.forward(k, rho, guess, method)
    assert not r.converged and "singular" in r.reason, r


def test_reduced_scheme_explains_the_euler_singularity(tssm_c):
    rho = stewart.inverse(tssm_c, _pose([1, 2, 40, 5, 10, 5]))
    r = stewart.forward(tssm_c, rho, _pose([0, 0, 40, 0, 0, 0]), "reduced")
    assert not r.converged and "theta = 0" in r.reason


def test_bad_arguments_raise_kinegen_errors(tssm_c):
    rho = stewart.inverse(tssm_c, _pose([0, 0, 40, 0, 0, 0]))
    bad = np.eye(4)
    bad[0, 0] = 2
    for method in ITERATIVE:
        with pytest.raises(PoseError):
            stewart.forward(tssm_c, rho, bad, method)
        with pytest.raises(ShapeError):
            stewart.forward(tssm_c, rho[:5], np.eye(4), method)
    with pytest.raises(ValueError, match="needs a guess"):
        stewart.forward(tssm_c, rho)
    with pytest.raises(ValueError, match="method must be"):
        stewart.forward(tssm_c, rho, np.eye(4), "gauss")
    with pytest.raises(ValueError, match="tol"):
        stewart.forward(tssm_c, rho, np.eye(4), tol=-1)
    with pytest.raises(ValueError, match="max_iter"):
        stewart.forward(tssm_c, rho, np.eye(4), max_iter=0)


def test_batch_newton_matches_single_solves(tssm_c, rng):
    X = random_poses(rng, 30)
    T = np.array([_pose(x) for x in X])
    rho = stewart.inverse(tssm_c, T)
    guesses = np.array([_pose(x + 0.3) for x in X])
    poses, info = tssm_c.newton_c_batch(rho, guesses, tssm_c.newton_options(1e-11, 50))
    assert np.all(info[:, 2] == 0) and np.abs(poses - T).max() < 1e-8
    one = stewart.forward(tssm_c, rho[3], guesses[3], tol=1e-11, max_iter=50)
    assert np.array_equal(one.pose, poses[3])
