"""Shared fixtures: a private kernel cache for the session, robots, random configurations."""
from __future__ import annotations

import os
import tempfile

import numpy as np
import pytest

# one private cache per run; the workers of ``pytest -n N`` (pytest-xdist) share it, so a robot one of
# them derived and compiled is loaded by the others, not derived again
_RUN = os.environ.get("PYTEST_XDIST_TESTRUNUID")
if _RUN:
    _CACHE = os.path.join(tempfile.gettempdir(), f"kinegen-test-cache-{_RUN}")
    os.makedirs(_CACHE, exist_ok=True)
else:
    _CACHE = tempfile.mkdtemp(prefix="kinegen-test-cache-")
os.environ.setdefault("KINEGEN_CACHE", _CACHE)
# under pytest-xdist the workers already use every core: a build forking its own derivation workers
# on top only adds fork and SymPy cache warm-up work (about 10 % of the suite's CPU, measured) and
# re-derives, in each fork, the kernels another kernel is built on. Tests of the forked path set the
# core count themselves (tests/runtime/test_pieces.py).
if os.environ.get("PYTEST_XDIST_WORKER"):
    os.environ.setdefault("KINEGEN_JOBS", "1")

import kinegen  # noqa: E402
from kinegen.kind import builtin_names  # noqa: E402

# puma560_poe is puma560 in screw form: tests/screws checks the two agree to 1e-12 in fk, Jacobians and
# dynamics, so the generic per-robot tests run on puma560 alone (tools/regenerate still covers both)
SAME_AS = {"puma560_poe": "puma560"}
BUILTINS = [name for name in builtin_names("serial") if name not in SAME_AS]


@pytest.fixture(scope="session")
def rng():
    return np.random.default_rng(20261212)


@pytest.fixture(params=BUILTINS)
def robot(request):
    return kinegen.robot(request.param)

