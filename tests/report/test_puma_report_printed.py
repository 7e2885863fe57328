"""Formulas of the PUMA report (seed 004) as printed, evaluated: Eq. (1.10) as extracted,
s6 s5 = −[m12 c1 + m22 s1] s23 + m32 c23, has the wrong sign on its last term (it must be −m32 c23,
as the report's later fraction form s6 = −([m12 c1 + m22 s1] s23 + m32 c23)/s5 has it); the other
wrist equations (1.5)–(1.9) hold as printed. m_ij are the report's own printed entries of R06."""
import numpy as np

c, s = np.cos, np.sin


def printed_r06(q):
    """R06 of the report's Section 1.5, entry by entry as printed."""
    q1, q2, q3, q4, q5, q6 = q
    c23, s23 = c(q2 + q3), s(q2 + q3)
    a = s(q1) * s(q4) + c(q1) * c(q4) * c23
    b = c(q1) * s(q4) - s(q1) * c(q4) * c23
    e = s(q1) * c(q4) - c(q1) * s(q4) * c23
    f = c(q1) * c(q4) + s(q1) * s(q4) * c23
    g = s(q5) * c23 - c(q4) * c(q5) * s23
    m11 = c(q6) * (c(q5) * a + c(q1) * s(q5) * s23) + s(q6) * e
    m21 = -c(q6) * (c(q5) * b - s(q1) * s(q5) * s23) - s(q6) * f
    m31 = c(q6) * g + s(q6) * s(q4) * s23
    m12 = -s(q6) * (c(q5) * a + c(q1) * s(q5) * s23) + c(q6) * e
    m22 = s(q6) * (c(q5) * b - s(q1) * s(q5) * s23) - c(q6) * f
    m32 = -s(q6) * g + c(q6) * s(q4) * s23
    m13 = s(q5) * a - c(q1) * c(q5) * s23
    m23 = -s(q5) * b - s(q1) * c(q5) * s23
    m33 = -c(q5) * c23 - c(q4) * s(q5) * s23
    return np.array([[m11, m12, m13], [m21, m22, m23], [m31, m32, m33]])


def test_eq_1_10_as_printed_has_a_sign_error_and_the_corrected_form_holds():
    rng = np.random.default_rng(4)
    wrong = []
    for q in rng.uniform(-np.pi, np.pi, (50, 6)):
        m = printed_r06(q)
        assert np.abs(m.T @ m - np.eye(3)).max() < 1e-14 and abs(np.linalg.det(m) - 1) < 1e-14
        q1, q23, q4, q5, q6 = q[0], q[1] + q[2], q[3], q[4], q[5]
        k12 = m[0, 1] * c(q1) + m[1, 1] * s(q1)
        assert abs(-(m[0, 2] * c(q1) + m[1, 2] * s(q1)) * s(q23) - m[2, 2] * c(q23) - c(q5)) < 1e-14  # (1.5)
        assert abs((m[0, 2] * c(q1) + m[1, 2] * s(q1)) * c(q23) - m[2, 2] * s(q23) - c(q4) * s(q5)) < 1e-14  # (1.7)
        assert abs(m[0, 2] * s(q1) - m[1, 2] * c(q1) - s(q4) * s(q5)) < 1e-14  # (1.8)
        assert abs((m[0, 0] * c(q1) + m[1, 0] * s(q1)) * s(q23) + m[2, 0] * c(q23) - c(q6) * s(q5)) < 1e-14  # (1.9)
        corrected = -k12 * s(q23) - m[2, 1] * c(q23)
        assert abs(corrected - s(q6) * s(q5)) < 1e-14  # (1.10) with −m32 c23
        wrong.append(abs(-k12 * s(q23) + m[2, 1] * c(q23) - s(q6) * s(q5)))  # (1.10) as printed
    assert np.median(wrong) > 0.05
