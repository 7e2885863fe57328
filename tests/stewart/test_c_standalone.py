"""The platform's C file (kernels and Newton solver) is warning-free C99 usable on its own."""
import shutil
import subprocess
import textwrap

import numpy as np
import pytest

from kinegen import stewart
from kinegen.pipeline import generate, write_bundle



CC = shutil.which("cc") or shutil.which("gcc")
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")


def test_newton_solver_compiles_warning_free_and_runs_standalone(tmp_path, tssm, tssm_c):
    write_bundle(generate(tssm), tmp_path)
    T = stewart.pose_from_euler([1, -2, 42, 5, 10, -5], degrees=True)
    rho = stewart.inverse(tssm_c, T)
    guess = stewart.pose_from_euler([0, 0, 40, 0, 0, 0], degrees=True)
    arr = lambda a: "{" + ", ".join(repr(float(v)) for v in np.ravel(a)) + "}"
    (tmp_path / "main.c").write_text(textwrap.dedent(f"""
        #include <stdio.h>
        #include "tssm_merlet.h"
        int main(void) {{
            const double rho[6] = {arr(rho)}, T0[16] = {arr(guess)};
            const double opts[5] = {{1e-12, 50, 1e-10, 30, 60}};
            double T[16], info[3];
            int status = tssm_merlet_newton(rho, T0, opts, T, info);
            printf("%d %.17g %.17g\\n", status, info[0], info[1]);
            for (int i = 0; i < 16; ++i) printf("%.17g\\n", T[i]);
            return 0;
        }}
    """))
    exe = tmp_path / "demo"
    for extra in ([], ["-O3", "-fno-math-errno", "-fno-builtin-sin", "-fno-builtin-cos", "-DKINEGEN_LIBMVEC"]):
        subprocess.run([CC, "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", *extra, "-c",
                        str(tmp_path / "tssm_merlet.c"), "-o", str(tmp_path / "k.o")], check=True, capture_output=True)
    subprocess.run([CC, "-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-Werror", str(tmp_path / "main.c"),
                    str(tmp_path / "tssm_merlet.c"), "-lm", "-o", str(exe)], check=True, capture_output=True)
    lines = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.split()
    status, iterations, residual = int(lines[0]), float(lines[1]), float(lines[2])
    assert status == 0 and 1 <= iterations <= 10 and residual < 1e-12
    assert np.abs(np.array(lines[3:], dtype=float).reshape(4, 4) - T).max() < 1e-10
