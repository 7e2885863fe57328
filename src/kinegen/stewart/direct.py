"""Inverse and direct kinematics of a Gough–Stewart platform (Merlet 1993, Sec. II–III).

``forward(platform, rho, guess, method)`` runs one of the paper's iterative schemes from a guess:

- ``"newton"``: Newton with the kinematic inverse Jacobian recomputed each step (Sec. III-A, Eq. 7
  with J⁻¹ of Eq. 5); the pose is updated by p += δp, R ← exp([δω]×) R. Compiled in C.
- ``"newton-constant"``: Reboulet's scheme (Sec. III-C, Eqs. 12–16): X = [OC, θv] with the rotation
  vector, X ← X + J₀ (ρ − G(X)), J₀ the kinematic Jacobian at the nominal pose.
- ``"euler-constant"``: the modified Newton scheme (Eq. 9): X = [OC, ψ, θ, φ],
  X ← X − J_e0 (G(X) − ρ), J_e0 the Euler-angle Jacobian at the nominal pose.
- ``"reduced"``: the reduced scheme (Sec. III-B): the position follows from the orientation
  (Eqs. 10–11), Newton on the three Euler angles with the legs 2, 4, 6 as equations.
- ``"all"``: every real assembly mode (see :mod:`kinegen.stewart.assembly`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import PoseError, ShapeError, SingularError
from ..ik._common import check_pose
from ..model import load_robot
from .derive import ELIMINATING, REMAINING
from .kernels import PlatformKernels, load
from .model import Platform
from .poses import euler_from_pose, pose_from_euler, pose_from_rotvec, rotvec_from_pose

METHODS = ("newton", "newton-constant", "euler-constant", "reduced", "all")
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


def platform_of(robot) -> Platform:
    if isinstance(robot, PlatformKernels):
        return robot.platform
    p = robot if isinstance(robot, Platform) else load_robot(robot)
    if not isinstance(p, Platform):
        raise ShapeError(f"robot '{p.name}' is a serial arm, not a Gough-Stewart platform")
    return p


def kernels_of(robot, backend: str = "c") -> PlatformKernels:
    if isinstance(robot, PlatformKernels):
        return robot
    return load(platform_of(robot), backend)


def inverse(robot, pose) -> np.ndarray:
    """``kinegen.stewart.inverse``: the leg lengths ρ (6,) of a pose T (4, 4), or (n, 6) of (n, 4, 4)."""
    k = kernels_of(robot)
    return np.ascontiguousarray(k.inverse_kinematics(check_pose(pose, "pose"))[..., 3])


def inverse_jacobian(robot, pose) -> np.ndarray:
    """J⁻¹ (6, 6) with ρ̇ = J⁻¹ [v_C; ω] (Merlet Eq. 5), base-frame twist of the plate."""
    return kernels_of(robot).inverse_jacobian(check_pose(pose, "pose"))


def euler_inverse_jacobian(robot, X) -> np.ndarray:
    """J_e⁻¹ (6, 6) with ρ̇ = J_e⁻¹ Ẋ, X = [x, y, z, ψ, θ, φ] (Merlet Eq. 3)."""
    return kernels_of(robot).euler_inverse_jacobian(np.asarray(X, dtype=float))


def check_legs(p: Platform, rho) -> tuple[np.ndarray, str]:
    """ρ as a (6,) array and the reason it cannot be solved ('' when it can)."""
    r = _legs_array(rho)
    if not np.all(np.isfinite(r)):
        return r, "leg lengths are not finite"
    lo, hi = p.leg_limits
    bad = [f"leg {i + 1} = {v:.6g}" for i, v in enumerate(r) if not lo <= v <= hi]
    if bad:
        return r, (f"leg lengths outside limits [{lo:g}, {hi:g}] {p.length_unit}: " + ", ".join(bad))
    return r, ""


def forward(robot, rho, guess=None, method: str = "newton", *, tol: float = 0.01, max_iter: int = 100,
            backend: str = "c"):
    """``kinegen.stewart.forward``: the pose (4, 4) of the plate for leg lengths ρ (6,).

    ``guess`` is a pose (4, 4) near the solution (not needed for ``method="all"``, which returns
    an :class:`~kinegen.stewart.assembly.AssemblyModes` list). ``tol`` bounds max |G(X) − ρ|
    (0.01 length units as in the paper). Failures are results with a reason, not exceptions.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}; got {method!r}")
    if not (isinstance(tol, (int, float, np.floating)) and 0 < tol < math.inf):
        raise ValueError(f"tol must be a positive number; got {tol!r}")
    if isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer)) or max_iter < 1:
        raise ValueError(f"max_iter must be a positive integer; got {max_iter!r}")
    k = kernels_of(robot, backend)
    if method == "all":
        from .assembly import assembly_modes
        return assembly_modes(k, rho)
    if guess is None:
        raise ValueError(f"method {method!r} needs a guess pose (4, 4); only method='all' needs none")
    if method == "newton" and k.has_c_solver:
        return _newton_c(k, rho, guess, tol, max_iter)
    T0 = _guess(guess)
    r, why = check_legs(k.platform, rho)
    if why:
        return DirectResult(T0.copy(), 0, False, float("nan"), why, method)
    return _SCHEMES[method](k, r, T0, tol, max_iter)


