#!/usr/bin/env python3
"""The Handbook's Newton–Raphson program (seed 003) on its own data files, as printed and as kinegen
solves it, side by side.

    python tools/handbook_newton.py

dh.dat is the built-in robot ``handbook6r``; Tdes.dat and theta.dat are below as printed. The
program's error is the 12 entries of T_desired − T(q) with Tdes.dat used as given: its rotation is
rounded to six digits (not orthonormal, off by 7.8e-7), so no joint values reach it and the
printed EPS = 1e-10 is never met; kinegen's solver projects the target on the nearest rotation
first (and reports the deviation) and converges.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

try:
    import kinegen
except ImportError:  # run from a checkout without installing
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
    import kinegen
import kinegen.kind  # noqa: E402,F401  (the kinds registered before kinegen.ik is first touched)

TDES = np.array([[-0.707106, 0, 0.707106, 12], [0, -1, 0, 12], [0.707106, 0, 0.707106, -12], [0, 0, 0, 1]])
THETA = np.radians([24.0, 103.0, 145.0, 215.0, 29.2, 30.0])


def main() -> int:
    printed = kinegen.ik.newton_as_printed("handbook6r", TDES, THETA)
    ours = kinegen.ik.newton("handbook6r", TDES, THETA, jacobian="finite-difference")
    h = printed.history
    print("Handbook Newton-Raphson (seed 003) on dh.dat / Tdes.dat / theta.dat\n")
    print("| | as printed (12 entries of T, forward differences 1e-3, (JᵀJ + 1e-4 I)⁻¹Jᵀ, EPS 1e-10) "
          "| kinegen.ik.newton (finite-difference J, target projected) |")
    print("|---|---|---|")
    print(f"| converged | {printed.converged} | {ours.converged} |")
    print(f"| iterations | {printed.iterations} (the limit) | {ours.iterations} |")
    print(f"| final error | max entry {printed.residual:.3g} (stalls from iteration "
          f"{int(np.argmax(np.abs(h - h[-1]) < 1e-12 * max(h[-1], 1e-300)))}) | twist {ours.residual:.3g} |")
    print(f"| target rotation off orthonormal | used as given | {ours.target_deviation:.3g}, projected |")
    print(f"| q (deg) | {np.round(np.degrees(printed.q), 4).tolist()} | {np.round(np.degrees(ours.q), 4).tolist()} |")
    print(f"\nmax |q_printed − q_kinegen| = {np.degrees(np.abs(printed.q - ours.q).max()):.3g} deg; "
          f"error per iteration as printed: {', '.join(f'{x:.3g}' for x in h[:8])}, ...")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
