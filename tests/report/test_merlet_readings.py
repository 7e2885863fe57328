"""Merlet 1993 Tables II–III (issue #20): the second reading of Table II printed beside the chosen
one, and where Eq. 11 (the paper's reduced scheme: x, y, z from three differences of squared leg
lengths) is singular."""
import numpy as np
import pytest

from kinegen.report import merlet


@pytest.fixture(scope="module")
def data():
    return merlet.compute(repeat=0)


def test_second_reading_gives_method_2_the_papers_iterations_but_no_dashes(data):
    second = data["second_reading"]
    euler = [r["methods"]["euler-constant"] for r in second]
    assert [e["iterations"] for e in euler[:4]] == [2, 3, 1, 3] and all(e["converged"] for e in euler)
    assert merlet.PAPER_DASHES["euler-constant"] == (False,) * 4 + (True, True)
    chosen = [r["methods"]["euler-constant"]["converged"] for r in data["tests"]]
    assert chosen == [True] * 4 + [False, False]  # the chosen reading has the paper's dashes
    text = merlet.markdown(data)
    assert "Second reading of Table II" in text and "ok ok ok ok — —" in text


def test_eq_11_is_singular_for_planar_parallel_plates(data):
    cond = data["eq11_condition"]
    assert all(not np.isfinite(c["real"]) for c in cond[:4])  # tests 0-3: plates parallel
    assert all(np.isfinite(c["real"]) and c["real"] < 100 for c in cond[4:])  # the assumed 30° tilt
    assert np.isfinite(cond[0]["estimate"]) and cond[0]["estimate"] > 50  # 0.5° off: ill-conditioned
    assert "singular" in merlet.markdown(data)