def _guess(guess) -> np.ndarray:
    T0 = np.ascontiguousarray(check_pose(guess, "guess"))
    if T0.shape != (4, 4):
        raise ShapeError(f"guess has shape {T0.shape}; expected one pose (4, 4)")
    return T0


def _newton_c(k: PlatformKernels, rho, guess, tol, max_iter) -> DirectResult:
    """The compiled solver checks the guess and the legs itself; Python explains a refusal."""
    try:
        r = np.ascontiguousarray(rho, dtype=float)
        g = np.ascontiguousarray(guess, dtype=float)
    except (TypeError, ValueError):
        r = g = None
    if r is None or r.shape != (6,) or g.shape != (4, 4):
        return _newton_c(k, _legs_array(rho), _guess(guess), tol, max_iter)  # raises with the details
    T, info = np.empty((4, 4)), np.empty(3)
    opts = k._options.get((tol, max_iter))
    if opts is None:
        opts = k._options[tol, max_iter] = k.newton_options(tol, max_iter, PIVOT_TOL)
    status = k.newton_c(r, g, opts, T, info)
    if status == 4:
        _guess(g)  # raises PoseError with the details
        raise PoseError("guess: not a rigid transform (|R^T R - I| > 1e-6, det R < 0 or last row not [0 0 0 1])")
    if status == 5:
        return DirectResult(g.copy(), 0, False, float("nan"), check_legs(k.platform, r)[1], "newton")
    return _result("newton", T, int(info[0]), info[1], _why(status, int(info[0])) if status else "")


def _legs_array(rho) -> np.ndarray:
    try:
        r = np.ascontiguousarray(rho, dtype=float)
    except (TypeError, ValueError):
        raise ShapeError("rho must be six real leg lengths") from None
    if r.shape != (6,):
        raise ShapeError(f"rho has shape {r.shape}; expected (6,) leg lengths")
    return r


def _result(method, T, it, res, reason) -> DirectResult:
    return DirectResult(T, it, not reason, float(res), reason, method)


def _newton(k: PlatformKernels, rho, T0, tol, max_iter) -> DirectResult:
    """The NumPy twin of the compiled solver (templates/c/stewart_newton.c.j2)."""
    T = T0.copy()
    for it in range(max_iter + 1):
        r = rho - k.inverse_kinematics(T)[:, 3]
        res = np.abs(r).max()
        if not np.isfinite(res) or res > 1e6 * np.abs(rho).max():
            return _result("newton", T, it, res, _why(3, it))
        if res < tol:
            return _result("newton", T, it, res, "")
        if it == max_iter:
            break
        try:
            step = _solve(k.inverse_jacobian(T), r)
        except SingularError:
            return _result("newton", T, it, res, _why(2, it))
        T[:3, 3] += step[:3]
        T[:3, :3] = pose_from_rotvec(np.r_[0, 0, 0, step[3:]])[:3, :3] @ T[:3, :3]
    return _result("newton", T, max_iter, res, _why(1, max_iter))


def _why(status: int, it: int, euler: np.ndarray | None = None) -> str:
    why = {1: f"iteration limit ({it} iterations) reached", 2: f"singular Jacobian at iteration {it}",
           3: f"diverged at iteration {it}"}[status]
    if status == 2 and euler is not None and abs(np.sin(euler[4])) < 1e-6:
        why += " (the Euler angles are singular at theta = 0)"
    return why


