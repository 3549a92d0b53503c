"""The return-mapping stick law (:func:`.stick.return_map`) against closed-form stick–slip.

Both benchmarks run the kernel inside the production Newmark/Newton solver
(:class:`.NewmarkSolver`, its tangent through the Woodbury boundary update), on one DOF of a
2-node system. Closed forms (undamped oscillator, constant normal force, static force F_s,
sliding force F_k, Δ = F_s − F_k, ω = √(k/m), driving speed v; derived by joining the stick
phase, x from (2F_k − F_s)/k to F_s/k at the driving speed, and the slip phase, a half circle
of the oscillator about F_k/k):

    T_stick = 2Δ / (k v),  T_slip = (π + 2 arctan(k v / (ω Δ))) / ω,
    peak slip-phase speed of the driven body = v + √(v² + (ω Δ / k)²).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from numpy.typing import NDArray

from drill_sim_ros.core.contact import WALL_STICK_DAMPING_RATIO, tangential_stiffness_ratio
from drill_sim_ros.core.integrator import MechanicalState, NewmarkSolver
from drill_sim_ros.core.model import HALF_BANDWIDTH
from drill_sim_ros.core.stick import MODE_FREE, holding_limit, return_map

FloatArray = NDArray[np.float64]

WALL_LIKE_K_N = 2.43e5
"""A normal stiffness for the wall's stick rule on the 1 kg benchmarks (N/m): its stick spring
k_t = 0.82 k_n = 2.0×10⁵ N/m puts ω_t h at 0.45 at h = 1 ms, as the default string's nodes sit
at the default step (k_t = 1.65×10⁸ N/m on 50–700 kg: ω_t h = 0.12–0.45 at 0.25 ms); the
same k_t at every step, as the wall's."""


def _closed_form(
    m: float, k: float, v: float, f_s: float, f_k: float
) -> tuple[float, float, float]:
    delta = f_s - f_k
    omega = math.sqrt(k / m)
    t_stick = 2.0 * delta / (k * v)
    t_slip = (math.pi + 2.0 * math.atan(k * v / (omega * delta))) / omega
    peak = v + math.sqrt(v * v + (omega * delta / k) ** 2)
    return t_stick, t_slip, peak


def _run(
    m: float,
    k: float,
    f_s: float,
    f_k: float,
    dt_s: float,
    duration_s: float,
    dof: int,
    slip_of: Callable[[float, float], float],
    drive: Callable[[float], float],
    kappa: float = 0.5,
    zeta: float = 0.5,
    stick_stiffness: float | None = None,
) -> tuple[list[tuple[bool, int]], float]:
    """Step one DOF with spring k and the stick law; returns the stick/slip runs and peak speed.

    ``slip_of(velocity, time)`` is the slip velocity, ``drive(time)`` the motion of the
    support the friction acts against (its displacement), so the tangential increment over a
    step is Δq − Δdrive. The stick spring is κ c1 m (the bit's rule, scaled with the step)
    unless ``stick_stiffness`` gives it (the wall's rule, the same at every step).
    """
    n = 12
    kd = HALF_BANDWIDTH
    mass = np.zeros((kd + 1, n))
    mass[kd, :] = m
    stiffness = np.zeros((kd + 1, n))
    stiffness[kd, dof] = k  # the spring is linear: it is part of the solver's matrix
    solver = NewmarkSolver(mass, stiffness, np.zeros(n), 0.0, dt_s, max_iterations=3)
    solver.set_boundary_dofs((dof,))
    c4 = solver.c4
    k_t = kappa * solver.c1 * m if stick_stiffness is None else stick_stiffness
    c_t = 2.0 * zeta * math.sqrt(k_t * m)
    tangent = np.zeros((1, 1))
    held = {
        "elastic": 0.0, "q0": 0.0, "t0": 0.0, "t1": 0.0, "new": 0.0, "stuck": True,
        "was_stuck": True,
    }  # fmt: skip

    def forces(q: FloatArray, v: FloatArray, a: FloatArray, out: FloatArray) -> None:
        out[:] = 0.0
        increment = (q[dof] - held["q0"]) - (drive(held["t1"]) - drive(held["t0"]))
        fa, _ft, xa, _xt, kaa, _kat, _ktt, stuck = return_map(
            held["elastic"], 0.0, increment, 0.0, slip_of(v[dof], held["t1"]), 0.0,
            k_t, c_t, holding_limit(bool(held["was_stuck"]), f_s, f_k), f_k, c4, MODE_FREE,
        )  # fmt: skip
        out[dof] = fa
        tangent[0, 0] = kaa
        held["new"] = xa
        held["stuck"] = stuck

    state = MechanicalState(np.zeros(n), np.zeros(n), np.zeros(n))
    state.v[dof] = drive(1e-9) / 1e-9  # moving with the support: stuck from the start
    f_ext = np.zeros(n)
    runs: list[tuple[bool, int]] = []
    peak = 0.0
    for step in range(1, round(duration_s / dt_s) + 1):
        held["q0"] = float(state.q[dof])
        held["t0"] = (step - 1) * dt_s
        held["t1"] = step * dt_s
        state, report = solver.step(state, f_ext, forces, step * dt_s, None, lambda: tangent)
        assert report.converged, f"step {step} did not converge"
        held["elastic"] = held["new"]
        held["was_stuck"] = held["stuck"]
        _count_step(runs, bool(held["stuck"]))
        peak = max(peak, abs(slip_of(float(state.v[dof]), step * dt_s)))
    return runs, peak


