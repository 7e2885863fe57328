"""The computations of Rosa & Paul's Section 6 on generic chains, as kernels to be counted.

A generic chain has joint types, points of interest per link, and matrices whose entries are
independent symbols except for the structural zeros and ones of each case, so that counting a
kernel counts exactly what the paper's method computes (no common-subexpression elimination, which
the paper does not use):

* position, Table 1: Case 1 dense 4x4 products; Case 2 the fourth row [0 0 0 1] known; Case 3A
  also A31 = 0, left to right; 3B the chain split in halves (Renaud); 3C split in pairs;
* Method I (dense, Eqs. 91, 36A, 38, 39, 54, 55, 63 with full 4x4 arithmetic) and Method II (zeros,
  the fourth row and the skew symmetry of Q*, D, Qdot*, Ddot exploited through dual vectors).

The grounded frame T_0 is the identity in both methods (so Q*_1 = Q_1 costs nothing).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from itertools import count

import sympy as sp

from ..ir import Builder, Kernel, Tensor
from ..ir.passes import propagate_copies, remove_dead
from ..opcount import OpCount, count_kernel
from .spatial import skew4

CASES = ("1", "2", "3A", "3B", "3C", "3D")
PHASES = ("P", "V", "A")
METHODS = ("I", "II")


@dataclass(frozen=True)
class GenericChain:
    """Joint types base to tip and points of interest per link (links 1..N)."""
    types: tuple[str, ...]
    points: tuple[int, ...]

    @property
    def n(self) -> int:
        return len(self.types)

    @property
    def pnc(self) -> int:
        """Number of non-grounded prismatic joints."""
        return sum(t == "P" for t in self.types[1:])

    @property
    def grounded_revolute(self) -> int:
        return int(self.types[0] == "R")


class _Symbols:
    def __init__(self):
        self._n = count()

    def matrix(self, rows: int, cols: int, structure: str = "dense") -> sp.Matrix:
        """Generic matrix; structure 'dense', 'row4' (last row 0 0 0 1) or 'a31' (also entry (3,1) = 0)."""
        m = sp.Matrix(rows, cols, lambda i, j: sp.Symbol(f"g{next(self._n)}", real=True))
        if structure in ("row4", "a31"):
            m[3, :] = sp.Matrix([[0, 0, 0, 1]])
        if structure == "a31":
            m[2, 0] = 0
        return m

    def scalar(self) -> sp.Symbol:
        return sp.Symbol(f"g{next(self._n)}", real=True)


def _mul(b: Builder, x: sp.Matrix, y: sp.Matrix) -> sp.Matrix:
    return (x * y).applyfunc(b.let)


def _finish(b: Builder, values: list[sp.Expr]) -> OpCount:
    k = Kernel("generic", (), (Tensor("out", (len(values),), tuple(values)),), tuple(b.assignments))
    return count_kernel(remove_dead(propagate_copies(k)))


@lru_cache(maxsize=None)
def position_case(chain: GenericChain, case: str, target: str = "all") -> OpCount:
    """Operations for T_1 … T_N (``target='all'``) or T_N alone (``'last'``) by a case of Table 1.

    Cases 3B (halves, Renaud) and 3C (pairs) multiply the A's of each group among themselves first;
    with ``'all'`` every intermediate T_k is then one more product T_(group start) P. Case 3D (right
    to left) gives T_N only."""
    g, b = _Symbols(), Builder()
    structure = {"1": "dense", "2": "row4"}.get(case, "a31")
    A = [g.matrix(4, 4, structure) for _ in chain.types]
    n = chain.n
    if case == "3D":
        if target != "last":
            raise ValueError("case 3D (right to left) gives T_N only")
        t = A[-1]
        for a in reversed(A[:-1]):
            t = _mul(b, a, t)
        return _finish(b, list(t))
    T: list[sp.Matrix] = []
    if case in ("1", "2", "3A"):
        for a in A:
            T.append(a if not T else _mul(b, T[-1], a))
    else:
        groups = [list(range(0, (n + 1) // 2)), list(range((n + 1) // 2, n))] if case == "3B" \
            else [list(range(i, min(i + 2, n))) for i in range(0, n, 2)]
        previous = None
        for group in (g_ for g_ in groups if g_):
            part = None
            for i in group:
                part = A[i] if part is None else _mul(b, part, A[i])
                if target == "all" or i == group[-1]:
                    T.append(part if previous is None else _mul(b, previous, part))
            previous = T[-1]
    return _finish(b, [e for t in (T if target == "all" else T[-1:]) for e in t])


class _Method:
    """State of one method on one generic chain while the phases are built in order."""

    def __init__(self, chain: GenericChain, method: str):
        self.chain, self.method = chain, method
        self.g, self.b = _Symbols(), Builder()
        self.outputs: dict[str, list[sp.Expr]] = {p: [] for p in PHASES}

    def dense(self) -> bool:
        return self.method == "I"

    def position(self):
        c, g, b = self.chain, self.g, self.b
        A = [g.matrix(4, 4, "dense" if self.dense() else "a31") for _ in c.types]
        self.T = [sp.eye(4)]
        for a in A:
            self.T.append(a if len(self.T) == 1 else _mul(b, self.T[-1], a))
        self.X = {}
        for m in range(1, c.n + 1):
            for j in range(c.points[m - 1]):
                x = g.matrix(4, 1) if self.dense() else sp.Matrix([g.scalar(), g.scalar(), g.scalar(), 1])
                self.X[m, j] = _mul(b, self.T[m], x)
                self.outputs["P"] += list(self.X[m, j])
        self.outputs["P"] += [e for t in self.T[1:] for e in t]

    def velocity(self):
        c, g, b = self.chain, self.g, self.b
        self.qd = [g.scalar() for _ in c.types]
        let = lambda v: v.applyfunc(b.let)
        self.Qs, self.D = [], [sp.zeros(4, 4)]  # Method I: 4x4 matrices
        self.stars, self.DV = [], [(sp.zeros(3, 1), sp.zeros(3, 1))]  # Method II: (w, t), (omega, d)
        for k in range(1, c.n + 1):
            prev = self.T[k - 1]
            if self.dense():
                qs = g.matrix(4, 4) if k == 1 else _mul(b, _mul(b, prev, g.matrix(4, 4)), g.matrix(4, 4))
                self.Qs.append(qs)  # T Q T^-1 (Eq. 36A); T_0 = I so Q*_1 = Q_1
                self.D.append(let(self.D[-1] + qs * self.qd[k - 1]))
            else:
                z, p = prev[:3, 2], prev[:3, 3]
                w, t = (z, let(p.cross(z))) if c.types[k - 1] == "R" else (sp.zeros(3, 1), z)
                self.stars.append((w, t))
                om, d = self.DV[-1]
                self.DV.append((let(om + w * self.qd[k - 1]), let(d + t * self.qd[k - 1])))
        self.V = {}
        for (m, j), x in self.X.items():
            if self.dense():
                self.V[m, j] = _mul(b, self.D[m], x)
            else:
                om, d = self.DV[m]
                self.V[m, j] = let(om.cross(x[:3, :]) + d)
            self.outputs["V"] += list(self.V[m, j])
        self.outputs["V"] += [e for d in self.D[1:] for e in d] + [e for om, d in self.DV[1:] for e in om.col_join(d)]

    def acceleration(self):
        c, g, b = self.chain, self.g, self.b
        qdd = [g.scalar() for _ in c.types]
        let = lambda v: v.applyfunc(b.let)
        self.Dd, self.DA = [sp.zeros(4, 4)], [(sp.zeros(3, 1), sp.zeros(3, 1))]
        for k in range(1, c.n + 1):
            if self.dense():
                qs, d = self.Qs[k - 1], self.D[k - 1]
                qsd = let(_mul(b, d, qs) - _mul(b, qs, d))  # Eq. 63
                self.Dd.append(let(self.Dd[-1] + qsd * self.qd[k - 1] + qs * qdd[k - 1]))  # Eq. 55
            else:
                (w, t), (om, d), (al, e) = self.stars[k - 1], self.DV[k - 1], self.DA[-1]
                u, s = let(om.cross(w)), let(om.cross(t) - w.cross(d))  # dual and translation of Qdot*
                self.DA.append((let(al + u * self.qd[k - 1] + w * qdd[k - 1]),
                                let(e + s * self.qd[k - 1] + t * qdd[k - 1])))
        for (m, j), x in self.X.items():
            if self.dense():
                a = let(_mul(b, self.Dd[m], x) + _mul(b, self.D[m], self.V[m, j]))
            else:
                (al, e), (om, _) = self.DA[m], self.DV[m]
                a = let(al.cross(x[:3, :]) + e + om.cross(self.V[m, j]))
            self.outputs["A"] += list(a)
        self.outputs["A"] += [e for d in self.Dd[1:] for e in d] + [e for al, e2 in self.DA[1:] for e in al.col_join(e2)]


@lru_cache(maxsize=None)
def method_counts(chain: GenericChain, method: str) -> dict[str, OpCount]:
    """Incremental operation counts of position, velocity and acceleration by one method."""
    state = _Method(chain, method)
    totals = {}
    for phase, step in zip(PHASES, (state.position, state.velocity, state.acceleration)):
        step()
        values = [e for p in PHASES[:PHASES.index(phase) + 1] for e in state.outputs[p]]
        totals[phase] = _finish(_copy(state.b), values)
    return {"P": totals["P"], "V": _minus(totals["V"], totals["P"]), "A": _minus(totals["A"], totals["V"])}


def star_matrix_count(method: str) -> OpCount:
    """One revolute Q*_k from a general T_{k-1}: two dense 4x4 products (I) or t = p x z (II)."""
    g, b = _Symbols(), Builder()
    if method == "I":
        t = g.matrix(4, 4)
        qs = _mul(b, _mul(b, t, g.matrix(4, 4)), g.matrix(4, 4))
    else:
        t = g.matrix(4, 4, "row4")
        qs = skew4(t[:3, 2], t[:3, 3].cross(t[:3, 2]).applyfunc(b.let))
    return _finish(b, list(qs))


def star_rate_count(part: str = "dual") -> OpCount:
    """Method II Qdot*_k of a revolute: its dual vector omega x w ('dual') or the whole matrix."""
    g, b = _Symbols(), Builder()
    om, w, t, d = (sp.Matrix([g.scalar() for _ in range(3)]) for _ in range(4))
    dual = om.cross(w).applyfunc(b.let)
    values = list(dual) if part == "dual" else list(skew4(dual, (om.cross(t) - w.cross(d)).applyfunc(b.let)))
    return _finish(b, values)


def _copy(b: Builder) -> Builder:
    out = Builder()
    out.assignments = list(b.assignments)
    return out


def _minus(a: OpCount, b: OpCount) -> OpCount:
    return OpCount(*(x - y for x, y in zip(a.astuple(), b.astuple())))


# -- fitted formulas --------------------------------------------------------------------------------
FEATURES = ("1", "N", "S", "PNC", "dGR", "n1", "dGR*n1")
FEATURE_TEXT = {"1": "", "N": "N", "S": "Σn_k", "PNC": "PNC", "dGR": "δGR", "n1": "n_1", "dGR*n1": "δGR·n_1"}


def features(chain: GenericChain) -> dict[str, int]:
    return {"1": 1, "N": chain.n, "S": sum(chain.points), "PNC": chain.pnc, "dGR": chain.grounded_revolute,
            "n1": chain.points[0], "dGR*n1": chain.grounded_revolute * chain.points[0]}


def sample_chains(seed: int = 1986, per_length: int = 8) -> list[GenericChain]:
    """Chains of 2..6 joints, random R/P joints (joint 2 revolute) and 0-2 points per link."""
    import random
    rnd = random.Random(seed)
    out = []
    for n in range(2, 7):
        for _ in range(per_length):
            types = [rnd.choice("RRP") for _ in range(n)]
            types[1] = "R"
            out.append(GenericChain(tuple(types), tuple(rnd.choice((0, 1, 1, 2)) for _ in range(n))))
    return out


def fit_formula(chains: list[GenericChain], values: list[int]) -> dict[str, int]:
    """Exact integer coefficients of ``values`` over FEATURES; raises if no exact fit exists."""
    a = sp.Matrix([[features(c)[f] for f in FEATURES] for c in chains])
    y = sp.Matrix(values)
    keep = [j for j in range(a.cols) if a[:, j].norm() != 0]
    a = a[:, keep]
    solution = (a.T * a).LUsolve(a.T * y)
    if not (a * solution - y).is_zero_matrix or any(not x.is_Integer for x in solution):
        raise ArithmeticError("operation counts are not an exact integer formula of " + ", ".join(FEATURES))
    coeffs = dict.fromkeys(FEATURES, 0)
    for j, x in zip(keep, solution):
        coeffs[FEATURES[j]] = int(x)
    return coeffs


def formula_text(coeffs: dict[str, int]) -> str:
    terms = []
    for f in FEATURES[1:] + FEATURES[:1]:
        c = coeffs[f]
        if c == 0:
            continue
        name = FEATURE_TEXT[f]
        mag = str(abs(c)) if (abs(c) != 1 or not name) else ""
        terms.append(("− " if c < 0 else "+ ") + (f"{mag} {name}".strip() if name else mag))
    text = " ".join(terms) or "0"
    return text[2:] if text.startswith("+ ") else "−" + text[2:]


# -- the actual robot -------------------------------------------------------------------------------
def robot_phase_counts(robot, numeric: bool = False, cse: bool = True) -> dict[str, OpCount]:
    """Incremental counts of position, velocity and acceleration of every link and of one point of
    interest per link (its centre of mass) for the robot itself: its zeros and ones, parallel-axis
    angle sums and (``cse``) common subexpressions exploited, phases fused as one computation."""
    from ..ir import optimize
    from ..model.types import joint_symbols
    from . import star
    c = star.Chain(robot, numeric)
    qd, qdd = joint_symbols("qd", robot.dof), joint_symbols("qdd", robot.dof)
    ins = star.rate_inputs(robot, numeric, "qd", "qdd")
    pts = [c.global_point(n, c.com(n)) for n in range(1, c.n + 1)]
    outputs = {"P": [e for t in c.T[1:] for e in t[:3, :]] + [e for x in pts for e in x]}
    vel = star.velocity_recursion(c, qd)
    acc = star.acceleration_recursion(c, vel, qd, qdd)
    motion = [star.point_motion(c, vel, acc, n, pts[n - 1], True) for n in range(1, c.n + 1)]
    outputs["V"] = [e for om, d in vel for e in list(om) + list(d)] + [e for v, _ in motion for e in v]
    outputs["A"] = [e for al, ee in acc for e in list(al) + list(ee)] + [e for _, a in motion for e in a]
    totals = {}
    for i, phase in enumerate(PHASES):
        values = [e for p in PHASES[:i + 1] for e in outputs[p]]
        k = Kernel("phases", ins, (Tensor("out", (len(values),), tuple(values)),), tuple(c.b.assignments))
        k = optimize(k) if cse else remove_dead(propagate_copies(k))
        totals[phase] = count_kernel(k)
    return {"P": totals["P"], "V": _minus(totals["V"], totals["P"]), "A": _minus(totals["A"], totals["V"])}


def evaluate(coeffs: dict[str, int], chain: GenericChain) -> int:
    f = features(chain)
    return sum(c * f[k] for k, c in coeffs.items())
