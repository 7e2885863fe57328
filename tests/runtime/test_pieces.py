"""Per-kernel pieces: cached one by one, derived in forked workers with the same bytes as in one
process, compiled as translation units of their own; ``import kinegen`` stays light."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import kinegen
from kinegen import workers
from kinegen.kind import kind_of, parse_robot
from kinegen.pipeline import generate
from kinegen.model import numeric_chain
from kinegen.reference import dynamics as rdyn, kinematics as ref
from kinegen.timing import Recorder

TWO_LINK = """
name = "twolink{tag}"
description = "a planar 2R arm for the piece tests"
convention = "standard"
gravity = [0.0, -9.81, 0.0]

[[joints]]
type = "R"
alpha = 0
d = 0
a = {a1}
mass = {m1}
com = [-0.5, 0, 0]
inertia = [0.01, 0.02, 0.03, 0, 0, 0]

[[joints]]
type = "R"
alpha = 0
d = 0
a = 0.7
mass = 2.0
com = [-0.35, 0, 0]
inertia = [0.01, 0.02, 0.04, 0, 0, 0]
"""


def arm(tag: str, a1: float = 1.0, m1: float = 3.0):
    """A robot no other test derived (its own fingerprint), so its kernels are derived here."""
    return parse_robot(TWO_LINK.format(tag=tag, a1=a1, m1=m1), source=f"<{tag}>")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("KINEGEN_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def derived_rows(rec: Recorder) -> set[str]:
    return {row for row in rec.rows if "derive" in rec.seconds[row]}


def test_workers_give_the_bytes_of_one_process(cache, monkeypatch):
    monkeypatch.setattr(workers, "usable_cores", lambda: 2)
    parallel = generate(arm("par", a1=1.1))
    monkeypatch.setenv("KINEGEN_CACHE", str(cache / "serial"))
    monkeypatch.setattr(workers, "usable_cores", lambda: 1)
    serial = generate(arm("par", a1=1.1))
    assert parallel.files == serial.files
    assert [k.name for k in parallel.kernels] == kind_of(arm("par", a1=1.1)).selection(arm("par", a1=1.1))


def test_kernels_derived_by_workers_join_this_process_memo(cache, monkeypatch):
    monkeypatch.setattr(workers, "usable_cores", lambda: 2)
    robot = arm("memo", a1=1.2)
    generate(robot, kernels=["fk", "jacobian", "rnea"])
    with Recorder() as rec:
        kernel = kind_of(robot).derive(robot, "rnea")
    assert derived_rows(rec) == set() and kernel.name == "rnea"


def test_parallel_map_keeps_order_and_runs_in_children(monkeypatch):
    import os
    out = workers.parallel_map(lambda x: (x * x, os.getpid()), list(range(6)), jobs=2)
    assert [v for v, _ in out] == [x * x for x in range(6)]
    assert os.getpid() not in {pid for _, pid in out}
    assert workers.parallel_map(lambda x: x + 1, [1, 2, 3], jobs=1) == [2, 3, 4]


def test_adding_a_kernel_derives_only_that_one(cache):
    robot = arm("add")
    kinegen.load(robot, kernels=["fk"])
    with Recorder() as rec:
        k = kinegen.load(robot, kernels=["fk", "jacobian"])
    assert derived_rows(rec) == {"jacobian"}
    q, h = np.array([0.3, -0.4]), 1e-6
    fd = [(ref.fk(numeric_chain(robot), q + h * e)[:3, 3] - ref.fk(numeric_chain(robot), q - h * e)[:3, 3]) / (2 * h)
          for e in np.eye(2)]
    np.testing.assert_allclose(k.jacobian(q)[:3], np.array(fd).T, rtol=1e-8, atol=1e-8)
    assert len(list((cache / "kernels").glob("twolinkadd-*.json"))) == 2


def test_a_new_mass_keeps_the_kinematic_kernels(cache):
    kinegen.load(arm("mass", m1=3.0), kernels=["fk", "rnea"])
    heavier = arm("mass", m1=5.0)
    with Recorder() as rec:
        k = kinegen.load(heavier, kernels=["fk", "rnea"])
    assert derived_rows(rec) == {"rnea"}  # fk came from the per-kernel cache
    q, qd, qdd = np.array([0.2, 0.5]), np.array([0.1, -0.3]), np.array([0.4, 0.2])
    c = numeric_chain(heavier)
    expected = rdyn.rnea(c, c.masses, c.inertias, q, qd, qdd, [0.0, -9.81, 0.0])
    np.testing.assert_allclose(k.rnea(q, qd, qdd), expected, rtol=1e-10, atol=1e-12)


def test_units_compile_once_each(cache):
    robot = arm("units", a1=0.9)
    kinegen.load(robot, kernels=["fk", "jacobian"])
    objects = set((cache / "objects").glob("*.o"))
    assert len(objects) == 2  # one translation unit per kernel
    k = kinegen.load(robot, kernels=["fk", "jacobian", "mass_matrix"])
    assert len(set((cache / "objects").glob("*.o")) - objects) == 1  # only the new kernel was compiled
    q = np.array([0.7, 0.1])
    np.testing.assert_allclose(k.fk(q), ref.fk(numeric_chain(robot), q), rtol=1e-12, atol=1e-12)


def test_a_failing_worker_raises_the_error_here(cache, monkeypatch):
    from kinegen.errors import KinegenError
    robot = arm("fails", a1=1.3)
    kind = kind_of(robot)

    def broken(robot, numeric):
        raise KinegenError("this derivation is broken on purpose")

    monkeypatch.setitem(kind.derivations, "jacobian", broken)
    monkeypatch.setattr(workers, "usable_cores", lambda: 2)
    with pytest.raises(KinegenError, match="broken on purpose"):
        generate(robot, kernels=["fk", "jacobian", "link_transforms"])


def test_profile_tool_reports_every_phase(cache, tmp_path):
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
    try:
        import profile_generation
    finally:
        sys.path.pop(0)
    path = tmp_path / "twolinkprofile.toml"  # a robot no other test loaded: derived and compiled here
    path.write_text(TWO_LINK.format(tag="profile", a1=1.4, m1=2.5), encoding="utf-8")
    result = profile_generation.profile(str(path), ["fk", "rnea"], "c", False)
    json.dumps(result)  # plain data, as --json prints it
    assert {"fk", "rnea", "(parse)"} <= set(result["rows"])
    assert {"derive", "cse", "count", "render"} <= set(result["rows"]["rnea"])
    assert sum(r.get("compile", 0.0) for r in result["rows"].values()) > 0
    assert any(line.startswith("rnea ") for line in profile_generation.table(result).splitlines())


def test_import_kinegen_is_light():
    code = ("import sys, kinegen; heavy = [m for m in ('sympy', 'scipy', 'jinja2', 'matplotlib', 'cffi') "
            "if m in sys.modules]; print(','.join(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == ""
    assert callable(kinegen.load) and kinegen.ik.analytic is not None  # the names still resolve


def test_every_module_imports_first():
    """No import order is needed: each subpackage and top-level module of kinegen imports in a fresh
    interpreter state (the kind registry loads the shipped kinds on first use, not on import)."""
    code = """
import importlib, pkgutil, sys
import kinegen
names = sorted(m.name for m in pkgutil.iter_modules(kinegen.__path__, "kinegen.") if m.name != "kinegen.__main__")
failed = []
for name in names:
    for loaded in [m for m in sys.modules if m == "kinegen" or m.startswith("kinegen.")]:
        del sys.modules[loaded]
    try:
        importlib.import_module(name)
    except Exception as exc:
        failed.append(f"{name}: {type(exc).__name__}: {exc}")
print("\\n".join(failed))
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == ""
