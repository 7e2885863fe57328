"""Skew matrices of 3-vectors and of twists, shared by the derivations."""
from __future__ import annotations

import sympy as sp


def skew3(v) -> sp.Matrix:
    """[v]x with [v]x u = v x u."""
    return sp.Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def skew4(w, t) -> sp.Matrix:
    """The 4x4 matrix [[ [w]x, t ], [0, 0]] of a twist (angular part w, translation column t):
    Rosa & Paul's Q* and D matrices are of this form."""
    return sp.Matrix([[0, -w[2], w[1], t[0]], [w[2], 0, -w[0], t[1]], [-w[1], w[0], 0, t[2]], [0, 0, 0, 0]])
