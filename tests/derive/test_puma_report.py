"""The PUMA 560 report's printed M06 (seed 004, Section 1.4) against kinegen's T_6 of puma560_report."""
import sympy as sp

import kinegen
from kinegen.derive.simplify import compact


def test_printed_m06_entries_are_kinegens_closed_form():
    r = kinegen.robot("puma560_report")
    T6 = kinegen.closed_form(r, "link_transforms")[20:24, :]
    q1, q2, q3, q4, q5, q6 = r.q
    h, l2, b3, l3, l4, _ = r.param_symbols
    c, s = sp.cos, sp.sin
    c23, s23 = c(q2 + q3), s(q2 + q3)
    a = s(q1) * s(q4) + c(q1) * c(q4) * c23
    b = c(q1) * s(q4) - s(q1) * c(q4) * c23
    p = s(q5) * c23 - c(q4) * c(q5) * s23
    e = s(q1) * c(q4) - c(q1) * s(q4) * c23
    f = c(q1) * c(q4) + s(q1) * s(q4) * c23
    printed = {  # as printed (the stray closing braces of m13 and m23 dropped)
        (0, 0): c(q6) * (c(q5) * a + c(q1) * s(q5) * s23) + s(q6) * e,
        (1, 0): -c(q6) * (c(q5) * b - s(q1) * s(q5) * s23) - s(q6) * f,
        (2, 0): c(q6) * p + s(q6) * s(q4) * s23,
        (0, 1): -s(q6) * (c(q5) * a + c(q1) * s(q5) * s23) + c(q6) * e,
        (1, 1): s(q6) * (c(q5) * b - s(q1) * s(q5) * s23) - c(q6) * f,
        (2, 1): -s(q6) * p + c(q6) * s(q4) * s23,
        (0, 2): s(q5) * a - c(q1) * c(q5) * s23,
        (1, 2): -s(q5) * b - s(q1) * c(q5) * s23,
        (2, 2): -c(q5) * c23 - c(q4) * s(q5) * s23,
        (0, 3): l2 * c(q1) * c(q2) - l3 * s(q1) - l4 * c(q1) * s23 + b3 * c(q1) * c23,
        (1, 3): l2 * s(q1) * c(q2) + l3 * c(q1) - l4 * s(q1) * s23 + b3 * s(q1) * c23,
        (2, 3): h - l4 * c23 - l2 * s(q2) - b3 * s23,
    }
    for (i, j), entry in printed.items():
        assert compact(T6[i, j] - entry) == 0, (i + 1, j + 1)
    assert list(T6[3, :]) == [0, 0, 0, 1]
