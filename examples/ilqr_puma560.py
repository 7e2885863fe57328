#!/usr/bin/env python3
"""iLQR on the PUMA 560: joint torques that bring the tool to a target pose and stop there.

    python examples/ilqr_puma560.py [--iterations 10] [--plot ilqr_cost.png] [--robot puma560]

Iterative LQR (Li & Todorov 2004, with the Levenberg–Marquardt regularization and backtracking line
search of Tassa, Erez & Todorov 2012) over x = [q; q̇], u = τ, with the RK4 step of
:mod:`kinegen.solvers.discrete` (one ``forward_dynamics_derivatives`` kernel call per stage gives q̈
and ∂q̈/∂(q, q̇, τ)). The cost is

    sum_t 1/2 (u_t - g(q_0))^T R (u_t - g(q_0)) + 1/2 |q̇_t|^2_Wv   +   1/2 |r(q_T)|^2 + 1/2 |q̇_T|^2_Wf

with the terminal pose residual r(q) = [w_p (p(q) - p*); w_R vec(R(q) - R*)] of the tool pose
T = [R, p] (``fk``), whose Gauss–Newton Hessian uses the exact ∂T/∂q of ``fk_derivatives``. NumPy
and the kernels only. Prints the cost per iteration and plots it (matplotlib).
"""
from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
try:
    import kinegen
except ImportError:  # run from a checkout without installing
    sys.path.insert(0, str(ROOT / "src"))
    import kinegen
from kinegen.solvers.discrete import INTEGRATORS

KERNELS = ["forward_dynamics_derivatives", "fk", "fk_derivatives", "gravity"]


@dataclass
class Problem:
    """An iLQR problem on one robot: start x0, target pose, horizon, weights."""
    k: object  # kernel set with KERNELS
    x0: np.ndarray
    target: np.ndarray  # (4, 4) tool pose
    steps: int = 75
    dt: float = 0.02
    integrator: str = "rk4"
    r: float = 3e-5  # torque weight
    wv: float = 1e-3  # running joint-velocity weight
    wp: float = 100.0  # terminal position weight (per metre)
    wr: float = 10.0  # terminal orientation weight (per unit of |R - R*|_F)
    wf: float = 10.0  # terminal joint-velocity weight
    u_ref: np.ndarray = field(default=None)

    def __post_init__(self):
        if self.u_ref is None:
            self.u_ref = self.k.gravity(self.x0[: self.k.dof])

    def step(self, x, u):
        return INTEGRATORS[self.integrator](self.k, x, u, self.dt)

    def residual(self, q) -> tuple[np.ndarray, np.ndarray]:
        """r(q) and dr/dq (12, N) from the tool pose and its exact derivative."""
        T, dT = self.k.fk(q), self.k.fk_derivatives(q).dT_dq  # dT[i] = dT/dq_i
        r = np.r_[self.wp * (T[:3, 3] - self.target[:3, 3]), self.wr * (T[:3, :3] - self.target[:3, :3]).ravel()]
        jac = np.concatenate([self.wp * dT[:, :3, 3].T, self.wr * dT[:, :3, :3].reshape(len(q), 9).T])
        return r, jac

    def cost(self, xs, us) -> float:
        n = self.k.dof
        du = us - self.u_ref
        running = 0.5 * self.r * np.sum(du * du) + 0.5 * self.wv * np.sum(xs[:-1, n:] ** 2)
        r, _ = self.residual(xs[-1, :n])
        return float(running + 0.5 * r @ r + 0.5 * self.wf * xs[-1, n:] @ xs[-1, n:])

    def rollout(self, us) -> np.ndarray:
        xs = [self.x0]
        for u in us:
            xs.append(self.step(xs[-1], u).x)
        return np.array(xs)