def _count_step(runs: list[tuple[bool, int]], stuck: bool) -> None:
    """Add one step to the run-length record of stick (True) and slip (False) phases."""
    if runs and runs[-1][0] == stuck:
        runs[-1] = (stuck, runs[-1][1] + 1)
    else:
        runs.append((stuck, 1))


def _phases(runs: list[tuple[bool, int]], dt_s: float) -> tuple[float, float]:
    """Mean stick and slip durations over the full cycles after the first."""
    full = runs[2:-1]  # drop the start-up stick, its slip and the unfinished last run
    sticks = [n * dt_s for stuck, n in full if stuck]
    slips = [n * dt_s for stuck, n in full if not stuck]
    assert len(sticks) >= 2 and len(slips) >= 2, runs[:10]
    return float(np.mean(sticks)), float(np.mean(slips))


@pytest.mark.parametrize("spring", ["benchmark", "wall"])
@pytest.mark.parametrize("dt_s", [1e-3, 5e-4, 2.5e-4])
@pytest.mark.parametrize(
    ("belt_m_s", "expected"), [(0.1, (0.2000, 0.4712)), (0.02, (1.0000, 0.3536))]
)
def test_mass_on_a_moving_belt_sticks_and_slips_with_the_closed_form_periods(
    dt_s: float, belt_m_s: float, expected: tuple[float, float], spring: str
) -> None:
    """m = 1 kg, k = 100 N/m, F_s = 3 N, F_k = 2 N on a belt at v: T_stick = 2Δ/(kv),
    T_slip = (π + 2 arctan(kv/(ωΔ)))/ω (0.2000/0.4712 s at 0.1 m/s, 1.0000/0.3536 s at
    0.02 m/s), within 2 % at h, h/2 and h/4; with the law's benchmark stick spring (κ = 0.5 of
    the step's inertia term, ζ = 0.5) and with the wall's rule (Mindlin's share of a normal
    stiffness, critically damped: the same spring at every step)."""
    t_stick, t_slip, _peak = _closed_form(1.0, 100.0, belt_m_s, 3.0, 2.0)
    assert (round(t_stick, 4), round(t_slip, 4)) == expected
    wall = spring == "wall"
    runs, _ = _run(
        1.0, 100.0, 3.0, 2.0, dt_s, 5.0 * (t_stick + t_slip), 6,
        slip_of=lambda velocity, _t: velocity - belt_m_s, drive=lambda t: belt_m_s * t,
        zeta=WALL_STICK_DAMPING_RATIO if wall else 0.5,
        stick_stiffness=tangential_stiffness_ratio(0.3) * WALL_LIKE_K_N if wall else None,
    )  # fmt: skip
    stick, slip = _phases(runs, dt_s)
    assert stick == pytest.approx(t_stick, rel=0.02)
    assert slip == pytest.approx(t_slip, rel=0.02)
    assert stick + slip == pytest.approx(t_stick + t_slip, rel=0.02)


