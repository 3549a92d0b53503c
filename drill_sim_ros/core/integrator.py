"""Newmark time integration with the paper's improved Newton–Raphson (§4, MODEL.md §7).

Equations of motion, with everything linear on the left and the nonlinear forces on the right:

    M a + D v + K0 (q + β_R v) = f_ext + f_nl(q, v, a)

``K0`` is the linear stiffness plus the geometric stiffness of the static axial-force
distribution, ``D`` the lumped dampers (fluid, mass-proportional, top-drive proportional gain,
hook) and ``β_R K0`` the stiffness-proportional Rayleigh damping.

Newmark(γ, β) relations turn the step into an algebraic problem in the increment Δ = q₁ − q₀.
The iteration matrix ``J0 = c1 M + c4 D + (1 + c4 β_R) K0`` is the exact Jacobian of the
linear part. In ``reuse`` mode (default) it is factorised once and reused across steps — the
paper's "fixed Jacobian" idea one level up (MODEL.md §7): at the default step the inertia term
c1 M dominates contact and friction stiffness by one to two orders of magnitude, so the
iteration contracts fast. Because J0 is exact for the linear part, each iteration needs only
the change of the nonlinear forces (R_{j+1} = −(f_nl,j+1 − f_nl,j)), never a matrix product.
The linear forces L = M a + D v + K0 (q + β_R v) are tracked the same way (each update adds
J0 δ = −R), so a step costs one banded K0 product for the predictor, then per iteration one
nonlinear-force evaluation and one banded solve; L is recomputed exactly every
``_REFRESH_STEPS`` steps so round-off cannot drift. In ``per_step`` mode the paper's scheme
is followed literally: the full tangent (with contact
stiffness and the current axial forces and torques) is formed and factorised at the first
iteration of every step and reused for that step's iterations.

Convergence test (eq. 22, made meaningful for an unbounded twist): the correction of each DOF
kind — translations and rotations — is compared with that kind's increment within the step,
``‖δ‖ ≤ ε ‖Δ‖ + floor``; at most ``max_iterations`` iterations, after which the step is
accepted (as the paper does) and counted as not converged.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray

from .banded import (
    FAST,
    band_cholesky,
    band_cholesky_solve,
    band_matvec2,
    block_cholesky_solve,
    block_factor,
    block_rows,
    block_symv,
)
from .errors import SolverDivergedError

__all__ = ["MechanicalState", "NewmarkSolver", "StepReport"]

FloatArray = NDArray[np.float64]
NonlinearForces = Callable[[FloatArray, FloatArray, FloatArray, FloatArray], None]
TangentExtra = Callable[[FloatArray, FloatArray], FloatArray]

_REFRESH_STEPS = 1000
_FLOOR = 1e-13
"""Absolute floor of the convergence test (m or rad): below it a correction is round-off."""


@dataclass(frozen=True, slots=True)
class MechanicalState:
    """Displacements, velocities and accelerations of all DOFs (node frames, SI)."""

    q: FloatArray
    v: FloatArray
    a: FloatArray


@dataclass(frozen=True, slots=True)
class StepReport:
    """How a step went.

    Attributes:
        iterations: Newton iterations (linear solves) used.
        converged: whether the convergence test was met.
        correction_ratio: last ‖δ‖ / (ε‖Δ‖ + floor) of the worst DOF kind (≤ 1 means converged).
    """

    iterations: int
    converged: bool
    correction_ratio: float


@numba.njit(cache=True, error_model="numpy")
def _correction_ratio(
    delta: FloatArray, increment: FloatArray, tol: float
) -> tuple[float, float]:  # pragma: no cover
    """(worst ‖δ‖ / (ε‖Δ‖ + floor) over translations and rotations, max |δ|)."""
    biggest = 0.0
    sd_t = 0.0
    sd_r = 0.0
    si_t = 0.0
    si_r = 0.0
    n = delta.size
    for i in range(0, n, 6):
        for k in range(3):
            sd_t += delta[i + k] ** 2
            si_t += increment[i + k] ** 2
            sd_r += delta[i + 3 + k] ** 2
            si_r += increment[i + 3 + k] ** 2
            big = max(abs(delta[i + k]), abs(delta[i + 3 + k]))
            if big > biggest:
                biggest = big
    floor = _FLOOR * np.sqrt(n / 2.0)
    rt = np.sqrt(sd_t) / (tol * np.sqrt(si_t) + floor)
    rr = np.sqrt(sd_r) / (tol * np.sqrt(si_r) + floor)
    return float(max(rt, rr)), biggest


@numba.njit(cache=True, fastmath=FAST, error_model="numpy")
def _update(
    delta: FloatArray,
    dq: FloatArray,
    q: FloatArray,
    v: FloatArray,
    a: FloatArray,
    q0: FloatArray,
    c1: float,
    c4: float,
    linear: FloatArray,
    rhs: FloatArray,
    dofs: NDArray[np.int64],
    corr: FloatArray,
) -> bool:  # pragma: no cover
    """Apply the correction −δ; track L += J0(−δ) = −R + U·corr. False on non-finite values."""
    ok = True
    for i in range(delta.size):
        d = -delta[i]
        if not np.isfinite(d):
            ok = False
        dq[i] += d
        q[i] = q0[i] + dq[i]
        a[i] += c1 * d
        v[i] += c4 * d
        delta[i] = d
        linear[i] -= rhs[i]
    for k in range(dofs.size):
        linear[dofs[k]] += corr[k]
    return ok


@numba.njit(cache=True, fastmath=FAST, error_model="numpy")
def _incremental_rhs(
    fnl: FloatArray,
    fnl_new: FloatArray,
    rhs: FloatArray,
    dofs: NDArray[np.int64],
    corr: FloatArray,
) -> None:  # pragma: no cover
    """R_{j+1} = f_nl,j − f_nl,j+1 + U·corr."""
    for i in range(rhs.size):
        rhs[i] = fnl[i] - fnl_new[i]
    for k in range(dofs.size):
        rhs[dofs[k]] += corr[k]


@numba.njit(cache=True, fastmath=FAST, error_model="numpy")
def _predict(
    q0: FloatArray,
    v0: FloatArray,
    a0: FloatArray,
    dt: float,
    beta_r: float,
    q: FloatArray,
    v: FloatArray,
    a: FloatArray,
    dq: FloatArray,
    work: FloatArray,
) -> None:  # pragma: no cover
    """Constant-acceleration predictor; work = Δq + β_R Δv (what K0 multiplies)."""
    half = 0.5 * dt * dt
    for i in range(q0.size):
        d = dt * v0[i] + half * a0[i]
        dq[i] = d
        q[i] = q0[i] + d
        v[i] = v0[i] + dt * a0[i]
        a[i] = a0[i]
        work[i] = d + beta_r * dt * a0[i]


@numba.njit(cache=True, fastmath=FAST, error_model="numpy")
def _predicted_residual(
    linear: FloatArray,
    k0_work: FloatArray,
    damping: FloatArray,
    a0: FloatArray,
    dt: float,
    f_ext: FloatArray,
    fnl: FloatArray,
    rhs: FloatArray,
) -> None:  # pragma: no cover
    """L += K0 work + D Δv for the predictor; R = L − f_ext − f_nl."""
    for i in range(linear.size):
        linear[i] += k0_work[i] + damping[i] * dt * a0[i]
        rhs[i] = linear[i] - f_ext[i] - fnl[i]


@numba.njit(cache=True, fastmath=FAST, error_model="numpy")
def _low_rank_correct(
    delta: FloatArray,
    z: FloatArray,
    s: FloatArray,
    c: FloatArray,
    dofs: NDArray[np.int64],
    corr: FloatArray,
) -> None:  # pragma: no cover
    """Turn y = J0⁻¹ r into x = (J0 + U C Uᵀ)⁻¹ r (Woodbury); corr = C Uᵀ x.

    With Z = J0⁻¹ U and S = Uᵀ Z: x = y − Z (I + C S)⁻¹ C Uᵀ y.
    """
    k = dofs.size
    for i in range(k):
        for j in range(k):
            if not (np.isfinite(c[i, j]) and np.isfinite(s[i, j])):
                delta[:] = np.nan  # reported as a non-finite correction by the caller
                return
    yb = np.empty(k)
    for i in range(k):
        yb[i] = delta[dofs[i]]
        if not np.isfinite(yb[i]):
            delta[:] = np.nan
            return
    m = np.eye(k) + c @ s
    w = np.linalg.solve(m, c @ yb)
    n = delta.size
    for i in range(n):
        acc = 0.0
        for j in range(k):
            acc += z[i, j] * w[j]
        delta[i] -= acc
    for i in range(k):
        yb[i] = delta[dofs[i]]
    out = c @ yb
    for i in range(k):
        corr[i] = out[i]


@numba.njit(cache=True, error_model="numpy")
def linear_forces(
    q: FloatArray,
    v: FloatArray,
    a: FloatArray,
    mass_t: FloatArray,
    stiffness_t: FloatArray,
    damping: FloatArray,
    beta_r: float,
    work: FloatArray,
    out: FloatArray,
) -> None:  # pragma: no cover
    """out = M a + D v + K0 (q + β_R v); ``work`` is scratch."""
    for i in range(q.size):
        work[i] = q[i] + beta_r * v[i]
    band_matvec2(mass_t, a, stiffness_t, work, out)
    for i in range(q.size):
        out[i] += damping[i] * v[i]


@numba.njit(cache=True, error_model="numpy")
def prepare_linear(
    refresh: NDArray[np.int64],
    q: FloatArray,
    v: FloatArray,
    a: FloatArray,
    mass_t: FloatArray,
    stiffness_t: FloatArray,
    damping: FloatArray,
    beta_r: float,
    work: FloatArray,
    linear: FloatArray,
) -> None:  # pragma: no cover
    """Make the tracked linear forces valid for (q, v, a): recompute if stale or due.

    ``refresh`` = (valid, steps since the last recomputation), updated.
    """
    if refresh[0] == 0 or refresh[1] >= _REFRESH_STEPS:
        linear_forces(q, v, a, mass_t, stiffness_t, damping, beta_r, work, linear)
        refresh[0] = 1
        refresh[1] = 0
    refresh[1] += 1


class NewmarkSolver:
    """Newmark(γ, β) stepper with a modified Newton iteration on banded matrices.

    Args:
        mass_band: M, upper band storage (kd+1, n).
        stiffness_band: K0, upper band storage (kd+1, n).
        damping_diagonal: D (n,).
        stiffness_beta_s: Rayleigh β_R (s).
        dt_s: time step (s).
        gamma: Newmark γ (the paper's α).
        beta: Newmark β.
        max_iterations: Newton iterations per step (paper: 3).
        tolerance: ε of the convergence test (paper: 1e-5).
        jacobian: ``"reuse"`` or ``"per_step"``.
    """

    def __init__(
        self,
        mass_band: FloatArray,
        stiffness_band: FloatArray,
        damping_diagonal: FloatArray,
        stiffness_beta_s: float,
        dt_s: float,
        gamma: float = 0.5,
        beta: float = 0.25,
        max_iterations: int = 3,
        tolerance: float = 1e-5,
        jacobian: str = "reuse",
    ) -> None:
        self.mass_band = mass_band
        self.stiffness_band = stiffness_band
        self.damping_diagonal = damping_diagonal
        self.beta_r = stiffness_beta_s
        self.dt_s = dt_s
        self.gamma = gamma
        self.beta = beta
        self.max_iterations = max_iterations
        self.tolerance = tolerance
        self.jacobian = jacobian
        self.c1 = 1.0 / (beta * dt_s**2)
        self.c4 = gamma / (beta * dt_s)
        kd = mass_band.shape[0] - 1
        self.j0_band = self.c1 * mass_band + (1.0 + self.c4 * stiffness_beta_s) * stiffness_band
        self.j0_band[kd] += self.c4 * damping_diagonal
        self.factor = band_cholesky(self.j0_band)
        self._inv_diag = 1.0 / self.factor[:, kd]
        self.factor_blocks = block_factor(self.factor)
        """The factor in node blocks, for the per-iteration solves."""
        self._mass_t = np.ascontiguousarray(mass_band.T)
        self._stiffness_t = np.ascontiguousarray(stiffness_band.T)
        self._k0_rows = block_rows(self._stiffness_t)
        self._linear = np.zeros(mass_band.shape[1])
        self.refresh = np.zeros(2, dtype=np.int64)
        """(linear forces valid, steps since recomputed), shared with the compiled loop."""
        self._boundary_dofs = np.zeros(0, dtype=np.int64)
        self._no_dofs = np.zeros(0, dtype=np.int64)
        self._no_corr = np.zeros(0)
        self._corr = np.zeros(0)
        self._z = np.zeros((mass_band.shape[1], 0))
        self._s = np.zeros((0, 0))
        self.factorizations = 1
        n = mass_band.shape[1]
        self._rhs = np.empty(n)
        self._delta = np.empty(n)
        self._fnl = np.empty(n)
        self._fnl_new = np.empty(n)
        self._work = np.empty(n)

    def set_boundary_dofs(self, dofs: tuple[int, ...]) -> None:
        """Declare the few DOFs whose tangent a boundary model supplies every iteration.

        The bit's tangent (WOB and TOB against the bit's axial and twist motion) changes at
        every iteration and is far stiffer than the frozen matrix on those DOFs near stick;
        it enters the solve as a rank-k update of the factorised J0 (Woodbury), so no
        refactorisation is needed.

        Args:
            dofs: global DOF indices.
        """
        self._boundary_dofs = np.asarray(dofs, dtype=np.int64)
        self._corr = np.zeros(len(dofs))
        self._z, self._s = self._woodbury_basis(self.factor, self._inv_diag)

    def _woodbury_basis(
        self, factor: FloatArray, inv_diag: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        dofs = self._boundary_dofs
        n = factor.shape[0]
        z = np.zeros((n, dofs.size))
        unit = np.zeros(n)
        col = np.empty(n)
        for j, dof in enumerate(dofs):
            unit[:] = 0.0
            unit[dof] = 1.0
            band_cholesky_solve(factor, inv_diag, unit, col)
            z[:, j] = col
        return np.ascontiguousarray(z), np.ascontiguousarray(z[dofs, :])

    def linear_residual(self, q: FloatArray, v: FloatArray, a: FloatArray, out: FloatArray) -> None:
        """out = M a + D v + K0 (q + β_R v)."""
        linear_forces(
            q, v, a, self._mass_t, self._stiffness_t, self.damping_diagonal, self.beta_r,
            self._work, out,
        )  # fmt: skip

    def prepare_linear(self, state: MechanicalState) -> None:
        """Make the tracked linear forces valid for ``state`` (refresh if stale or due)."""
        prepare_linear(
            self.refresh, state.q, state.v, state.a, self._mass_t, self._stiffness_t,
            self.damping_diagonal, self.beta_r, self._work, self._linear,
        )  # fmt: skip

    def invalidate(self) -> None:
        """Forget the tracked linear forces (call when the state is replaced from outside)."""
        self.refresh[0] = 0

    def step(
        self,
        state: MechanicalState,
        f_ext: FloatArray,
        nonlinear: NonlinearForces,
        time_s: float,
        tangent_extra: TangentExtra | None = None,
        boundary_tangent: Callable[[], FloatArray] | None = None,
    ) -> tuple[MechanicalState, StepReport]:
        """Advance one step.

        Args:
            state: state at the start of the step (the one the previous step returned,
                unless :meth:`invalidate` was called).
            f_ext: external force at the end of the step that does not depend on the motion.
            nonlinear: fills its 4th argument with f_nl(q, v, a) (overwrite, not add).
            time_s: end-of-step simulation time, for error messages (s).
            tangent_extra: in ``per_step`` mode, the banded tangent of −f_nl w.r.t. q to add to
                J0 at the first iteration.
            boundary_tangent: returns the (k, k) tangent ∂(−f_nl)/∂q on the boundary DOFs at
                the state of the last ``nonlinear`` call (velocity terms scaled by c4).

        Returns:
            The new state and a report.

        Raises:
            SolverDivergedError: on non-finite values or a growing correction.
        """
        dt = self.dt_s
        q0, v0, a0 = state.q, state.v, state.a
        n = q0.size
        q = np.empty(n)
        v = np.empty(n)
        a = np.empty(n)
        dq = np.empty(n)
        work = self._work
        linear = self._linear
        fnl, fnl_new, rhs, delta = self._fnl, self._fnl_new, self._rhs, self._delta
        self.prepare_linear(state)
        _predict(q0, v0, a0, dt, self.beta_r, q, v, a, dq, work)
        nonlinear(q, v, a, fnl)
        block_symv(self._k0_rows, work, delta)
        _predicted_residual(linear, delta, self.damping_diagonal, a0, dt, f_ext, fnl, rhs)
        blocks = self.factor_blocks
        incremental = True
        if self.jacobian == "per_step":
            if tangent_extra is None:
                msg = "per_step Jacobian needs tangent_extra"
                raise ValueError(msg)
            factor = band_cholesky(self.j0_band + tangent_extra(q, v), time_s)
            inv_diag = 1.0 / factor[:, -1]
            blocks = block_factor(factor)
            self.factorizations += 1
            incremental = False
            z, s = self._woodbury_basis(factor, inv_diag)
        else:
            z, s = self._z, self._s
        low_rank = boundary_tangent is not None and self._boundary_dofs.size > 0
        dofs = self._boundary_dofs if low_rank else self._no_dofs
        corr = self._corr if low_rank else self._no_corr
        corr[:] = 0.0
        ratio = np.inf
        previous = np.inf
        iterations = 0
        for iterations in range(1, self.max_iterations + 1):
            block_cholesky_solve(blocks, rhs, delta)
            if low_rank:
                assert boundary_tangent is not None
                _low_rank_correct(delta, z, s, boundary_tangent(), dofs, corr)
            if not _update(delta, dq, q, v, a, q0, self.c1, self.c4, linear, rhs, dofs, corr):
                self.refresh[0] = 0
                raise SolverDivergedError(time_s=time_s, what="non-finite Newton correction")
            ratio, size = _correction_ratio(delta, dq, self.tolerance)
            if ratio <= 1.0:
                break
            if iterations >= 2 and size > 10.0 * previous and size > 1e-3:
                self.refresh[0] = 0
                raise SolverDivergedError(
                    time_s=time_s, what=f"Newton correction growing ({size:.3g} m or rad)"
                )
            previous = size
            if iterations == self.max_iterations:
                break
            nonlinear(q, v, a, fnl_new)
            if incremental:
                _incremental_rhs(fnl, fnl_new, rhs, dofs, corr)
            else:
                self.linear_residual(q, v, a, linear)
                np.subtract(linear, f_ext, out=rhs)
                rhs -= fnl_new
            fnl, fnl_new = fnl_new, fnl
        self._fnl, self._fnl_new = fnl, fnl_new
        if not incremental:
            self.refresh[0] = 0
        return MechanicalState(q, v, a), StepReport(iterations, ratio <= 1.0, float(ratio))
