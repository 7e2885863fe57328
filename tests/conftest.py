"""Shared fixtures: a private kernel cache for the session, robots, random configurations."""
from __future__ import annotations

import os
import tempfile

import numpy as np
import pytest

_CACHE = tempfile.mkdtemp(prefix="kinegen-test-cache-")
os.environ.setdefault("KINEGEN_CACHE", _CACHE)

import kinegen  # noqa: E402
from kinegen.kind import builtin_names  # noqa: E402

BUILTINS = builtin_names("serial")


@pytest.fixture(scope="session")
def rng():
    return np.random.default_rng(20261212)


@pytest.fixture(params=BUILTINS)
def robot(request):
    return kinegen.robot(request.param)

