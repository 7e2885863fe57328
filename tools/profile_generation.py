#!/usr/bin/env python3
"""Where the time from robot file to first kernel goes, per kernel, on a cold cache.

    python tools/profile_generation.py puma560                 # every default kernel, C backend
    python tools/profile_generation.py panda --kernels fk      # only what is asked for
    python tools/profile_generation.py --chain 18 --kernels rnea mass_matrix forward_dynamics
    python tools/profile_generation.py --scaling 3 6 9 12 18 --kernels rnea mass_matrix forward_dynamics

Columns are exclusive seconds (a phase's own time, without the phases nested in it) of parsing, the
derivation's symbolic work, each IR pass (fold = copy propagation + dead code, share_trig, cse,
rename), counting, rendering and the compiler, then the row's total and the process's peak resident
memory once the row was done. ``--chain N`` profiles a random N-joint revolute DH chain with inertia
(fixed seed). ``--scaling`` runs one fresh process per chain length and fits the exponent p of
time ~ N^p per kernel (least squares on log-log). Each run uses a private empty cache: cold.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PHASES = ["parse", "derive", "fold", "share_trig", "cse", "rename", "count", "render", "compile"]


def chain_toml(n: int, seed: int = 18) -> str:
    """A random revolute DH chain of ``n`` joints with masses, COMs and inertias (fixed seed)."""
    import numpy as np
    rng = np.random.default_rng(seed)
    rows = [f'name = "chain{n}"', f'description = "random {n}-joint revolute chain (seed {seed})"',
            'convention = "standard"', "gravity = [0.0, 0.0, -9.81]"]
    for _ in range(n):
        alpha = rng.choice(["0", "pi/2", "-pi/2"])
        a, d = (round(float(x), 3) for x in rng.uniform(0.05, 0.4, 2))
        com = [round(float(x), 3) for x in rng.uniform(-0.1, 0.1, 3)]
        inertia = [round(float(x), 4) for x in rng.uniform(0.04, 0.07, 3)] + [0, 0, 0]  # a rigid body's moments
        rows += ["", "[[joints]]", 'type = "R"', f'alpha = "{alpha}"', f"a = {a}", f"d = {d}",
                 f"mass = {round(float(rng.uniform(0.5, 3)), 2)}", f"com = {com}", f"inertia = {inertia}"]
    return "\n".join(rows) + "\n"


def profile(robot: str, kernels: list[str] | None, backend: str, numeric: bool) -> dict:
    """Profile one cold load in this process; returns rows and wall time."""
    t0 = time.perf_counter()
    import kinegen
    from kinegen.timing import Recorder
    t_import = time.perf_counter() - t0
    t1 = time.perf_counter()
    import kinegen.kind  # noqa: F401  (SymPy, the kinds and their modules: loaded on first use)
    t_modules = time.perf_counter() - t1
    with Recorder() as rec:
        start = time.perf_counter()
        model = kinegen.robot(robot)
        kinegen.load(model, backend=backend, numeric=numeric, kernels=kernels)
        wall = time.perf_counter() - start
    rows = {row: dict(rec.seconds[row]) for row in rec.rows}
    return {"robot": model.name, "dof": model.dof, "import": t_import, "modules": t_modules, "wall": wall, "rows": rows,
            "peak_mb": {row: rec.peak_kb[row] / 1024 for row in rec.rows}}


def table(result: dict) -> str:
    width = max([len(r) for r in result["rows"]] + [8])
    head = f"{'kernel':<{width}} " + " ".join(f"{p:>10}" for p in PHASES) + f" {'total':>8} {'peak MB':>8}"
    lines = [f"{result['robot']} ({result['dof']} joints): import kinegen {result['import']:.2f} s, its modules "
             f"(SymPy, the kinds) {result['modules']:.2f} s, then robot file to loaded kernels {result['wall']:.2f} s "
             "wall (cold cache)", head, "-" * len(head)]
    sums = dict.fromkeys(PHASES, 0.0)
    for row, phases in result["rows"].items():
        for p in PHASES:
            sums[p] += phases.get(p, 0.0)
        cells = " ".join(f"{phases.get(p, 0.0):10.3f}" for p in PHASES)
        lines.append(f"{row:<{width}} {cells} {sum(phases.values()):8.2f} {result['peak_mb'][row]:8.0f}")
    lines.append("-" * len(head))
    lines.append(f"{'sum':<{width}} " + " ".join(f"{sums[p]:10.3f}" for p in PHASES) + f" {sum(sums.values()):8.2f}")
    return "\n".join(lines)


def run_fresh(args: list[str]) -> dict:
    """This tool in a fresh process with an empty cache (no memo, no compiled modules)."""
    with tempfile.TemporaryDirectory(prefix="kinegen-profile-") as cache:
        env = dict(os.environ, KINEGEN_CACHE=cache, KINEGEN_PROGRESS="0")
        out = subprocess.run([sys.executable, __file__, *args, "--json"], env=env, check=True,
                             capture_output=True, text=True).stdout
    return json.loads(out)


def scaling(sizes: list[int], kernels: list[str] | None, backend: str) -> str:
    import numpy as np
    results = [run_fresh(["--chain", str(n), "--backend", backend] + (["--kernels", *kernels] if kernels else []))
               for n in sizes]
    names = [r for r in results[-1]["rows"] if not r.startswith("(")]
    lines = [f"generation seconds per kernel (derive + passes + count) on random chains, backend {backend}",
             f"{'kernel':<28} " + " ".join(f"{'N=' + str(n):>8}" for n in sizes) + "   exponent p (t ~ N^p)"]
    for name in names:
        t = [sum(v for p, v in r["rows"].get(name, {}).items() if p not in ("compile", "render")) for r in results]
        ok = [(n, x) for n, x in zip(sizes, t) if x > 0]
        p = np.polyfit(np.log([n for n, _ in ok]), np.log([x for _, x in ok]), 1)[0] if len(ok) > 1 else float("nan")
        lines.append(f"{name:<28} " + " ".join(f"{x:8.2f}" for x in t) + f"   {p:5.2f}")
    lines.append(f"{'wall (robot file to kernels)':<28} " + " ".join(f"{r['wall']:8.2f}" for r in results))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("robot", nargs="?", help="built-in name or robot file")
    ap.add_argument("--chain", type=int, help="profile a random N-joint chain instead")
    ap.add_argument("--scaling", type=int, nargs="+", metavar="N", help="chain lengths to fit the growth on")
    ap.add_argument("--kernels", nargs="+", help="only these quantities (default: the default set)")
    ap.add_argument("--backend", default="c", choices=["c", "numpy"])
    ap.add_argument("--numeric", action="store_true")
    ap.add_argument("--json", action="store_true", help="print the raw result (used by --scaling)")
    a = ap.parse_args(argv)
    if a.scaling:
        print(scaling(a.scaling, a.kernels, a.backend))
        return 0
    if not a.json:  # a fresh process and an empty cache, so the numbers are a cold start
        passed = [x for x in (argv if argv is not None else sys.argv[1:])]
        print(table(run_fresh(passed)))
        return 0
    robot = a.robot
    if a.chain:
        path = Path(tempfile.mkdtemp(prefix="kinegen-chain-")) / f"chain{a.chain}.toml"
        path.write_text(chain_toml(a.chain), encoding="utf-8")
        robot = str(path)
    if robot is None:
        ap.error("name a robot or give --chain N")
    print(json.dumps(profile(robot, a.kernels, a.backend, a.numeric)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
