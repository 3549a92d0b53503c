"""The vibration sub: anti-aliased samples and burst records (core/vibration_sub.py).

Closed forms: the mean of N samples of a sine of frequency f, dt apart, is a sine whose
amplitude is the Dirichlet kernel |sin(π f N dt) / (N sin(π f dt))| of the input's (the
discrete boxcar); a sine of amplitude A has RMS A/√2; |A sin| rises through a level below A
twice per period.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from drill_sim_ros.core.case import CaseError, load_case, override_case
from drill_sim_ros.core.model import DOF_PER_NODE
from drill_sim_ros.core.simulation import Simulation
from drill_sim_ros.core.units import G_M_S2
from drill_sim_ros.core.vibration_sub import (
    BURST_FIELDS,
    MEAN_FIELDS,
    bursts_closed,
    sense_step,
    take_means,
    vibration_sub_arrays,
)

DT_S = 2.5e-4
NODES = np.array([1], dtype=np.int64)


def _drive(sub, lateral_m_s2: np.ndarray, axial_m_s2: np.ndarray | None = None) -> list:
    """Step the sub with a lateral (y) acceleration history at node 1; the sample means
    taken every 20 steps (200 Hz)."""
    n = 12
    q = np.zeros(n)
    v = np.zeros(n)
    a = np.zeros(n)
    means = []
    for k, value in enumerate(lateral_m_s2):
        a[DOF_PER_NODE + 1] = value
        a[DOF_PER_NODE] = 0.0 if axial_m_s2 is None else axial_m_s2[k]
        sense_step(sub, q, v, a, NODES)
        if (k + 1) % 20 == 0:
            means.append(take_means(sub, np.zeros((1, MEAN_FIELDS)))[0, 1])
    return means


def test_sample_is_the_block_mean_and_a_240_hz_ring_folds_at_the_dirichlet_gain() -> None:
    """A 240 Hz wall ring sampled at 200 Hz (20 steps of 2.5e-4 s per sample): instantaneous
    samples would carry it at full amplitude as a 40 Hz alias; the block means carry the
    40 Hz alias at |sin(1.2π) / (20 sin(0.06π))| = 0.1568 of it (least-squares amplitude of the
    sampled sequence, within 1e-6)."""
    amplitude = 10.0
    f = 240.0
    t = DT_S * np.arange(1, 4001)
    signal = amplitude * np.sin(2 * math.pi * f * t)
    means = np.array(_drive(vibration_sub_arrays(1, 4000), signal))
    blocks = signal.reshape(-1, 20).mean(axis=1)
    np.testing.assert_allclose(means, blocks, rtol=0, atol=1e-12)
    gain = abs(math.sin(math.pi * f * 20 * DT_S) / (20 * math.sin(math.pi * f * DT_S)))
    assert gain == pytest.approx(0.1568, abs=1e-4)
    t_sample = DT_S * 20 * np.arange(1, means.size + 1) - 0.5 * DT_S * 19  # block centres
    basis = np.column_stack(
        (np.sin(2 * math.pi * 40.0 * t_sample), np.cos(2 * math.pi * 40.0 * t_sample))
    )
    coef, *_ = np.linalg.lstsq(basis, means, rcond=None)
    assert math.hypot(*coef) == pytest.approx(gain * amplitude, rel=1e-6)


def test_burst_rms_peak_and_shock_counts_of_a_sine() -> None:
    """A 50 Hz lateral sine of 12 g over a 1 s burst (4000 steps): RMS = A/√2 within 0.1 %,
    peak = A within 0.1 % (80 samples a period), 100 rises through 5 g and through 10 g
    (two lobes of |a| a period), none through 25 g; the axial RMS of a 2 g axial sine is
    2 g/√2. Nothing is logged before the burst closes."""
    amplitude = 12.0 * G_M_S2
    t = DT_S * np.arange(4000)
    lateral = amplitude * np.sin(2 * math.pi * 50.0 * t + 0.1)
    axial = 2.0 * G_M_S2 * np.sin(2 * math.pi * 30.0 * t)
    sub = vibration_sub_arrays(1, 4000)
    _drive(sub, lateral[:-1], axial[:-1])
    assert bursts_closed(sub) == 0
    assert np.all(sub.last == 0.0)
    _drive(sub, lateral[-1:], axial[-1:])
    assert bursts_closed(sub) == 1
    last = dict(zip(BURST_FIELDS, sub.last[0], strict=True))
    assert last["rms_lateral_m_s2"] == pytest.approx(amplitude / math.sqrt(2), rel=1e-3)
    assert last["rms_axial_m_s2"] == pytest.approx(2.0 * G_M_S2 / math.sqrt(2), rel=1e-3)
    assert last["peak_lateral_m_s2"] == pytest.approx(amplitude, rel=1e-3)
    assert (last["shocks_5g"], last["shocks_10g"], last["shocks_25g"]) == (100.0, 100.0, 0.0)


def test_simulation_samples_are_block_means_and_bursts_close_on_time() -> None:
    """On the default case the sample's acceleration is the mean of the steps' accelerations
    since the previous sample (to round-off), and a burst of 0.01 s closes every 40 steps,
    stamped at its end."""
    case = override_case(load_case(None), {"telemetry.burst_interval_s": 0.01}, "test")
    sim = Simulation(case)
    sim.set_setpoints(rpm=60.0)
    sim.advance(400)
    sim.sample()  # start a block
    node = sim.telemetry_points[1].node_index
    history = []
    for _ in range(20):
        sim.advance(1)
        history.append(sim.state.a[DOF_PER_NODE * node : DOF_PER_NODE * node + 3].copy())
    sample = sim.sample()
    np.testing.assert_allclose(
        sample.points[1].acceleration_m_s2, np.mean(history, axis=0), rtol=1e-12, atol=1e-12
    )
    assert sim.burst_steps == 40
    assert sample.burst_index == 420 // 40
    assert sample.burst_end_ns == 400 * sim.dt_ns
    assert len(sample.points[1].burst) == len(BURST_FIELDS)


@pytest.mark.parametrize("value", [0.0, -1.0, 1e-5])
def test_burst_interval_refuses_impossible_values_naming_the_key(value: float) -> None:
    with pytest.raises(CaseError) as info:
        override_case(load_case(None), {"telemetry.burst_interval_s": value}, "test")
    assert info.value.key == "telemetry.burst_interval_s"