def _solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A⁻¹ b with partial-pivot LU (LAPACK), SingularError when A is numerically singular."""
    if not np.all(np.isfinite(A)) or np.linalg.cond(A) > 1.0 / PIVOT_TOL ** 1.5:
        raise SingularError("singular matrix")
    return np.linalg.solve(A, b)


def _inverse(A: np.ndarray, where: str) -> np.ndarray:
    try:
        return _solve(A, np.eye(len(A)))
    except SingularError:
        raise SingularError(f"the Jacobian at the {where} is singular") from None


def _nominal_jacobian(k: PlatformKernels, which: str) -> np.ndarray:
    """J₀ (Eq. 16) or J_e0 (Eq. 9): the inverse of J⁻¹ or J_e⁻¹ at the robot file's nominal pose, once."""
    key = ("J0", which)
    if key not in k._options:
        p = k.platform
        X0 = np.array(p.nominal_kinematic if which == "kinematic" else p.nominal_euler, dtype=float)
        X0[3:] = np.radians(X0[3:])
        Jinv = k.inverse_jacobian(pose_from_euler(X0)) if which == "kinematic" else k.euler_inverse_jacobian(X0)
        try:
            k._options[key] = _inverse(Jinv, f"nominal pose {list(X0)}")
        except SingularError as exc:
            k._options[key] = exc
    J0 = k._options[key]
    if isinstance(J0, SingularError):
        raise J0
    return J0


def _fixed_point(method, rho, X, tol, max_iter, pose_of, lengths_of, J0) -> DirectResult:
    """X ← X + J₀ (ρ − G(X)) until max |G − ρ| < tol (Merlet Eqs. 9 and 16)."""
    big = np.abs(rho).max()
    for it in range(max_iter + 1):
        r = rho - lengths_of(X)
        res = np.abs(r).max()
        if not np.isfinite(res) or res > 1e6 * big:
            return _result(method, pose_of(X) if np.all(np.isfinite(X)) else np.full((4, 4), np.nan), it, res,
                           _why(3, it))
        if res < tol:
            return _result(method, pose_of(X), it, res, "")
        if it < max_iter:
            X = X + J0 @ r
    return _result(method, pose_of(X), max_iter, res, _why(1, max_iter))


def _newton_constant(k: PlatformKernels, rho, T0, tol, max_iter) -> DirectResult:
    try:
        J0 = _nominal_jacobian(k, "kinematic")
    except SingularError as exc:
        return _result("newton-constant", T0.copy(), 0, np.nan, str(exc))
    lengths = lambda X: k.inverse_kinematics(pose_from_rotvec(X))[:, 3]
    return _fixed_point("newton-constant", rho, rotvec_from_pose(T0), tol, max_iter, pose_from_rotvec,
                        lengths, J0)


def _euler_constant(k: PlatformKernels, rho, T0, tol, max_iter) -> DirectResult:
    try:
        J0 = _nominal_jacobian(k, "euler")
    except SingularError as exc:
        return _result("euler-constant", T0.copy(), 0, np.nan, str(exc))
    return _fixed_point("euler-constant", rho, euler_from_pose(T0), tol, max_iter, pose_from_euler,
                        k.euler_leg_lengths, J0)


def _reduced(k: PlatformKernels, rho, T0, tol, max_iter) -> DirectResult:
    """Newton on Θ = (ψ, θ, φ): r(Θ) = G_F(OC(Θ), Θ) − ρ_F for legs F = 2, 4, 6, OC(Θ) from legs
    1, 3, 5 (Eqs. 10–11); dr/dΘ is the Schur complement A_ΘF − A_pF A_pE⁻¹ A_ΘE of J_e⁻¹."""
    X = euler_from_pose(T0)
    near = X[:3].copy()
    E, F = list(ELIMINATING), list(REMAINING)
    res = np.inf
    for it in range(max_iter + 1):
        cand = k.reduced_position(np.r_[X[3:], rho])
        if cand[0, 3] < 0:
            return _result("reduced", pose_from_euler(X), it, res,
                           f"no position of C fits legs 1, 3, 5 at this orientation (iteration {it})")
        X[:3] = cand[np.argmin(np.linalg.norm(cand[:, :3] - near, axis=1)), :3]
        near = X[:3].copy()
        r = k.euler_leg_lengths(X) - rho
        res = np.abs(r).max()
        if not np.isfinite(res) or res > 1e6 * np.abs(rho).max():
            return _result("reduced", pose_from_euler(X), it, res, _why(3, it))
        if res < tol:
            return _result("reduced", pose_from_euler(X), it, res, "")
        if it == max_iter:
            break
        A = k.euler_inverse_jacobian(X)
        try:
            S = A[np.ix_(F, [3, 4, 5])] - A[np.ix_(F, [0, 1, 2])] @ _solve(A[np.ix_(E, [0, 1, 2])],
                                                                           A[np.ix_(E, [3, 4, 5])])
            X[3:] -= _solve(S, r[F])
        except SingularError:
            return _result("reduced", pose_from_euler(X), it, res, _why(2, it, X))
    return _result("reduced", pose_from_euler(X), max_iter, res, _why(1, max_iter))


_SCHEMES = {"newton": _newton, "newton-constant": _newton_constant, "euler-constant": _euler_constant,
            "reduced": _reduced}
