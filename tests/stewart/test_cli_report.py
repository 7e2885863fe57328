"""The platform through the CLI (show, generate, build, ops, demo) and Merlet's Table III."""
import json

import numpy as np

from kinegen.cli import main
from kinegen.report import merlet


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_generate_build_ops_show(capsys, tmp_path):
    code, out, _ = run(capsys, "list")
    assert code == 0 and "| tssm_merlet    | 6   | gough-stewart" in out
    code, out, _ = run(capsys, "show", "tssm_merlet")
    assert code == 0 and "3-6 (TSSM)" in out and "[12.76, 3.9, 0]" in out and "[4.822, -5.480722, 0]" in out
    code, out, _ = run(capsys, "generate", "tssm_merlet", "--out", str(tmp_path))
    assert code == 0 and sorted(p.name for p in tmp_path.iterdir()) == [
        "tssm_merlet.c", "tssm_merlet.h", "tssm_merlet_numpy.py"]
    header = (tmp_path / "tssm_merlet.h").read_text()
    assert "int tssm_merlet_newton(const double *rho" in header and "tssm_merlet_inverse_jacobian_batch" in header
    code, out, _ = run(capsys, "build", "tssm_merlet")
    assert code == 0 and "built tssm_merlet (inverse_kinematics, inverse_jacobian" in out
    code, out, _ = run(capsys, "ops", "tssm_merlet", "--format", "json")
    data = json.loads(out)
    assert data["numeric"] is True and data["kernels"]["inverse_kinematics"]["mul"] == 23


def test_cli_demo_solves_by_every_method(capsys, tmp_path):
    code, out, _ = run(capsys, "demo", "tssm_merlet", "--out", str(tmp_path))
    assert code == 0
    for method in ("newton ", "newton-constant", "euler-constant", "reduced"):
        assert f"  {method}" in out
    assert "all assembly modes (4 real, 2 above the base)" in out


def test_table_three_pattern():
    """Method 2 (euler-constant) and 3 (reduced) fail on tests 4 and 5 and converge on 0-3, as in
    the paper; Reboulet's scheme and Newton converge everywhere; "all" finds every real pose."""
    data = merlet.compute(repeat=0)
    conv = {m: [t["methods"][m]["converged"] for t in data["tests"]] for m in merlet.METHODS}
    assert conv["newton"] == conv["newton-constant"] == conv["all"] == [True] * 6
    assert conv["euler-constant"] == conv["reduced"] == [True] * 4 + [False] * 2
    t0 = data["tests"][0]["methods"]["all"]
    assert (t0["modes"], t0["above_base"]) == (4, 2)
    # the reduced scheme is exact where the estimated orientation is (tests 1, 3), as the paper says
    assert data["tests"][1]["methods"]["reduced"]["iterations"] == 0
    assert data["tests"][0]["methods"]["reduced"]["iterations"] >= 1
    text = merlet.markdown(data)
    assert "| euler-constant" in text and "227 ms" in text and "4 real assembly modes" in text
    # the reduced scheme as printed: Eq. 11 singular at every estimate that is not tilted (tests 1, 3-5),
    # and the tilted estimates of tests 0 and 2 wander off, never converging
    printed = [t["methods"]["reduced-as-printed"] for t in data["tests"]]
    assert not any(e["converged"] for e in printed)
    for n in (1, 3, 4, 5):
        assert printed[n]["iterations"] == 0 and "Eq. 11 is singular at iteration 0" in printed[n]["reason"]
    for n in (0, 2):  # where it wanders to depends on the last bits (33 or 61 steps, or the limit)
        assert printed[n]["iterations"] > 1
        assert "Eq. 11 is ill-conditioned" in printed[n]["reason"] or "iteration limit" in printed[n]["reason"]
    assert "| as printed: it" in text and "Eq. 11 is singular at iteration 0 (plates parallel)" in text
    for t in data["tests"]:
        for m in ("newton", "newton-constant"):
            assert t["methods"][m]["residual"] < 0.01 and np.isfinite(t["methods"][m]["error"])


def test_serial_only_entry_points_refuse_other_kinds(capsys):
    import pytest

    import kinegen
    from kinegen.errors import UnknownQuantityError
    for name in ("tssm_merlet", "planar3rrr"):
        with pytest.raises(UnknownQuantityError, match=f"kinegen ops {name}"):
            kinegen.count(name, "fk")
        assert main(["plan", name, "--from", "0", "0", "0", "0", "0", "0", "--to", "0", "0", "0", "0", "0", "0"]) == 2
        assert "takes serial robots" in capsys.readouterr().err
        assert main(["export", name]) == 2
