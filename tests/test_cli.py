import json
import subprocess
import sys

import pytest

from kinegen.cli import main
from kinegen.pipeline import generate
import kinegen


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_list(capsys):
    code, out, _ = run(capsys, "list")
    assert code == 0
    for name in ("puma560", "puma560_report", "handbook6r", "planar2r"):
        assert f"| {name}" in out
    assert "| 6   | standard" in out


def test_show(capsys):
    code, out, _ = run(capsys, "show", "puma560")
    assert code == 0 and "DH table" in out and "17.4" in out and "gear_ratio" in out
    assert "| 3     | R    | -pi/2 | a3" in out


def test_generate_writes_bundle(capsys, tmp_path):
    code, out, _ = run(capsys, "generate", "planar2r", "--out", str(tmp_path / "g"))
    assert code == 0
    files = sorted(p.name for p in (tmp_path / "g").iterdir())
    assert files == ["planar2r.c", "planar2r.h", "planar2r_numpy.py"]
    assert (tmp_path / "g" / "planar2r.c").read_text() == generate(kinegen.robot("planar2r")).c_source


def test_build_prints_cache_entry(capsys):
    code, out, _ = run(capsys, "build", "planar2r")
    assert code == 0 and "built planar2r" in out and "cache root" in out


def test_ops_markdown_and_json(capsys):
    code, out, _ = run(capsys, "ops", "puma560")
    assert code == 0 and "| puma560_fk " in out and "Mu+Ad" in out
    code, out, _ = run(capsys, "ops", "puma560", "--format", "json")
    data = json.loads(out)
    assert data["kernels"]["fk"]["flops"] == kinegen.count("puma560", "fk").flops
    assert set(data["kernels"]["fk"]) == {"mul", "add", "div", "sqrt", "trig", "flops"}


def test_demo_runs_the_main_job(capsys, tmp_path):
    code, out, _ = run(capsys, "demo", "puma560", "--out", str(tmp_path / "d"))
    assert code == 0 and "wrote" in out and "built into" in out and "fk(q)" in out


def test_errors_are_one_line_not_tracebacks(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[[joints]]\ntype = "Z"\nalpha = 0\na = 0\nd = 0\n')
    code, out, err = run(capsys, "show", str(bad))
    assert code == 2 and "joint 1" in err and "field 'type'" in err and "Traceback" not in err
    code, _, err = run(capsys, "ops", "nosuchrobot")
    assert code == 2 and "no built-in robot" in err


def test_python_dash_m_entry_point():
    proc = subprocess.run([sys.executable, "-m", "kinegen", "--version"], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stdout.startswith("kinegen ")


@pytest.mark.parametrize("argv, where", [
    (["generate", "planar2r", "--out", "{file}"], "{file}"),
    (["generate", "planar2r", "--out", "{file}/sub"], "{file}/sub"),
    (["generate", "planar2r", "--out", "/dev/null/g"], "/dev/null/g"),
    (["export", "planar2r", "--out", "{file}/x.urdf"], "{file}"),
    (["export", "planar2r", "--out", "{tmp}"], "{tmp}"),
    (["export", "planar2r", "--out", "/proc/kinegen-test.urdf"], "/proc"),
    (["demo", "planar2r", "--out", "{file}"], "{file}"),
])
def test_unwritable_out_is_one_line_naming_the_path(capsys, tmp_path, argv, where):
    blocker = tmp_path / "file"  # a regular file: no path under it can be written, by root either
    blocker.write_text("in the way")
    fill = lambda text: text.format(file=blocker, tmp=tmp_path)
    code, _, err = run(capsys, *map(fill, argv))
    assert code == 2 and err.startswith("kinegen: error: ") and err.count("\n") == 1, err
    assert fill(where) in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"] and blocker.read_text() == "in the way"


@pytest.mark.parametrize("option", ["--out", "--csv"])
def test_plot_to_an_unwritable_place_is_one_line(capsys, tmp_path, option):
    pytest.importorskip("matplotlib")
    blocker = tmp_path / "file"
    blocker.write_text("in the way")
    paths = {"--out": str(tmp_path / "fig.png"), "--csv": None}
    paths[option] = str(blocker / ("x.png" if option == "--out" else "x.csv"))
    argv = ["plot", "planar3rrr", "--samples", "5", "--out", paths["--out"]]
    if paths["--csv"]:
        argv += ["--csv", paths["--csv"]]
    code, _, err = run(capsys, *argv)
    assert code == 2 and err.count("\n") == 1 and str(blocker) in err and "Traceback" not in err