def ilqr(p: Problem, us: np.ndarray, iterations: int = 15, mu: float = 1e-6):
    """Returns (xs, us, costs): the trajectory, the controls and the cost before each iteration and at the end."""
    n, m = 2 * p.k.dof, p.k.dof
    xs = p.rollout(us)
    costs = [p.cost(xs, us)]
    for _ in range(iterations):
        steps = [p.step(x, u) for x, u in zip(xs[:-1], us)]
        q_T, qd_T = xs[-1, :m], xs[-1, m:]
        r, jac = p.residual(q_T)
        vx = np.r_[jac.T @ r, p.wf * qd_T]
        vxx = np.zeros((n, n))
        vxx[:m, :m] = jac.T @ jac
        vxx[m:, m:] = p.wf * np.eye(m)
        ks, Ks = [None] * p.steps, [None] * p.steps
        for t in range(p.steps - 1, -1, -1):
            A, B = steps[t].A, steps[t].B
            lx = np.r_[np.zeros(m), p.wv * xs[t, m:]]
            lu = p.r * (us[t] - p.u_ref)
            qx, qu = lx + A.T @ vx, lu + B.T @ vx
            qxx = A.T @ vxx @ A
            qxx[m:, m:] += p.wv * np.eye(m)
            quu = p.r * np.eye(m) + B.T @ vxx @ B
            qux = B.T @ vxx @ A
            reg = quu + mu * np.eye(m)
            ks[t] = -np.linalg.solve(reg, qu)
            Ks[t] = -np.linalg.solve(reg, qux)
            vx = qx + Ks[t].T @ quu @ ks[t] + Ks[t].T @ qu + qux.T @ ks[t]
            vxx = qxx + Ks[t].T @ quu @ Ks[t] + Ks[t].T @ qux + qux.T @ Ks[t]
            vxx = 0.5 * (vxx + vxx.T)
        for alpha in 0.5 ** np.arange(10):
            new_x, new_u = [p.x0], []
            for t in range(p.steps):
                new_u.append(us[t] + alpha * ks[t] + Ks[t] @ (new_x[-1] - xs[t]))
                new_x.append(p.step(new_x[-1], new_u[-1]).x)
            c = p.cost(np.array(new_x), np.array(new_u))
            if c < costs[-1]:
                xs, us = np.array(new_x), np.array(new_u)
                mu = max(mu / 3, 1e-9)
                break
        else:
            mu *= 10
            c = costs[-1]
        costs.append(c)
    return xs, us, costs


def puma_problem(robot: str = "puma560", backend: str = "c", **options) -> tuple[Problem, np.ndarray]:
    """From rest at q0 = (0.1 … 0.6) rad to the tool pose of q0 + (0.6 … -0.4) rad, starting from gravity
    compensation u = g(q0)."""
    k = kinegen.load(robot, backend=backend, kernels=KERNELS)
    n = k.dof
    q0 = np.linspace(0.1, 0.6, n)
    q_goal = q0 + np.linspace(0.6, -0.4, n)
    p = Problem(k, np.r_[q0, np.zeros(n)], k.fk(q_goal), **options)
    return p, np.tile(p.u_ref, (p.steps, 1))


def plot(costs, path) -> None:
    import matplotlib
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5, 3.2))
    ax.semilogy(range(len(costs)), costs, "o-")
    ax.set_xlabel("iLQR iteration")
    ax.set_ylabel("cost")
    ax.set_title("iLQR to a target pose (kinegen derivative kernels)")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default="puma560")
    parser.add_argument("--backend", default="c", choices=["c", "numpy"])
    parser.add_argument("--integrator", default="rk4", choices=sorted(INTEGRATORS))
    parser.add_argument("--iterations", type=int, default=10)
    parser.add_argument("--plot", default="ilqr_cost.png", help="where to save the cost plot ('' for none)")
    args = parser.parse_args()
    p, us = puma_problem(args.robot, args.backend, integrator=args.integrator)
    start = time.perf_counter()
    xs, us, costs = ilqr(p, us, args.iterations)
    elapsed = time.perf_counter() - start
    for i, c in enumerate(costs):
        print(f"iteration {i:2d}: cost {c:.6g}")
    T = p.k.fk(xs[-1, :p.k.dof])
    print(f"final tool position error {np.linalg.norm(T[:3, 3] - p.target[:3, 3]):.2e} m, "
          f"|R - R*|_F {np.linalg.norm(T[:3, :3] - p.target[:3, :3]):.2e}, |qd_T| {np.linalg.norm(xs[-1, p.k.dof:]):.2e}")
    print(f"{args.iterations} iterations of {p.steps} {args.integrator} steps in {elapsed:.2f} s ({args.backend} kernels)")
    if args.plot:
        plot(costs, args.plot)
        print(f"cost plot: {args.plot}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
