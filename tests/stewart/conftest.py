"""Fixtures of the Gough–Stewart tests: the built-in TSSM and its kernels on both backends."""
from __future__ import annotations

import pytest

import kinegen


@pytest.fixture(scope="session")
def tssm():
    return kinegen.robot("tssm_merlet")


@pytest.fixture(scope="session")
def tssm_c(tssm):
    return kinegen.stewart.load(tssm, "c")


@pytest.fixture(scope="session")
def tssm_numpy(tssm):
    return kinegen.stewart.load(tssm, "numpy")
