"""The PDC bit's state-dependent delay and depth of cut (paper §3 eqs. 6–8; docs/model.md).

The bit model is driven directly with a prescribed bit motion (angle φ(t), position u(t)), no
string: ``PdcBit.forces`` at the trial step, then ``PdcBit.commit`` as the integrator does for
an accepted step. References:

* constant speed: eq. (7) with θ̇ = 0 gives t_ij = Φ_ij / Ω, and eq. (6)/(8) d = v Φ / Ω;
* varying speed: an independent root-find (``scipy.optimize.brentq``) of
  φ(t) − φ(t − τ) = Φ on the exact φ, and d = u(t) − u(t − τ) on the exact u — the check
  an "equivalent representation" of the delay must pass (our history stores the rock surface
  max(u, previous surface), which equals u while u is monotone);
* stick / backward rotation / off bottom: when the bit stops or turns back the delay grows,
  cutting follows the running maximum of φ_b, and a lifted bit leaves no phantom rock.

Accuracy: the history is indexed by angle with resolution Δθ = 2π/2048; entries closer than
Δθ are merged. The tolerance on a delay is therefore max(dt, Δθ/Ω) plus one step, and the
depth tolerance is |u̇| times that — see ``test_delay_is_step_exact_at_low_speed`` for the
measured size of that merge lag.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from scipy.optimize import brentq

from drill_sim_ros.core.bit_model import BitKinematics, BitState
from drill_sim_ros.core.case import CutterConfig, PdcBitConfig
from drill_sim_ros.core.delay_history import DelayHistory
from drill_sim_ros.core.pdc_bit import PdcBit

DT = 2.0e-4
RES = 2.0 * math.pi / 2048.0  # PdcBit's history resolution (pdc_bit.py)
H0 = 2175.0  # hole depth (m) at the start
TWO_PI = 2.0 * math.pi

Fn = Callable[[float], float]


def _config(
    blades: int, *, cutters_per_blade: int = 3, wear_flat_m: float = 1.0e-3
) -> PdcBitConfig:
    """A full-redundancy layout: every blade has cutters at the same radii, 13 mm, 20° rake."""
    radii = np.linspace(0.012, 0.0825 - 0.0065, cutters_per_blade)
    cutters = tuple(
        CutterConfig(float(r), TWO_PI * b / blades, 0.0, 0.013, math.radians(20.0))
        for b in range(blades)
        for r in radii
    )
    return PdcBitConfig(
        radius_m=0.0825,
        intrinsic_specific_energy_pa=60.0e6,
        zeta=0.6,
        contact_strength_pa=60.0e6,
        wear_flat_length_m=wear_flat_m,
        friction_coefficient=0.6,
        gamma=1.0,
        predecessors=4,
        history_revolutions=4.0,
        contact_depth_m=1.0e-4,
        cutters=cutters,
    )


class Driver:
    """Steps a :class:`PdcBit` through a prescribed motion, as ``Simulation.step`` does."""

    def __init__(self, config: PdcBitConfig, phi: Fn, omega: Fn, u: Fn, v: Fn) -> None:
        self.bit = PdcBit(config, DT)
        self.phi, self.omega, self.u, self.v = phi, omega, u, v
        self.k = 0
        self.state: BitState = self.bit.initial_state(H0, self.kin(0.0), 0)

    def kin(self, t: float) -> BitKinematics:
        return BitKinematics(self.u(t), self.v(t), self.phi(t), self.omega(t))

    def step(self) -> tuple[np.ndarray, np.ndarray, float]:
        """One accepted step: (delays s, depths m, WOB N) seen at the trial of step k + 1."""
        self.k += 1
        kin = self.kin(self.k * DT)
        forces = self.bit.forces(self.state, kin)
        out = (self.bit.delays_s().copy(), self.bit.depth_m.copy(), forces.wob_n)
        self.state = self.bit.commit(self.state, kin, forces, DT)
        return out

    def run(self, n: int) -> tuple[np.ndarray, np.ndarray, float]:
        out = self.step()
        for _ in range(n - 1):
            out = self.step()
        return out


def _constant(omega: float, v: float) -> tuple[Fn, Fn, Fn, Fn]:
    return (lambda t: omega * t, lambda t: omega, lambda t: H0 + v * t, lambda t: v)


# ------------------------------------------------------------------------ constant speed


@pytest.mark.parametrize("rpm", [30.0, 60.0, 120.0, 300.0])
@pytest.mark.parametrize("blades", [4, 2, 1])  # governing predecessor Φ = 2π / blades
def test_constant_speed_delay_and_depth_match_closed_form(rpm: float, blades: int) -> None:
    """Eq. (7) at constant speed: t = Φ/Ω; eqs. (6)/(8): d = v Φ/Ω (Φ = π/2, π, 2π)."""
    omega = rpm * TWO_PI / 60.0
    v = 2.0e-3
    phi_gov = TWO_PI / blades
    drv = Driver(_config(blades), *_constant(omega, v))
    n = int((phi_gov / omega + 0.3) / DT)  # past the flat start, well inside the history span
    tol_t = RES / omega + 1.5 * DT
    drv.run(n)
    for _ in range(3):  # a few later steps, not just one lucky one
        delays, depths, _w = drv.run(37)
        np.testing.assert_allclose(delays, phi_gov / omega, rtol=0.0, atol=tol_t)
        np.testing.assert_allclose(depths, v * phi_gov / omega, rtol=0.0, atol=v * tol_t)


@pytest.mark.parametrize("rpm", [10.0, 60.0, 300.0])
def test_history_lookup_gives_constant_speed_delay_for_every_predecessor(rpm: float) -> None:
    """``DelayHistory`` + ``history_lookup`` directly: step(φ − Φ) = n − Φ/(Ω dt), surface
    u(t − Φ/Ω), slope ds/dθ = v/Ω, for Φ = π/2, π, 2π (eq. 7 at constant speed)."""
    omega = rpm * TWO_PI / 60.0
    v = 1.0e-3
    span = 4.0 * TWO_PI
    hist = DelayHistory(span, RES, math.pi / 2.0)
    hist.reset_flat(0.0, H0, 0, span)
    capacity = hist.capacity
    n = int(1.3 * TWO_PI / omega / DT)
    for k in range(1, n + 1):
        hist.push(omega * k * DT, H0 + v * k * DT, k)
    assert hist.capacity == capacity and hist.count <= capacity
    tol_t = RES / omega + DT
    for phi in (math.pi / 2.0, math.pi, TWO_PI):
        surface, step, slope, found = hist.lookup(omega * n * DT - phi)
        assert found
        assert abs((n - step) * DT - phi / omega) <= tol_t
        assert abs((H0 + v * n * DT - surface) - v * phi / omega) <= v * tol_t
        assert slope == pytest.approx(v / omega, rel=1e-3)  # H0 ≈ 2 km: ~1e-13 m rounding
    # The ring covers at least the stated span; beyond its oldest entry it says so instead of
    # extrapolating (the cutter then rests on its own groove, d = 0).
    oldest = hist.angle[(hist.head - hist.count + 1) % capacity]
    assert hist.newest_angle_rad - oldest >= span
    assert hist.lookup(oldest)[3]
    assert not hist.lookup(oldest - 1e-9)[3]


def test_delay_is_step_exact_at_low_speed() -> None:
    """Constant-speed closed form t = Φ/Ω to one solver step at 10 rpm."""
    omega = 10.0 * TWO_PI / 60.0
    span = 4.0 * TWO_PI
    hist = DelayHistory(span, RES, math.pi / 2.0)
    hist.reset_flat(0.0, H0, 0, span)
    n = int(1.3 * TWO_PI / omega / DT)
    for k in range(1, n + 1):
        hist.push(omega * k * DT, H0 + 1e-3 * k * DT, k)
    _s, step, _sl, _f = hist.lookup(omega * n * DT - math.pi / 2.0)
    assert abs((n - step) - math.pi / 2.0 / omega / DT) <= 1.0


# ------------------------------------------------------------------------ varying speed


def test_varying_speed_delay_matches_root_find_and_depth_matches_u_difference() -> None:
    """φ = Ω t + A sin(w t) (monotone), u = u0 + v t + B (1 − cos(w_u t)) (monotone): the
    delays equal the brentq root of φ(t) − φ(t − τ) = Φ and d = u(t) − u(t − τ) (eqs. 6–8)."""
    omega, amp, w = TWO_PI, 0.6, 4.0  # φ̇ = Ω + A w cos(w t) ∈ [3.9, 8.7] rad/s
    v, b, wu = 2.0e-3, 1.0e-4, 7.0  # u̇ = v + B w_u sin(w_u t) > 0

    def phi(t: float) -> float:
        return omega * t + amp * math.sin(w * t)

    def dphi(t: float) -> float:
        return omega + amp * w * math.cos(w * t)

    def u(t: float) -> float:
        return H0 + v * t + b * (1.0 - math.cos(wu * t))

    def du(t: float) -> float:
        return v + b * wu * math.sin(wu * t)

    assert omega - amp * w > 0.0 and v - b * wu > 0.0
    drv = Driver(_config(4), phi, dphi, u, du)
    drv.run(int(1.5 / DT))
    checked = 0
    for _ in range(40):
        delays, depths, _w = drv.run(97)
        t = drv.k * DT
        tau = brentq(lambda s, t=t: phi(t) - phi(t - s) - math.pi / 2.0, 1e-6, 2.0, xtol=1e-12)
        slowest = min(dphi(t - s) for s in np.linspace(0.0, tau, 50))
        tol_t = RES / slowest + 1.5 * DT
        np.testing.assert_allclose(delays, tau, rtol=0.0, atol=tol_t)
        np.testing.assert_allclose(depths, u(t) - u(t - tau), rtol=0.0, atol=3.0 * v * tol_t)
        checked += 1
    assert checked == 40


# ------------------------------------------------------------------------ stick, backward


def test_stick_delay_grows_linearly_history_bounded_depth_is_groove() -> None:
    """Stick: φ held for 12 s while u creeps: t_ij = t − t_pass grows at 1 s/s,
    the ring buffer neither grows nor moves, d = u(now) − u(t_pass) (the cutter presses into
    the groove it left); eq. (7) with φ(t) − φ(t − τ) = Φ satisfied at the last pass."""
    omega, v, creep = TWO_PI, 2.0e-3, 1.0e-4
    t_stop = 2.0
    stick_s = 12.0

    def phi(t: float) -> float:
        return omega * min(t, t_stop)

    def dphi(t: float) -> float:
        return omega if t < t_stop else 0.0

    def u(t: float) -> float:
        return H0 + v * min(t, t_stop) + creep * max(t - t_stop, 0.0)

    def du(t: float) -> float:
        return v if t < t_stop else creep

    drv = Driver(_config(4), phi, dphi, u, du)
    drv.run(round(t_stop / DT))
    hist = drv.bit.history
    capacity, count, head = hist.capacity, hist.count, hist.head
    t_pass = t_stop - (math.pi / 2.0) / omega  # when the bit was at φ_stop − Φ_min
    tol_t = RES / omega + 1.5 * DT
    previous = None
    for _ in range(6):
        delays, depths, wob = drv.run(round(stick_s / 6 / DT))
        t = drv.k * DT
        np.testing.assert_allclose(delays, t - t_pass, rtol=0.0, atol=tol_t)
        np.testing.assert_allclose(depths, u(t) - u(t_pass), rtol=0.0, atol=v * tol_t)
        assert wob > 0.0
        if previous is not None:
            assert delays[0] - previous == pytest.approx(stick_s / 6, abs=2 * DT)
        previous = delays[0]
        assert (hist.capacity, hist.count, hist.head) == (capacity, count, head)
    assert hist.angle.size == capacity


def test_backward_rotation_makes_no_new_surface_and_keeps_depth() -> None:
    """Turning back (cutting follows the running max of φ): no new history entries, the
    running max is frozen, and for fixed u the depth stays what it was at the turn-around;
    turning forward again, cutting resumes only past the old maximum."""
    omega, v = TWO_PI, 2.0e-3
    t_turn, back_s = 2.0, 0.5

    def phi(t: float) -> float:
        return omega * t if t <= t_turn else omega * t_turn - 0.5 * omega * (t - t_turn)

    def dphi(t: float) -> float:
        return omega if t <= t_turn else -0.5 * omega

    def u(t: float) -> float:
        return H0 + v * min(t, t_turn)

    def du(t: float) -> float:
        return v if t <= t_turn else 0.0

    drv = Driver(_config(4), phi, dphi, u, du)
    _d, depth_turn, _w = drv.run(round(t_turn / DT))
    hist = drv.bit.history
    count, head = hist.count, hist.head
    newest = hist.newest_angle_rad
    surface = hist.surface.copy()
    for _ in range(5):
        _d, depths, _w = drv.run(round(back_s / 5 / DT))
        assert drv.state.max_angle_rad == pytest.approx(omega * t_turn)
        np.testing.assert_allclose(depths, depth_turn, rtol=0.0, atol=1e-12)
        assert (hist.count, hist.head, hist.newest_angle_rad) == (count, head, newest)
        np.testing.assert_array_equal(hist.surface, surface)
    assert phi(drv.k * DT) < omega * t_turn - 1.0  # really turned back by more than a radian
    assert abs(depth_turn[0] - v * (math.pi / 2.0) / omega) < v * (RES / omega + 2 * DT)


# ------------------------------------------------------------------------ off bottom


def test_no_phantom_rock_after_rotating_off_bottom() -> None:
    """A bit that rotates 10 mm off bottom for 3 s, then is lowered at 5 mm/s, cuts nothing
    until its MD reaches the original hole depth, then d = u − max(h0, u(t − Φ/Ω)) (eq. 6/8
    against rock that exists — no rock at the bit's own off-bottom height)."""
    omega, lift, v = TWO_PI, 0.01, 5.0e-3
    t_lower = 3.0

    def u(t: float) -> float:
        return H0 - lift + v * max(t - t_lower, 0.0)

    def du(t: float) -> float:
        return v if t > t_lower else 0.0

    drv = Driver(_config(4), lambda t: omega * t, lambda t: omega, u, du)
    assert drv.state.hole_depth_m == H0 and drv.kin(0.0).md_m == H0 - lift
    t_touch = t_lower + lift / v  # bit MD back at H0
    tau = (math.pi / 2.0) / omega
    seen_positive = False
    while drv.k * DT < t_touch + 1.5:
        _d, depths, wob = drv.step()
        t = drv.k * DT
        if t < t_touch - DT:
            assert np.all(depths == 0.0), f"phantom cut at t = {t:.4f} s, u − h0 = {u(t) - H0}"
            assert wob == 0.0
        elif t > t_touch + 2 * DT:
            expected = u(t) - max(H0, u(t - tau))
            np.testing.assert_allclose(depths, expected, rtol=0.0, atol=v * (RES / omega + 2 * DT))
            seen_positive |= bool(depths.min() > 0.0)
    assert seen_positive
    assert drv.state.hole_depth_m > H0 + 0.5 * v * 1.5


def test_cutter_with_no_history_reaching_back_has_zero_depth() -> None:
    """A cutter whose predecessors are older than the history cuts nothing."""
    bit = PdcBit(_config(4), DT)
    state = bit.initial_state(H0, BitKinematics(H0, 0.0, 0.0, TWO_PI), 0)
    short = DelayHistory(math.pi / 4.0, RES, math.pi / 2.0)  # shorter than Φ_min = π/2
    short.reset_flat(0.0, H0, 0, math.pi / 4.0)
    bit.history = short
    forces = bit.forces(state, BitKinematics(H0 + 1e-3, 0.0, 1e-3, TWO_PI))
    assert np.all(np.isfinite(bit.depth_m))
    assert np.all(bit.depth_m == 0.0)
    assert forces.wob_n == 0.0
