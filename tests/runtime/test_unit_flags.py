"""Per-kernel compile flags (kinegen.runtime.compile.UNIT_FLAGS): the derivative kernels' units are
compiled with FMA contraction, the others as before, and the flags are part of the cache keys."""
import shutil
import subprocess
from pathlib import Path

import pytest

from kinegen.runtime import compile as compile_mod

MULTIPLY_ADD = "double kg_madd(double a, double b, double c) { return a * b + c; }\n"


def test_derivative_kernels_get_contraction_and_the_others_nothing(monkeypatch):
    monkeypatch.delenv("KINEGEN_CFLAGS", raising=False)
    for name in ("rnea_derivatives", "forward_dynamics_derivatives"):
        assert "-ffp-contract=fast" in compile_mod.unit_flags(name)
    assert compile_mod.unit_flags("fk") == () and compile_mod.unit_flags("forward_dynamics") == ()
    assert compile_mod.unit_flags("fk_derivatives") == ("-O2",)  # after -O3: GCC takes the last -O
    monkeypatch.setenv("KINEGEN_CFLAGS", "-O2")  # replaces every compile arg, the per-kernel ones too
    assert compile_mod.unit_flags("forward_dynamics_derivatives") == ()


def _fma_cpu() -> bool:
    try:
        return any(line.startswith("flags") and " fma " in f" {line.split(':', 1)[1]} "
                   for line in Path("/proc/cpuinfo").read_text().splitlines())
    except OSError:
        return False


def test_a_unit_with_the_flag_is_a_separate_object_and_fuses(tmp_path, monkeypatch):
    monkeypatch.delenv("KINEGEN_CFLAGS", raising=False)
    plain = compile_mod.compile_unit(MULTIPLY_ADD, tmp_path)
    fused = compile_mod.compile_unit(MULTIPLY_ADD, tmp_path, compile_mod.unit_flags("forward_dynamics_derivatives"))
    assert plain != fused and plain.is_file() and fused.is_file()
    assert compile_mod.compile_unit(MULTIPLY_ADD, tmp_path) == plain  # reused, keyed by the flags
    if shutil.which("objdump") is None or not _fma_cpu() or "-march=native" not in compile_mod.compile_flags()[0]:
        pytest.skip("needs objdump and an FMA CPU with -march=native")
    text = lambda o: subprocess.run(["objdump", "-d", str(o)], capture_output=True, text=True, check=True).stdout
    assert "vfmadd" not in text(plain)  # -std=c99: a * b + c rounds twice
    assert "vfmadd" in text(fused)


def test_build_keys_the_units_by_their_kernels_flags(tmp_path, monkeypatch):
    monkeypatch.delenv("KINEGEN_CFLAGS", raising=False)
    decl = "double kg_madd(double a, double b, double c);\n"
    build = lambda kernel: compile_mod.build("unitflags", decl, decl, tmp_path, [MULTIPLY_ADD], [kernel])
    (plain, entry), (fused, fused_entry) = build("fk"), build("forward_dynamics_derivatives")
    assert entry != fused_entry
    assert plain.lib.kg_madd(2.0, 3.0, 1.0) == fused.lib.kg_madd(2.0, 3.0, 1.0) == 7.0
    assert build("fk")[1] == entry
