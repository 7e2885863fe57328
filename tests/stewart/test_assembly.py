"""Every real assembly mode (method "all"): the generating pose, completeness, bad input."""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from kinegen import stewart
from kinegen.errors import ModelError
from kinegen.reference import parallel as ref

from platforms import random_platform, random_poses


def _pose(x):
    return ref.pose_zxz(np.r_[x[:3], np.radians(x[3:])])


def _contains(modes, T, tol=1e-7):
    return any(np.abs(m.pose - T).max() < tol for m in modes)


def test_finds_the_generating_pose_on_the_tssm(tssm_c, rng):
    for x in random_poses(rng, 25, tilt=25):
        T = _pose(x)
        modes = stewart.forward(tssm_c, stewart.inverse(tssm_c, T), method="all")
        assert _contains(modes, T) and modes.reason == ""
        assert all(m.converged and m.residual < 1e-10 and m.method == "all" for m in modes)
        # each mode is a distinct pose with the same legs; mirror images in the base plane pair up
        assert len(modes) % 2 == 0 and len(modes.above_base) == len(modes) // 2
        assert all(np.abs(ref.leg_lengths(tssm_c.platform.base, tssm_c.platform.platform, m.pose)
                          - stewart.inverse(tssm_c, T)).max() < 1e-10 for m in modes)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_random_three_six_platforms_agree_with_multistart_newton(seed):
    """No mode is missed: 1500 random starts of Newton find nothing "all" does not."""
    p = random_platform(seed)
    k = stewart.load(p, "c")
    rng = np.random.default_rng(seed)
    T = _pose([rng.uniform(-3, 3), rng.uniform(-3, 3), 25, *rng.uniform(-30, 30, 3)])
    rho = stewart.inverse(k, T)
    modes = stewart.forward(k, rho, method="all")
    assert _contains(modes, T)
    starts = np.zeros((1500, 4, 4))
    starts[:, :3, :3] = Rotation.random(1500, random_state=seed).as_matrix()
    starts[:, :3, 3] = rng.uniform(-40, 40, (1500, 3))
    starts[:, 3, 3] = 1
    poses, info = k.newton_c_batch(np.tile(rho, (1500, 1)), starts, k.newton_options(1e-11, 80))
    for pose in poses[info[:, 2] == 0]:
        assert _contains(modes, pose, 1e-6)


def test_numpy_backend_gives_the_same_modes(tssm_c, tssm_numpy):
    rho = stewart.inverse(tssm_c, _pose([1, -1, 42, 5, 10, -5]))
    a = stewart.forward(tssm_c, rho, method="all")
    b = stewart.forward(tssm_numpy, rho, method="all")
    assert len(a) == len(b) and all(np.abs(x.pose - y.pose).max() < 1e-9 for x, y in zip(a, b))


def test_resultant_is_degree_sixteen_and_exact(tssm_c):
    modes = stewart.forward(tssm_c, stewart.inverse(tssm_c, _pose([3, 3, 40, 0, 0, 0])), method="all")
    assert modes.polynomial.shape == (17,) and modes.polynomial[-1] != 0
    assert len(modes.roots) == 16


def test_legs_that_cannot_meet_give_an_empty_list_with_a_reason(tssm_c):
    modes = stewart.forward(tssm_c, [31, 45, 40, 40, 40, 40], method="all")
    assert list(modes) == [] and "legs 1 and 2 cannot meet" in modes.reason
    modes = stewart.forward(tssm_c, [31, 31, 59, 59, 59, 59], method="all")  # the plate cannot span them
    assert list(modes) == [] and modes.reason == "no real assembly mode for these leg lengths"
    modes = stewart.forward(tssm_c, [31, 31, 31, 31, 31, 31.5], method="all")  # and these have eight
    assert len(modes) == 8 and not modes.reason
    modes = stewart.forward(tssm_c, [-31, 31, 31, 31, 31, 31], method="all")
    assert list(modes) == [] and "outside limits" in modes.reason


def test_six_six_platform_is_refused_clearly():
    p = random_platform(4, paired=False)
    with pytest.raises(ModelError, match="3-6 platform"):
        stewart.forward(stewart.load(p, "numpy"), [40] * 6, method="all")
