"""The step worker (``solver.threads: 2``) changes who computes, never what is computed.

Reference: the single-threaded compiled loop (``solver.threads: 1``), whose step does the
predictor's K0 product itself — with a worker the trajectory must be the same bit for bit,
through start-up, tagging and drilling, however the steps are batched; and the worker must
actually do the products (else the test would compare the single thread with itself).
"""

from __future__ import annotations

import dataclasses
import os
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from drill_sim_ros.core.case import Case, case_from_mapping, load_case_mapping
from drill_sim_ros.core.case_scaling import scale_case_mapping
from drill_sim_ros.core.errors import CaseError
from drill_sim_ros.core.simulation import Simulation
from drill_sim_ros.core.step_worker import usable_threads

pytestmark = pytest.mark.skipif(
    usable_threads(2) < 2, reason="the process has one CPU: no worker is started there"
)


def _threads(case: Case, threads: int) -> Case:
    return dataclasses.replace(case, solver=dataclasses.replace(case.solver, threads=threads))


@pytest.fixture(scope="module")
def short_case() -> Case:
    mapping = scale_case_mapping(load_case_mapping(None), 0.4)
    mapping["top_drive"]["ramp_rpm_per_s"] = 120.0
    mapping["hoist"]["tag_speed_m_s"] = 0.1
    return case_from_mapping(mapping, "short")


def test_worker_gives_the_single_thread_trajectory_bit_for_bit(short_case: Case) -> None:
    one = Simulation(_threads(short_case, 1))
    two = Simulation(_threads(short_case, 2))
    assert one.threads == 1 and two.threads == 2
    steps = int(4.0 / one.dt_s)
    one.advance(steps)
    # uneven batches, with pauses long enough for the worker to park between some of them
    two.advance(1)
    two.advance(37)
    time.sleep(0.05)
    two.advance(steps - 38 - 500)
    two.advance(500)
    assert two.sample().bit.on_bottom, "the comparison must cover PDC drilling"
    assert np.array_equal(one.state.q, two.state.q)
    assert np.array_equal(one.state.v, two.state.v)
    assert np.array_equal(one.state.a, two.state.a)
    assert one.total_iterations == two.total_iterations
    assert one.worker_tasks == 0
    # The worker did products (on an idle machine nearly all: it takes each task while the
    # step does the string's forces); the rest were the step's own, the worker descheduled
    # by other load or still waking — which share is the scheduler's, the steps are the same.
    assert two.worker_tasks > 0


def _thread_cpu_s(native_id: int) -> float:
    """User + system CPU time of one thread of this process (Linux /proc)."""
    fields = Path(f"/proc/self/task/{native_id}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux /proc")
def test_worker_parks_between_advances(short_case: Case) -> None:
    sim = Simulation(_threads(short_case, 2))
    sim.advance(2000)
    workers = [t for t in threading.enumerate() if t.name == "drill-sim-step-worker"]
    assert workers and all(t.native_id is not None for t in workers)
    time.sleep(0.2)  # past its linger (≈ 0.5 ms)
    before = {t.native_id: _thread_cpu_s(t.native_id) for t in workers if t.native_id}
    time.sleep(1.0)
    after = {tid: _thread_cpu_s(tid) for tid in before}
    # A spinning worker would use the whole second; a parked one nothing (clock ticks 10 ms).
    assert max(after[tid] - before[tid] for tid in before) < 0.05


def test_closed_worker_leaves_one_thread_and_the_same_steps(short_case: Case) -> None:
    one = Simulation(_threads(short_case, 1))
    two = Simulation(_threads(short_case, 2))
    one.advance(3000)
    two.advance(1500)
    two.close_worker()
    assert two.threads == 1
    served = two.worker_tasks
    two.advance(1500)
    assert two.worker_tasks == served
    assert np.array_equal(one.state.q, two.state.q)


@pytest.mark.parametrize("value", [0, 3, 1.5, "two"])
def test_threads_key_refuses_impossible_values(value: object) -> None:
    mapping = load_case_mapping(None)
    mapping["solver"]["threads"] = value
    with pytest.raises(CaseError, match="threads"):
        case_from_mapping(mapping, "bad")


def test_threads_default_is_two() -> None:
    mapping = load_case_mapping(None)
    del mapping["solver"]["threads"]
    assert case_from_mapping(mapping, "default").solver.threads == 2
