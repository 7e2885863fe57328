"""Rest-to-rest profiles (PUMA report Section 3): derived constants, kernels, boundary conditions."""
import numpy as np
import pytest
import sympy as sp

from kinegen import trajectory as tr
from kinegen.trajectory.kernels import load
from kinegen.trajectory.profiles import LAM


def test_constants_are_derived_and_two_printed_ones_differ():
    c = {name: tr.constants(name) for name in tr.PROFILES}
    assert c["peisekah"].cv == sp.Rational(315, 128)
    assert sp.simplify(c["peisekah"].ca - sp.Rational(8505, 343) / sp.sqrt(7)) == 0
    assert c["gutman"].cv == 2 and sp.simplify(c["gutman"].ca - 2 * sp.pi * sp.sqrt(sp.Rational(2, 3))) == 0
    assert c["const-accel"].cv == sp.Rational(3, 2) and c["const-accel"].ca == sp.Rational(9, 2)
    assert sp.simplify(c["peisekah"].at_a[0] - (7 - sp.sqrt(7)) / 14) == 0
    # the report prints 341 for 343 in the Peisekah T_a,min, and the Gutman sqrt(2/3) outside the root
    wrong = {n for n in tr.PROFILES if sp.simplify(c[n].ca - tr.PRINTED[n]["ca"]) != 0}
    assert wrong == {"peisekah", "gutman"}
    assert all(sp.simplify(c[n].cv - tr.PRINTED[n]["cv"]) == 0 for n in tr.PROFILES)


@pytest.mark.parametrize("name", tr.PROFILES)
def test_peaks_equal_the_limits_at_the_minimum_duration(name):
    dq, vmax, amax = np.array([0.8, -1.3, 0.2]), 1.1, 2.5
    tv, ta = tr.min_duration(name, dq, vmax, amax)
    t = np.linspace(0, 1, 200001)
    for j in range(3):
        _, qd, _, _ = tr.profile(name, [0.0], [dq[j]], tv[j])(t * tv[j])
        assert np.abs(qd).max() == pytest.approx(vmax, rel=1e-9)
        _, _, qdd, _ = tr.profile(name, [0.0], [dq[j]], ta[j])(t * ta[j])
        assert np.abs(qdd).max() == pytest.approx(amax, rel=1e-6)  # sampled maximum


@pytest.mark.parametrize("backend", ["c", "numpy"])
@pytest.mark.parametrize("name", tr.PROFILES)
def test_kernels_are_the_shape_and_its_derivatives(name, backend, rng):
    f = load(backend)[name]
    T, dq = 1.7, -0.9
    t = rng.uniform(0, T, 50)
    y = f(np.stack([t, np.full(50, T), np.full(50, dq)], axis=1))
    s = tr.shape(name)
    for k in range(3 if name == "const-accel" else 4):
        d = sp.lambdify(LAM, sp.diff(s, LAM, k), "numpy")
        expect = dq * np.array([float(d(x)) for x in t / T]) / T ** k
        assert np.abs(y[:, k] - expect).max() < 1e-12 * max(1.0, np.abs(expect).max())


@pytest.mark.parametrize("name", tr.PROFILES)
def test_boundary_conditions_and_continuity(name):
    p = tr.profile(name, [0.1, -0.2], [1.0, 0.4], 2.0)
    q, qd, qdd, jerk = p(np.array([0.0, 2.0]))
    assert np.allclose(q, [[0.1, -0.2], [1.0, 0.4]], atol=1e-15) and np.abs(qd).max() < 1e-14
    if name != "const-accel":
        assert np.abs(qdd).max() < 1e-12
    if name == "peisekah":
        assert np.abs(jerk).max() < 1e-12
        snap = sp.diff(tr.shape(name), LAM, 4)
        assert snap.subs(LAM, 0) == 0 and snap.subs(LAM, 1) == 0
    # position and velocity continuous everywhere (also across the piecewise profile's knots)
    t = np.linspace(0, 2, 30001)
    q, qd, _, _ = p(t)
    assert np.abs(np.diff(q, axis=0)).max() < 1e-3 and np.abs(np.diff(qd, axis=0)).max() < 2e-3
    # at rest outside [0, T]
    q, qd, qdd, _ = p(np.array([-1.0, 3.0]))
    assert np.allclose(q, [[0.1, -0.2], [1.0, 0.4]]) and not np.any(qd) and not np.any(qdd)


def test_synchronised_plan_uses_the_slowest_joint():
    p = tr.synchronized("gutman", np.zeros(3), [0.5, -2.0, 1.0], vmax=[1.0, 2.0, 0.5], amax=[3.0, 3.0, 3.0])
    tv, ta = tr.min_duration("gutman", np.array([0.5, -2.0, 1.0]), [1.0, 2.0, 0.5], 3.0)
    assert p.T == pytest.approx(np.max(np.maximum(tv, ta)))


def test_bad_input():
    with pytest.raises(ValueError, match="vmax"):
        tr.min_duration("peisekah", 1.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="amax"):
        tr.min_duration("peisekah", 1.0, 1.0, -2.0)
    with pytest.raises(ValueError, match="profile"):
        tr.profile("quintic", [0.0], [1.0], 1.0)
    with pytest.raises(ValueError, match="finite"):
        tr.profile("gutman", [np.nan], [1.0], 1.0)
    with pytest.raises(ValueError, match="T"):
        tr.profile("gutman", [0.0], [1.0], 0.0)
