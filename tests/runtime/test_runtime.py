import numpy as np
import pytest

import kinegen
from kinegen import reference
from kinegen.errors import ShapeError
from kinegen.model import numeric_chain

from helpers import relative_error

REFERENCE = {"fk": reference.fk, "link_transforms": reference.link_transforms, "points": reference.points}


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_kernels_match_reference_on_random_configurations(robot, backend, rng):
    k = kinegen.load(robot, backend=backend)
    chain = numeric_chain(robot)
    q = rng.uniform(-np.pi, np.pi, (200, robot.dof))
    for name in (n for n in k.quantities if n in REFERENCE):
        want = np.array([REFERENCE[name](chain, qi) for qi in q])
        got = getattr(k, name)(q)
        assert got.shape == want.shape
        assert relative_error(got, want) < 1e-12, name
        assert relative_error(getattr(k, name)(q[7]), want[7]) < 1e-12, name  # one sample


def test_c_and_numpy_agree_with_numeric_mode_and_overridden_params(rng):
    r = kinegen.robot("puma560_report")
    params = {"l2": 0.5, "l4": 0.35, "dwt": 0.1}
    q = rng.uniform(-3, 3, (50, 6))
    want = np.array([reference.fk(numeric_chain(r, params), qi) for qi in q])
    kc, kn = kinegen.load(r, params=params), kinegen.load(r, backend="numpy", params=params)
    assert relative_error(kc.fk(q), want) < 1e-12 and relative_error(kn.fk(q), want) < 1e-12
    kc.params = None  # back to the defaults
    baked = kinegen.load(r, numeric=True, kernels=["fk"])
    assert relative_error(baked.fk(q), kc.fk(q)) < 1e-12
    assert "params" not in baked.bundle.cdef
    with pytest.raises(ValueError, match="numeric"):
        baked.params = params
    assert kc.param_names == ["h", "l2", "b3", "l3", "l4", "dwt"]


def test_accepts_any_float_dtype_layout_and_lists(rng):
    k = kinegen.load("puma560")
    q = rng.uniform(-3, 3, (6, 10))  # columns are samples: a non-contiguous (10, 6) view
    want = k.fk(np.ascontiguousarray(q.T))
    assert np.array_equal(k.fk(q.T), want)
    assert np.array_equal(k.fk(q.T.astype(np.float32)), k.fk(q.T.astype(np.float32).astype(np.float64)))
    assert np.array_equal(k.fk(list(q.T[0])), want[0])
    assert np.array_equal(k.fk(q[:, 0]), k.fk(np.ascontiguousarray(q[:, 0])))  # strided 1-D
    assert k.fk(np.zeros((0, 6))).shape == (0, 4, 4)


def test_out_argument_reuses_buffers(rng):
    k = kinegen.load("puma560")
    q = rng.uniform(-3, 3, 6)
    out = np.empty((4, 4))
    assert k.fk(q, out=out) is out and np.array_equal(out, k.fk(q))
    q[:] = rng.uniform(-3, 3, 6)  # same arrays refilled: cached pointers must see the new values
    k.fk(q, out=out)
    assert np.array_equal(out, k.fk(q.copy()))
    batch = np.empty((3, 4, 4))
    assert k.fk(np.zeros((3, 6)), out=batch) is batch
    with pytest.raises(ShapeError, match="out must be"):
        k.fk(q, out=np.empty((4, 3)))


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_one_sample_of_an_input_broadcasts_against_batches_of_the_others(backend, rng):
    k = kinegen.load("planar2r", backend=backend, kernels=["rnea"])
    q, qd, qdd = rng.uniform(-2, 2, (3, 5, 2))
    want = k.rnea(q, np.tile(qd[0], (5, 1)), qdd)
    assert np.array_equal(k.rnea(q, qd[0], qdd), want)
    assert np.array_equal(k.rnea(q[0], qd[0], qdd[0]), want[0])  # all single: one sample
    with pytest.raises(ShapeError, match="qdd has 4 samples but q has 5"):
        k.rnea(q, qd[0], qdd[:4])


@pytest.mark.parametrize("bad, words", [
    (np.zeros(5), r"shape \(5,\); expected \(6,\) or \(n, 6\)"),
    (np.zeros((2, 3, 6)), r"expected \(6,\)"),
    (np.zeros((4, 7)), r"expected \(6,\)"),
    ("abc", "array of real numbers"),
])
@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_wrong_shapes_raise_value_errors_naming_the_shape(bad, words, backend):
    k = kinegen.load("puma560", backend=backend)
    with pytest.raises(ValueError, match=words):
        k.fk(bad)
    with pytest.raises(TypeError):
        k.fk()


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_nan_in_nan_out(backend):
    k = kinegen.load("puma560", backend=backend)
    q = np.zeros((4, 6))
    q[2, 1] = np.nan
    T = k.fk(q)
    assert np.isnan(T[2, :3, :]).any() and np.isfinite(T[[0, 1, 3]]).all()


def test_batch_sizes_across_block_boundaries(rng):
    k = kinegen.load("puma560")
    for n in (1, 31, 32, 33, 65, 100):
        q = rng.uniform(-3, 3, (n, 6))
        assert relative_error(k.link_transforms(q), np.array([k.link_transforms(x) for x in q])) < 1e-15


def test_unknown_backend_and_repr():
    with pytest.raises(ValueError, match="backend"):
        kinegen.load("puma560", backend="fortran")
    k = kinegen.load("planar2r")
    assert "planar2r" in repr(k) and k.fk.__name__ == "fk" and "Mu" in k.fk.__doc__


def test_named_points(rng):
    k = kinegen.load("puma560")
    assert k.point_names == ["wrist_center", "flange"]
    q = rng.uniform(-1, 1, 6)
    J, Jt = k.point_jacobians(q)[k.point_index("wrist_center")], k.jacobian(q)
    # no tool: the tool point is the wrist centre, but the point is fixed in link 4, not 6
    assert relative_error(J[:3], Jt[:3]) < 1e-15 and relative_error(J[3:, :4], Jt[3:, :4]) < 1e-15
    assert not J[:, 4:].any()
    with pytest.raises(KeyError, match="no point 'elbow'"):
        k.point_index("elbow")