@pytest.mark.parametrize(("spring", "dt_s"), [("benchmark", 1e-3), ("wall", 1e-3), ("wall", 5e-4)])
def test_torsional_pendulum_sticks_and_slips_with_the_closed_form_periods(
    spring: str, dt_s: float
) -> None:
    """J = 400 kg·m², k = 320 N·m/rad driven at Ω = 2π rad/s, T_s = 15 kN·m, T_k = 10 kN·m on
    a fixed ground: T_stick 4.974 s, T_slip 4.457 s, T 9.431 s, peak bit speed 21.6 rad/s
    (closed forms above with m → J, v → Ω, the twist Ωt − θ as the stretch), within 2 %; with
    the law's benchmark spring and with a fixed, critically damped one (the wall's rule) at h
    and h/2 (k_t = 8×10⁷ N·m/rad: ω_t h = 0.45 at 1 ms)."""
    j, k, omega = 400.0, 320.0, 2.0 * math.pi
    t_stick, t_slip, peak = _closed_form(j, k, omega, 15e3, 10e3)
    assert (round(t_stick, 3), round(t_slip, 3), round(peak, 1)) == (4.974, 4.457, 21.6)
    dof = 9  # node 1's twist
    n_steps = round(4.0 * (t_stick + t_slip) / dt_s)
    # The spring is driven at its top: f_ext = k Ω t on the bit DOF (K q on the left side);
    # the friction acts against the fixed ground (no drive), slip = θ̇.
    wall = spring == "wall"
    runs, bit_peak = _run_driven(
        j, k, omega, 15e3, 10e3, dt_s, n_steps, dof,
        zeta=WALL_STICK_DAMPING_RATIO if wall else 0.5,
        stick_stiffness=tangential_stiffness_ratio(0.3) * WALL_LIKE_K_N * j if wall else None,
    )  # fmt: skip
    stick, slip = _phases(runs, dt_s)
    assert stick == pytest.approx(t_stick, rel=0.02)
    assert slip == pytest.approx(t_slip, rel=0.02)
    assert stick + slip == pytest.approx(t_stick + t_slip, rel=0.02)
    # In slip the bit's speed relative to ground peaks at Ω + √(Ω² + (ωΔ/k)²) = 21.6 rad/s.
    assert bit_peak == pytest.approx(peak, rel=0.02)


def _run_driven(
    j: float,
    k: float,
    omega: float,
    t_s: float,
    t_k: float,
    dt_s: float,
    n_steps: int,
    dof: int,
    kappa: float = 0.5,
    zeta: float = 0.5,
    stick_stiffness: float | None = None,
) -> tuple[list[tuple[bool, int]], float]:
    """The bit of a torsional pendulum: spring k to a top turning at Ω, stick law to ground
    (its spring κ c1 J unless ``stick_stiffness`` gives it)."""
    n = 12
    kd = HALF_BANDWIDTH
    mass = np.zeros((kd + 1, n))
    mass[kd, :] = j
    stiffness = np.zeros((kd + 1, n))
    stiffness[kd, dof] = k
    solver = NewmarkSolver(mass, stiffness, np.zeros(n), 0.0, dt_s, max_iterations=3)
    solver.set_boundary_dofs((dof,))
    c4 = solver.c4
    k_t = kappa * solver.c1 * j if stick_stiffness is None else stick_stiffness
    c_t = 2.0 * zeta * math.sqrt(k_t * j)
    tangent = np.zeros((1, 1))
    held = {"elastic": 0.0, "q0": 0.0, "new": 0.0, "stuck": True, "was_stuck": True}

    def forces(q: FloatArray, v: FloatArray, a: FloatArray, out: FloatArray) -> None:
        out[:] = 0.0
        torque, _ft, xa, _xt, kaa, _kat, _ktt, stuck = return_map(
            held["elastic"],
            0.0,
            q[dof] - held["q0"],
            0.0,
            v[dof],
            0.0,
            k_t,
            c_t,
            holding_limit(bool(held["was_stuck"]), t_s, t_k),
            t_k,
            c4,
            MODE_FREE,
        )
        out[dof] = torque
        tangent[0, 0] = kaa
        held["new"] = xa
        held["stuck"] = stuck

    # Start stuck with the spring at the twist that slip leaves: (2 T_k − T_s) / k.
    state = MechanicalState(np.zeros(n), np.zeros(n), np.zeros(n))
    twist0 = (2.0 * t_k - t_s) / k
    f_ext = np.zeros(n)
    runs: list[tuple[bool, int]] = []
    peak = 0.0
    for step in range(1, n_steps + 1):
        held["q0"] = float(state.q[dof])
        f_ext[dof] = k * (omega * step * dt_s + twist0)
        state, report = solver.step(state, f_ext, forces, step * dt_s, None, lambda: tangent)
        assert report.converged, f"step {step} did not converge"
        held["elastic"] = held["new"]
        held["was_stuck"] = held["stuck"]
        _count_step(runs, bool(held["stuck"]))
        peak = max(peak, abs(float(state.v[dof])))
    return runs, peak
