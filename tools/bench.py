#!/usr/bin/env python3
"""Per-sample time of kinegen kernels beside the reference, a naive lambdify and the peers.

    python tools/bench.py [--robot puma560] [--n 100000] [--quantity fk]

Rows: kinegen C (one call from Python at n = 1, the batch kernel at n = N), the NumPy kernel, the
plain-NumPy reference, ``sympy.lambdify`` of the expanded product, and, when installed, Pinocchio
(Python calls, and its compiled C++ through tools/peers/pinocchio_bench.cpp when its headers are
there) and Robotics Toolbox for Python. Everything runs in one process, side by side; the ratio
column is each row's time over kinegen's C time at the same n. Times are the best of several
repeats (this machine is shared and noisy).
"""
from __future__ import annotations

import argparse
import os
import platform
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import timeit
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
try:
    import kinegen
except ImportError:  # run from a checkout without installing
    sys.path.insert(0, str(ROOT / "src"))
    import kinegen
import sympy as sp

from kinegen import reference
from kinegen.model import numeric_chain
from kinegen.pipeline import derive


def best(fn, number: int, repeat: int = 5) -> float:
    """Best time of one call of ``fn`` in seconds."""
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    cc = subprocess.run([os.environ.get("CC", "cc"), "--version"], capture_output=True, text=True).stdout
    return (f"{cpu}, {os.cpu_count()} cores; Python {platform.python_version()}, NumPy {np.__version__}, "
            f"{cc.splitlines()[0] if cc else 'no C compiler'}")


def dh_rows(robot, params) -> list[tuple[float, float, float, float]]:
    chain = numeric_chain(robot, params)
    return [(chain.alpha[k], chain.a[k], chain.d[k], chain.offset[k]) for k in range(robot.dof)]


def pinocchio_model(robot):
    """Pinocchio model of a standard-DH revolute chain: joint k after Tz(d)Tx(a)Rx(α) of link k-1."""
    import pinocchio as pin
    model = pin.Model()
    parent, placement = 0, pin.SE3.Identity()
    for k, (alpha, a, d, off) in enumerate(dh_rows(robot, None)):
        rz = pin.SE3(pin.utils.rotate("z", off), np.zeros(3))
        parent = model.addJoint(parent, pin.JointModelRZ(), placement * rz, f"j{k + 1}")
        placement = pin.SE3(pin.utils.rotate("x", alpha), np.array([a, 0.0, d]))
    return model, placement


def pinocchio_cpp(robot, n: int) -> dict[str, float] | None:
    """Compile and run tools/peers/pinocchio_bench.cpp against the pip package's headers and library."""
    try:
        import pinocchio  # noqa: F401
    except ImportError:
        return None
    prefix = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix"
    if not (prefix / "include" / "pinocchio").is_dir() or not (prefix / "include" / "eigen3").is_dir():
        print("  (Pinocchio C++ skipped: no headers; `pip install cmeel-eigen` with pin provides them)")
        return None
    exe = Path(tempfile.mkdtemp()) / "pinocchio_bench"
    cmd = ["g++", "-std=c++17", "-O3", "-DNDEBUG", "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
           "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30", "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
           "-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION", f"-I{prefix / 'include'}",
           f"-I{prefix / 'include' / 'eigen3'}", str(ROOT / "tools" / "peers" / "pinocchio_bench.cpp"),
           f"-L{prefix / 'lib'}", "-lpinocchio_default", f"-Wl,-rpath,{prefix / 'lib'}", "-o", str(exe)]
    if subprocess.run(cmd, capture_output=True).returncode != 0:
        print("  (Pinocchio C++ skipped: compiling the benchmark failed)")
        return None
    rows = "\n".join(" ".join(repr(float(v)) for v in row) for row in dh_rows(robot, None))
    out = subprocess.run([str(exe)], input=f"{robot.dof} {n}\n{rows}\n", capture_output=True, text=True).stdout
    shutil.rmtree(exe.parent, ignore_errors=True)
    result = {}
    for line in out.splitlines():
        name, *vals = line.split()
        result[name] = [float(v) for v in vals] if name == "pose" else float(vals[0]) * 1e-9
    return result


def table(rows, n: int) -> str:
    base1 = next(r[1] for r in rows if r[0].startswith("kinegen C"))
    basen = next(r[2] for r in rows if r[0].startswith("kinegen C"))
    fmt = lambda t: "—" if t is None else (f"{t * 1e9:.1f} ns" if t < 1e-6 else f"{t * 1e6:.2f} µs")
    ratio = lambda t, b: "—" if t is None else f"{t / b:.1f}×"
    lines = [f"| implementation | n = 1 (one call) | ratio | n = {n} (per sample) | ratio |",
             "|---|---|---|---|---|"]
    for name, t1, tn in rows:
        lines.append(f"| {name} | {fmt(t1)} | {ratio(t1, base1)} | {fmt(tn)} | {ratio(tn, basen)} |")
    return "\n".join(lines)


