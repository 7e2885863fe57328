"""Newton's method on the leg equations (Merlet 1993, Sec. III-A), shared by the direct-kinematics
front end (:mod:`.direct`) and the assembly-mode refinement (:mod:`.assembly`): the result type,
the leg and guess checks, the compiled solver's front and its NumPy twin."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import PoseError, ShapeError, SingularError
from ..spatial import check_pose
from .kernels import PlatformKernels
from .model import Platform
from .poses import euler_from_pose, pose_from_rotvec

STATUS = {0: "", 1: "iteration limit", 2: "singular Jacobian", 3: "diverged"}
PIVOT_TOL = 1e-10


@dataclass(frozen=True)
class DirectResult:
    """One direct-kinematics solve: the pose (4, 4), iterations, convergence, the final leg residual
    max |G(X) − ρ| and, when it failed, why (empty when converged)."""
    pose: np.ndarray
    iterations: int
    converged: bool
    residual: float
    reason: str
    method: str

    @property
    def euler(self) -> np.ndarray:
        """[x, y, z, ψ, θ, φ] of the pose (radians)."""
        return euler_from_pose(self.pose)

    def __repr__(self) -> str:
        x = np.array2string(euler_from_pose(self.pose, degrees=True), precision=4, suppress_small=True) \
            if np.all(np.isfinite(self.pose)) else "nan"
        state = "converged" if self.converged else f"failed: {self.reason}"
        return (f"DirectResult({self.method}: {state}, {self.iterations} iterations, residual "
                f"{self.residual:.3g}, [x y z psi theta phi(deg)] = {x})")


@dataclass(frozen=True)
class DirectResults:
    """n direct-kinematics solves of one method: poses (n, 4, 4), iterations (n,), converged (n,),
    residuals (n,) and reasons (n,) ('' where converged); ``results[i]`` is the i-th
    :class:`DirectResult`."""
    pose: np.ndarray
    iterations: np.ndarray
    converged: np.ndarray
    residual: np.ndarray
    reason: np.ndarray
    method: str

    def __len__(self) -> int:
        return len(self.iterations)

    def __getitem__(self, i: int) -> DirectResult:
        return DirectResult(self.pose[i], int(self.iterations[i]), bool(self.converged[i]), float(self.residual[i]),
                            str(self.reason[i]), self.method)

    @property
    def euler(self) -> np.ndarray:
        """[x, y, z, ψ, θ, φ] of every pose (n, 6), radians."""
        return euler_from_pose(self.pose)


def stack(results: list[DirectResult], method: str) -> DirectResults:
    """One :class:`DirectResults` of single solves."""
    return DirectResults(np.array([r.pose for r in results]).reshape(-1, 4, 4),
                         np.array([r.iterations for r in results], dtype=int),
                         np.array([r.converged for r in results], dtype=bool),
                         np.array([r.residual for r in results], dtype=float),
                         np.array([r.reason for r in results], dtype=object), method)


def check_legs(p: Platform, rho) -> tuple[np.ndarray, str]:
    """ρ as a (6,) array and the reason it cannot be solved ('' when it can)."""
    r = legs_array(rho)
    if not np.all(np.isfinite(r)):
        return r, "leg lengths are not finite"
    lo, hi = p.leg_limits
    bad = [f"leg {i + 1} = {v:.6g}" for i, v in enumerate(r) if not lo <= v <= hi]
    if bad:
        return r, (f"leg lengths outside limits [{lo:g}, {hi:g}] {p.length_unit}: " + ", ".join(bad))
    return r, ""


def check_guess(guess) -> np.ndarray:
    T0 = np.ascontiguousarray(check_pose(guess, "guess"))
    if T0.shape != (4, 4):
        raise ShapeError(f"guess has shape {T0.shape}; expected one pose (4, 4)")
    return T0


def newton_c(k: PlatformKernels, rho, guess, tol, max_iter) -> DirectResult:
    """The compiled solver checks the guess and the legs itself; Python explains a refusal."""
    try:
        r = np.ascontiguousarray(rho, dtype=float)
        g = np.ascontiguousarray(guess, dtype=float)
    except (TypeError, ValueError):
        r = g = None
    if r is None or r.shape != (6,) or g.shape != (4, 4):
        return newton_c(k, legs_array(rho), check_guess(guess), tol, max_iter)  # raises with the details
    T, info = np.empty((4, 4)), np.empty(3)
    opts = k._options.get((tol, max_iter))
    if opts is None:
        opts = k._options[tol, max_iter] = k.newton_options(tol, max_iter, PIVOT_TOL)
    status = k.newton_c(r, g, opts, T, info)
    if status == 4:
        check_guess(g)  # raises PoseError with the details
        raise PoseError("guess: not a rigid transform (|R^T R - I| > 1e-6, det R < 0 or last row not [0 0 0 1])")
    if status == 5:
        return DirectResult(g.copy(), 0, False, float("nan"), check_legs(k.platform, r)[1], "newton")
    return result("newton", T, int(info[0]), info[1], why(status, int(info[0])) if status else "")


def newton_c_many(k: PlatformKernels, rho: np.ndarray, guess: np.ndarray, tol, max_iter) -> DirectResults:
    """n compiled Newton solves in one call (``newton_c_batch``); reasons are formatted only for
    the rows that failed, so a batch costs the solver plus a few array passes."""
    opts = k._options.get((tol, max_iter))
    if opts is None:
        opts = k._options[tol, max_iter] = k.newton_options(tol, max_iter, PIVOT_TOL)
    T, info = k.newton_c_batch(rho, guess, opts)
    status = info[:, 2].astype(int)
    reason = np.full(len(status), "", dtype=object)
    for i in np.nonzero(status)[0]:
        if status[i] == 4:
            check_guess(guess[i])  # raises PoseError with the details
            raise PoseError(f"guess {i}: not a rigid transform")
        if status[i] == 5:
            T[i] = guess[i]
            info[i, :2] = 0, np.nan
            reason[i] = check_legs(k.platform, rho[i])[1]
        else:
            reason[i] = why(int(status[i]), int(info[i, 0]))
    return DirectResults(T, info[:, 0].astype(int), status == 0, info[:, 1], reason, "newton")


def legs_array(rho) -> np.ndarray:
    try:
        r = np.ascontiguousarray(rho, dtype=float)
    except (TypeError, ValueError):
        raise ShapeError("rho must be six real leg lengths") from None
    if r.shape != (6,):
        raise ShapeError(f"rho has shape {r.shape}; expected (6,) leg lengths")
    return r


def result(method, T, it, res, reason) -> DirectResult:
    return DirectResult(T, it, not reason, float(res), reason, method)


def newton(k: PlatformKernels, rho, T0, tol, max_iter) -> DirectResult:
    """The NumPy twin of the compiled solver (templates/c/stewart_newton.c.j2)."""
    T = T0.copy()
    for it in range(max_iter + 1):
        r = rho - k.inverse_kinematics(T)[:, 3]
        res = np.abs(r).max()
        if not np.isfinite(res) or res > 1e6 * np.abs(rho).max():
            return result("newton", T, it, res, why(3, it))
        if res < tol:
            return result("newton", T, it, res, "")
        if it == max_iter:
            break
        try:
            step = solve(k.inverse_jacobian(T), r)
        except SingularError:
            return result("newton", T, it, res, why(2, it))
        T[:3, 3] += step[:3]
        T[:3, :3] = pose_from_rotvec(np.r_[0, 0, 0, step[3:]])[:3, :3] @ T[:3, :3]
    return result("newton", T, max_iter, res, why(1, max_iter))


def why(status: int, it: int, euler: np.ndarray | None = None) -> str:
    why = {1: f"iteration limit ({it} iterations) reached", 2: f"singular Jacobian at iteration {it}",
           3: f"diverged at iteration {it}"}[status]
    if status == 2 and euler is not None and abs(np.sin(euler[4])) < 1e-6:
        why += " (the Euler angles are singular at theta = 0)"
    return why


def solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A⁻¹ b with partial-pivot LU (LAPACK), SingularError when A is numerically singular."""
    if not np.all(np.isfinite(A)) or np.linalg.cond(A) > 1.0 / PIVOT_TOL ** 1.5:
        raise SingularError("singular matrix")
    return np.linalg.solve(A, b)
