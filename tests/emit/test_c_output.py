"""The generated C is plain C99 that users can compile into their own programs."""
import shutil
import subprocess
import textwrap

import numpy as np
import pytest

import kinegen
from kinegen.pipeline import generate, write_bundle

CC = shutil.which("cc") or shutil.which("gcc")
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")


@pytest.mark.parametrize("numeric", [False, True])
def test_generated_c_compiles_warning_free_and_runs_standalone(tmp_path, numeric):
    robot = kinegen.robot("puma560")
    write_bundle(generate(robot, numeric=numeric), tmp_path)
    params = "" if numeric else "const double p[5] = {0.67183, 0.4318, 0.0203, 0.15005, 0.4318};"
    arg = "" if numeric else "p, "
    (tmp_path / "main.c").write_text(textwrap.dedent(f"""
        #include <stdio.h>
        #include "puma560.h"
        int main(void) {{
            const double q[12] = {{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6}};
            {params}
            double T[16], Tb[32];
            puma560_fk(q, {arg}T);
            puma560_fk_batch(2, q, {arg}Tb);
            for (int i = 0; i < 16; ++i) printf("%.17g %.17g\\n", T[i], Tb[16 + i]);
            return 0;
        }}
    """))
    exe = tmp_path / "demo"
    subprocess.run([CC, "-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-Werror", str(tmp_path / "main.c"),
                    str(tmp_path / "puma560.c"), "-lm", "-o", str(exe)], check=True, capture_output=True)
    out = np.loadtxt(subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.splitlines())
    want = kinegen.load(robot).fk(np.linspace(0.1, 0.6, 6)).ravel()
    assert np.allclose(out[:, 0], want, atol=1e-14) and np.allclose(out[:, 1], want, atol=1e-14)


@pytest.mark.parametrize("name", ["planar2r", "handbook6r", "puma560_report"])
def test_every_builtin_robot_compiles_warning_free(tmp_path, name):
    write_bundle(generate(kinegen.robot(name)), tmp_path)
    for extra in ([], ["-O3", "-fno-math-errno", "-fno-builtin-sin", "-fno-builtin-cos", "-DKINEGEN_LIBMVEC"]):
        subprocess.run([CC, "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", *extra, "-c",
                        str(tmp_path / f"{name}.c"), "-o", str(tmp_path / f"{name}.o")], check=True, capture_output=True)


def test_header_is_valid_cplusplus(tmp_path):
    cxx = shutil.which("c++") or shutil.which("g++")
    if cxx is None:
        pytest.skip("no C++ compiler")
    write_bundle(generate(kinegen.robot("planar2r")), tmp_path)
    (tmp_path / "use.cpp").write_text('#include "planar2r.h"\nint main() { double T[16]; '
                                      'const double q[2] = {0, 0}, p[6] = {1, 1, 1, 1, 1, 1}; '
                                      'planar2r_fk(q, p, T); return T[15] == 1.0 ? 0 : 1; }\n')
    subprocess.run([CC, "-std=c99", "-c", str(tmp_path / "planar2r.c"), "-o", str(tmp_path / "k.o")], check=True)
    subprocess.run([cxx, "-Wall", "-Werror", str(tmp_path / "use.cpp"), str(tmp_path / "k.o"), "-lm",
                    "-o", str(tmp_path / "use")], check=True)
    assert subprocess.run([str(tmp_path / "use")]).returncode == 0


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_two_names_for_the_sine_of_one_angle_are_both_declared(backend):
    """A spliced kernel may compute sin(q1) twice under two names: each gets its own trig slot."""
    import sympy as sp
    from kinegen.emit.bundle import render_bundle
    from kinegen.ir import Kernel, Tensor
    from kinegen.runtime.kernels import load_bundle
    q1 = sp.Symbol("q1", real=True)
    sa, sb, ca = (sp.Symbol(n, real=True) for n in ("sa", "sb", "ca"))
    k = Kernel("two_sines", (Tensor("q", (1,), (q1,)),), (Tensor("y", (3,), (sa, 2 * sb, ca)),),
               ((sa, sp.sin(q1)), (ca, sp.cos(q1)), (sb, sp.sin(q1))))
    bundle = render_bundle("twosines", ["test"], [k], dof=1)
    f = load_bundle(bundle, backend).two_sines
    assert np.allclose(f(np.array([0.3])), [np.sin(0.3), 2 * np.sin(0.3), np.cos(0.3)], rtol=0, atol=1e-15)
