"""generated/ is the committed output; generation is byte-for-byte deterministic."""
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import kinegen
from kinegen.kind import builtin_names, kind_of
from kinegen.pipeline import generate

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name", builtin_names())
def test_committed_output_matches_generation(name):
    bundle = generate(kinegen.robot(name))
    folder = ROOT / "generated" / name
    assert sorted(p.name for p in folder.iterdir()) == sorted(bundle.files)
    for fname, text in bundle.files.items():
        assert (folder / fname).read_text(encoding="utf-8") == text, f"{fname}: run tools/regenerate"


def test_regenerate_check_passes():
    proc = subprocess.run([sys.executable, str(ROOT / "tools" / "regenerate"), "--check"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_generation_is_independent_of_hash_seed_and_order():
    code = ("import sys, hashlib, kinegen; from kinegen.pipeline import generate\n"
            "names = sys.argv[1:]\n"
            "for n in names: b = generate(kinegen.robot(n)); "
            "print(n, hashlib.sha256(''.join(b.files[f] for f in sorted(b.files)).encode()).hexdigest())")
    outputs = []
    for seed, names in (("1", ["puma560", "planar2r"]), ("987", ["planar2r", "puma560"])):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        proc = subprocess.run([sys.executable, "-c", code, *names], capture_output=True, text=True, env=env)
        assert proc.returncode == 0, proc.stderr
        outputs.append(sorted(proc.stdout.splitlines()))
    assert outputs[0] == outputs[1]


def test_headers_name_robot_options_version_and_counts():
    bundle = generate(kinegen.robot("puma560"))
    fk = kinegen.count("puma560", "fk")
    for fname, text in bundle.files.items():
        lines = text.splitlines()
        head = "\n".join(lines[:next(i for i, line in enumerate(lines) if "Shapes:" in line)])
        assert "robot 'puma560'" in head and f"kinegen {kinegen.__version__}" in head
        assert "symbolic parameters" in head
        assert re.search(rf"puma560_fk +{re.escape(str(fk))}", head), fname
        robot = kinegen.robot("puma560")
        for quantity in kind_of(robot).selection(robot):  # the default set: optional kernels are built on request
            assert f"puma560_{quantity} " in head
    numeric = generate(kinegen.robot("puma560"), numeric=True, kernels=["fk"])
    assert "Options: numeric" in numeric.c_source


def test_templates_and_robots_ship_with_the_package():
    from kinegen.emit.render import template_dir
    assert (template_dir() / "c" / "kernels.c.j2").is_file()
    assert (template_dir() / "numpy" / "kernels.py.j2").is_file()


def test_every_subpackage_is_listed_for_the_wheel():
    """pyproject.toml lists packages by name: a new subpackage missing there breaks `pip install .`."""
    import tomllib
    root = Path(__file__).resolve().parents[1]
    listed = set(tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    src = root / "src" / "kinegen"
    found = {"kinegen"} | {"kinegen." + ".".join(p.parent.relative_to(src).parts)
                           for p in src.rglob("__init__.py") if p.parent != src}
    assert found <= listed, sorted(found - listed)