def bench_fk(robot, n: int, quantity: str) -> None:
    rng = np.random.default_rng(0)
    Q = rng.uniform(-np.pi, np.pi, (n, robot.dof))
    q = np.ascontiguousarray(Q[0])
    kc, kn = kinegen.load(robot), kinegen.load(robot, backend="numpy")
    chain = numeric_chain(robot)
    fc, fn = getattr(kc, quantity), getattr(kn, quantity)
    ref = {"fk": reference.fk, "link_transforms": reference.link_transforms}[quantity]
    out = np.empty(fc(q).shape)
    rows = [
        (f"kinegen C ({quantity})", best(lambda: fc(q), 20000), best(lambda: fc(Q), 3) / n),
        ("kinegen C, out= reused", best(lambda: fc(q, out=out), 20000), None),
        ("kinegen NumPy kernel", best(lambda: fn(q), 2000), best(lambda: fn(Q), 3) / n),
        ("reference (dense 4x4, plain NumPy)", best(lambda: ref(chain, q), 500),
         best(lambda: [ref(chain, x) for x in Q[:2000]], 1, 3) / 2000),
    ]
    # naive: lambdify of the expanded product, no intermediates, no CSE
    (matrix,) = derive(robot, quantity).inlined()
    naive = sp.lambdify([robot.q, robot.param_symbols], [sp.expand(e) for e in matrix], "numpy")
    p = robot.default_params()
    cols = list(Q.T)
    rows.append(("sympy.lambdify of the expanded product", best(lambda: naive(q, p), 500),
                 best(lambda: naive(cols, p), 1, 3) / n))
    assert np.allclose(np.array(naive(q, p), dtype=float).reshape(fc(q).shape), fc(q), atol=1e-12)
    assert len(naive(cols, p)) == matrix.rows * matrix.cols

    try:
        import pinocchio as pin
    except ImportError:
        pin = None
        print("  (Pinocchio not installed: pip install '.[peers]' adds it)")
    if pin is not None and robot.convention == "standard" and all(j.type == "R" for j in robot.joints) \
            and robot.base is None and robot.tool is None:
        model, last = pinocchio_model(robot)
        data = model.createData()
        pin.forwardKinematics(model, data, q)
        assert np.allclose((data.oMi[robot.dof] * last).homogeneous, kc.fk(q), atol=1e-12)

        def pin_fk(x):
            pin.forwardKinematics(model, data, x)
            return data.oMi[robot.dof].homogeneous

        rows.append(("Pinocchio from Python: forwardKinematics + oMi[N]", best(lambda: pin_fk(q), 20000),
                     best(lambda: [pin_fk(x) for x in Q[:20000]], 1, 3) / 20000))
        rows.append(("Pinocchio from Python: forwardKinematics only",
                     best(lambda: pin.forwardKinematics(model, data, q), 20000), None))
        cpp = pinocchio_cpp(robot, n)
        if cpp:
            pose = np.array(cpp["pose"]).reshape(4, 4)
            assert np.allclose(pose, kc.fk(np.linspace(0.1, 0.6, robot.dof)), atol=1e-9)
            rows.append(("Pinocchio compiled C++ forwardKinematics (all joints)", None, cpp["forwardKinematics"]))
    try:
        import roboticstoolbox as rtb
    except ImportError:
        rtb = None
    if rtb is not None and robot.name == "puma560":
        puma = rtb.models.DH.Puma560()
        rows.append(("Robotics Toolbox Puma560.fkine", best(lambda: puma.fkine(q), 2000),
                     best(lambda: puma.fkine(Q[:20000]), 1, 3) / 20000))
    print(table(rows, n))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default="puma560")
    parser.add_argument("--n", type=int, default=100_000)
    parser.add_argument("--quantity", nargs="*", default=["fk", "link_transforms"])
    args = parser.parse_args()
    robot = kinegen.robot(args.robot)
    print(f"machine: {machine()}")
    print(f"kinegen {kinegen.__version__}, robot {robot.name}; C flags: {' '.join(kinegen.build.compile_flags()[0])}\n")
    for quantity in args.quantity:
        print(f"## {quantity}  ({kinegen.count(robot, quantity)})\n")
        bench_fk(robot, args.n, quantity)
        print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
