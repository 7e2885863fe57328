"""Every FK feature at once: modified DH, P joints, offsets, symbolic twist, base, tool, points."""
from pathlib import Path

import numpy as np
import pytest

import kinegen
from kinegen import reference
from kinegen.model import numeric_chain

from helpers import relative_error

PATH = Path(__file__).resolve().parents[1] / "data" / "mixed_modified.toml"


@pytest.mark.parametrize("backend", ["c", "numpy"])
@pytest.mark.parametrize("numeric", [False, True])
def test_mixed_chain_matches_reference(backend, numeric, rng):
    r = kinegen.robot(PATH)
    k = kinegen.load(r, backend=backend, numeric=numeric, kernels=["fk", "link_transforms", "points"])
    chain = numeric_chain(r)
    q = rng.uniform(-1.5, 1.5, (64, r.dof))
    for name, ref in (("fk", reference.fk), ("link_transforms", reference.link_transforms),
                      ("points", reference.points)):
        want = np.array([ref(chain, x) for x in q])
        assert relative_error(getattr(k, name)(q), want) < 1e-12, name


def test_runtime_params_reach_every_field(rng):
    r = kinegen.robot(PATH)
    params = {"l1": 0.5, "tw": -1.1, "h": 0.3}
    k = kinegen.load(r, params=params)
    q = rng.uniform(-1.5, 1.5, (8, r.dof))
    want = np.array([reference.fk(numeric_chain(r, params), x) for x in q])
    assert relative_error(k.fk(q), want) < 1e-12
    assert relative_error(kinegen.load(r).fk(q), want) > 1e-3  # the override really changed something
