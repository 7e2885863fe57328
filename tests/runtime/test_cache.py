import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import kinegen
from kinegen.runtime import compile as compile_mod, kernels as runtime_kernels
from kinegen.errors import BuildError
from kinegen.pipeline import generate

from helpers import TINY_ARM



def robot_file(tmp_path: Path, tag: str, d: float = 0.2) -> Path:
    path = tmp_path / f"arm{tag}.toml"
    path.write_text(TINY_ARM.format(name=f"cachearm{tag}", d=d))
    return path


def fresh_build(tmp_path, robot):
    bundle = generate(robot)
    return compile_mod.build(robot.name, bundle.c_source, bundle.cdef, tmp_path / "cache")


def test_cache_entry_is_reused_and_keyed_by_source(tmp_path):
    r = kinegen.robot(robot_file(tmp_path, "a"))
    _, entry = fresh_build(tmp_path, r)
    mtime = (entry / "manifest.json").stat().st_mtime_ns
    _, again = fresh_build(tmp_path, r)
    assert again == entry and (entry / "manifest.json").stat().st_mtime_ns == mtime
    other = kinegen.robot(robot_file(tmp_path, "a", d=0.3))
    _, entry2 = fresh_build(tmp_path, other)
    assert entry2 != entry
    assert sorted(p.name for p in entry.iterdir())[-1] == "manifest.json" and len(list(entry.iterdir())) == 2


def test_another_compiler_setting_in_the_same_process_is_another_build(tmp_path, monkeypatch):
    r = kinegen.robot(robot_file(tmp_path, "opt"))
    monkeypatch.setenv("KINEGEN_OPT", "1")
    low = kinegen.load(r, kernels=["fk"])
    monkeypatch.setenv("KINEGEN_OPT", "2")
    other = kinegen.load(r, kernels=["fk"])
    assert other.cache_entry != low.cache_entry  # not the module this process loaded at -O1
    monkeypatch.setenv("KINEGEN_OPT", "1")
    assert kinegen.load(r, kernels=["fk"]).cache_entry == low.cache_entry
    assert runtime_kernels.shared(r, kernels=["fk"]).cache_entry == low.cache_entry
    monkeypatch.setenv("KINEGEN_OPT", "2")
    assert runtime_kernels.shared(r, kernels=["fk"]).cache_entry == other.cache_entry


def test_code_hash_is_the_same_for_a_checkout_and_an_installed_package(tmp_path):
    """tools/ run on a checkout (src/kinegen + templates/) and the installed package (templates inside
    it) read the same cache entries: the code hash does not depend on the layout."""
    import shutil
    from kinegen.cache import code_hash
    from kinegen.emit.templates import template_dir
    package = Path(kinegen.__file__).resolve().parent
    site = tmp_path / "site"
    shutil.copytree(package, site / "kinegen", ignore=shutil.ignore_patterns("__pycache__", "templates"))
    shutil.copytree(template_dir(), site / "kinegen" / "templates")
    out = subprocess.run([sys.executable, "-c", "import kinegen, kinegen.cache as c; print(kinegen.__file__, c.code_hash())"],
                         capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(site)}, cwd=tmp_path)
    where, digest = out.stdout.split()
    assert Path(where).resolve().is_relative_to(site.resolve()), out.stderr
    assert digest == code_hash()


def test_corrupt_cache_entry_is_rebuilt_not_trusted(tmp_path):
    r = kinegen.robot(robot_file(tmp_path, "b"))
    _, entry = fresh_build(tmp_path, r)
    manifest = json.loads((entry / "manifest.json").read_text())
    module = entry / manifest["file"]
    module.unlink()  # a damaged build (a new file: the loaded module's mapping must stay valid)
    module.write_bytes(b"\x7fELF garbage")
    lib, entry2 = fresh_build(tmp_path, r)
    assert entry2 == entry and module.read_bytes() != b"\x7fELF garbage"
    out = np.empty((4, 4))
    lib.lib.cachearmb_fk(lib.ffi.from_buffer(np.zeros(2)), lib.ffi.from_buffer(np.array([0.5])),
                         lib.ffi.from_buffer(out))
    assert out[3, 3] == 1.0
    (entry / "manifest.json").write_text("{not json")
    fresh_build(tmp_path, r)
    assert json.loads((entry / "manifest.json").read_text())["sha256"]


def test_two_processes_building_the_same_kernels_at_once(tmp_path):
    path = robot_file(tmp_path, "c")
    script = textwrap.dedent(f"""
        import numpy as np, kinegen
        k = kinegen.load({str(path)!r})
        print(k.fk(np.array([0.3, 0.1]))[0, 3])
    """)
    env = {**os.environ, "KINEGEN_CACHE": str(tmp_path / "shared")}
    procs = [subprocess.Popen([sys.executable, "-c", script], env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(3)]
    results = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), results
    values = {out.strip() for out, _ in results}
    assert len(values) == 1
    entries = [p for p in (tmp_path / "shared" / "build").iterdir() if not p.name.startswith(".")]
    assert len(entries) == 1
    leftovers = [p for p in (tmp_path / "shared" / "build").iterdir() if p.name.startswith(".")]
    assert leftovers == []


def test_missing_compiler_raises_build_error_suggesting_numpy(tmp_path, monkeypatch):
    r = kinegen.robot(robot_file(tmp_path, "d"))
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    monkeypatch.setenv("KINEGEN_CACHE", str(tmp_path / "nocc"))
    monkeypatch.setattr(runtime_kernels, "_LOADED", {})
    with pytest.raises(BuildError) as info:
        kinegen.load(r)
    assert "backend='numpy'" in str(info.value) and "compiler" in str(info.value)
    k = kinegen.load(r, backend="numpy")  # still usable without a compiler
    assert k.fk(np.zeros(2)).shape == (4, 4)
