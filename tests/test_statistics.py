"""The run statistics' solver indicators: steps accepted without convergence, largest ratio.

Reference values are hand counts of the steps fed in (no physics involved).
"""

from __future__ import annotations

import numpy as np
import pytest

from drill_sim_ros.core.statistics import StatisticsAccumulator


def _add(acc: StatisticsAccumulator, *, converged: bool, ratio: float) -> None:
    n = 6 * 2
    zeros = np.zeros(n)
    acc.add_state(
        zeros, zeros, zeros, np.zeros(2), np.array([1], dtype=np.int64),
        td_torque_n_m=0.0, hook_load_n=0.0, surface_wob_n=0.0, wob_n=0.0, tob_n_m=0.0,
        rop_m_s=0.0, bit_omega_rad_s=1.0, on_bottom=True, stuck=False,
        near_bit_axial_velocity_m_s=0.0, converged=converged, correction_ratio=ratio,
    )  # fmt: skip


def test_unconverged_steps_and_largest_correction_ratio_of_the_window() -> None:
    acc = StatisticsAccumulator(("p",), (10.0,), 1e-4)
    empty = acc.result()
    assert (empty.nonconverged_steps, empty.nonconverged_fraction) == (0, 0.0)
    assert empty.max_correction_ratio == 0.0
    for converged, ratio in ((True, 0.3), (False, 2.5), (True, 0.8), (True, 1.0)):
        _add(acc, converged=converged, ratio=ratio)
    st = acc.result()
    assert st.steps == 4
    assert st.nonconverged_steps == 1
    assert st.nonconverged_fraction == pytest.approx(0.25)  # 1 of 4
    assert st.max_correction_ratio == 2.5
    acc.reset()  # a new window forgets the old one's worst step
    _add(acc, converged=True, ratio=0.4)
    st = acc.result()
    assert (st.nonconverged_steps, st.nonconverged_fraction, st.max_correction_ratio) == (
        0,
        0.0,
        0.4,
    )


def test_interval_peaks_are_taken_and_cleared_while_the_window_peak_stays() -> None:
    acc = StatisticsAccumulator(("p",), (10.0,), 1e-4)
    n = 6 * 2
    zeros = np.zeros(n)

    def add(a_y: float, a_z: float) -> None:
        a = np.zeros(n)
        a[6 + 1], a[6 + 2] = a_y, a_z  # the point is node 1: its lateral y, z DOFs
        acc.add_state(
            zeros, zeros, a, np.zeros(2), np.array([1], dtype=np.int64),
            td_torque_n_m=0.0, hook_load_n=0.0, surface_wob_n=0.0, wob_n=0.0, tob_n_m=0.0,
            rop_m_s=0.0, bit_omega_rad_s=1.0, on_bottom=True, stuck=False,
            near_bit_axial_velocity_m_s=0.0,
        )  # fmt: skip

    add(3.0, 4.0)  # resultant 5 (3-4-5 triangle)
    add(0.0, 1.0)
    assert acc.take_interval_peaks() == (5.0,)
    add(0.6, 0.8)  # resultant 1
    assert acc.take_interval_peaks() == (1.0,)  # the new interval forgot the 5
    assert acc.take_interval_peaks() == (0.0,)  # nothing since
    assert acc.result().points[0].peak_lateral_acceleration_m_s2 == 5.0  # the window's stays


def test_largest_contact_force_takes_the_points_between_the_nodes() -> None:
    """The window's largest wall force is the largest of the nodes' and the mid-element
    points' normal forces (both are wall contacts)."""
    acc = StatisticsAccumulator(("p",), (10.0,), 1e-4)
    _add(acc, converged=True, ratio=0.5)  # nodes: no contact
    assert acc.result().max_contact_force_n == 0.0
    acc.note_wall_forces(np.array([0.0, 1234.5, 17.0]))
    acc.note_wall_forces(np.array([]))
    assert acc.result().max_contact_force_n == 1234.5
    acc.note_wall_forces(np.array([99.0]))  # smaller: the maximum stays
    assert acc.result().max_contact_force_n == 1234.5
