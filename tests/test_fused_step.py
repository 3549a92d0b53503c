"""The compiled step is the Python reference step, compiled.

Reference: the Python path (``NewmarkSolver.step`` with ``Simulation._nonlinear``) — the two
must follow the same trajectory through start-up, tagging and PDC drilling to round-off.
"""

from __future__ import annotations

import numpy as np
import pytest

from drill_sim_ros.bench import scale_case_mapping
from drill_sim_ros.core.case import case_from_mapping, load_case_mapping
from drill_sim_ros.core.simulation import Simulation


@pytest.fixture(scope="module")
def short_case():  # type: ignore[no-untyped-def]
    mapping = scale_case_mapping(load_case_mapping(None), 0.4)
    mapping["top_drive"]["ramp_rpm_per_s"] = 120.0
    mapping["hoist"]["tag_speed_m_s"] = 0.1
    return case_from_mapping(mapping, "short")


def test_fused_and_python_steps_agree_through_drilling(short_case) -> None:  # type: ignore[no-untyped-def]
    fused = Simulation(short_case)
    python = Simulation(short_case)
    python._fused = None
    assert fused._fused is not None
    steps = int(4.0 / fused.dt_s)
    fused.advance(steps)
    python.advance(steps)
    assert fused.sample().bit.on_bottom, "the comparison must cover PDC drilling"
    scale_q = float(np.abs(python.state.q).max())
    assert np.abs(fused.state.q - python.state.q).max() <= 1e-9 * scale_q
    assert np.abs(fused.state.v - python.state.v).max() <= 1e-6
    # The compiled step reports the bit forces of its last Newton iterate, the Python path
    # re-evaluates at the final state: equal within the Newton tolerance.
    assert fused.sample().bit.wob_n == pytest.approx(python.sample().bit.wob_n, rel=1e-3)
