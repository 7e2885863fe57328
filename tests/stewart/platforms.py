"""Platforms for the Gough–Stewart tests: random 3-6 and 6-6 geometries and poses (the built-in TSSM's
fixtures are in conftest.py)."""
from __future__ import annotations

import numpy as np

from kinegen.kind import parse_robot


def platform_text(base, plat, name="rand", limits=None, extra="") -> str:
    legs = "\n".join(f"[[legs]]\nbase = {[float(v) for v in a]}\nplatform = {[float(v) for v in b]}\n"
                     for a, b in zip(base, plat))
    lim = f"leg_limits = {list(limits)}\n" if limits else ""
    return (f'kind = "gough-stewart"\nname = "{name}"\n{lim}nominal_kinematic = [0, 0, 40, 0, 0, 0]\n'
            f'nominal_euler = [0, 0, 40, 0, 12, 0]\n{extra}{legs}')


def random_platform(seed: int, paired: bool = True, name: str | None = None):
    rng = np.random.default_rng(seed)
    base = rng.uniform(-15, 15, (6, 3))
    base[:, 2] *= 0.3
    plat = np.repeat(rng.uniform(-8, 8, (3, 3)), 2, axis=0) if paired else rng.uniform(-8, 8, (6, 3))
    return parse_robot(platform_text(base, plat, name or f"rand{seed}{'p' if paired else 's'}"))



def random_poses(rng, n: int, tilt: float = 15.0) -> np.ndarray:
    """X rows near Merlet's working area: x, y in ±4 cm, z 37–46 cm, ψ, φ in ±tilt deg, θ in [3, tilt]
    (the branch θ > 0 of the nominal Euler Jacobian, away from the Euler singularity θ = 0)."""
    X = np.column_stack([rng.uniform(-4, 4, (n, 2)), rng.uniform(37, 46, n), rng.uniform(-tilt, tilt, (n, 3))])
    X[:, 4] = rng.uniform(3, tilt, n)
    return X
