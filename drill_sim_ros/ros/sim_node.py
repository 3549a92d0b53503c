"""The ``drill_sim`` rclpy node: real-time-scaled stepping, setpoints, telemetry, services.

One :class:`~rclpy.executors.SingleThreadedExecutor`; one timer on the **steady** clock at
:data:`TICK_HZ` (never the node clock: under ``use_sim_time`` it would only advance with the
``/clock`` this node publishes). Each tick runs the solver steps that are due
(:class:`~drill_sim_ros.ros.pacing.RealTimePacer`), publishes the decimated telemetry after
the steps it belongs to, and every ``1 / diagnostics rate`` of wall time a DiagnosticArray.
See ``docs/node.md`` for parameters, topics, services and exit codes.
"""

from __future__ import annotations

import math
import signal
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from types import FrameType
from typing import Any

import rclpy
from rcl_interfaces.msg import (
    FloatingPointRange,
    ParameterDescriptor,
    ParameterType,
    SetParametersResult,
)
from rclpy.clock import Clock, ClockType
from rclpy.context import Context
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterException,
)
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from drill_sim_ros.bag.writer import TelemetryBagWriter
from drill_sim_ros.core.case import Case, load_case
from drill_sim_ros.core.errors import (
    CaseError,
    NodeParameterError,
    SetpointError,
    SolverDivergedError,
)
from drill_sim_ros.core.simulation import Simulation
from drill_sim_ros.ros.msg_config import MsgConfig, load_msg_config
from drill_sim_ros.ros.pacing import RateMeter, RealTimePacer, TickCounters
from drill_sim_ros.ros.publishers import TelemetryOutput, qos_profile

__all__ = [
    "NODE_NAME",
    "TICK_HZ",
    "DrillSimNode",
    "NodeParameterError",
    "NodeSession",
    "Rejection",
    "build_case",
    "validate_setpoint",
]

NODE_NAME = "drill_sim"
TICK_HZ = 100.0
"""Rate of the stepping timer (Hz, steady clock)."""

REJECTION_WARN_S = 10.0
"""How long (wall s) /diagnostics shows a rejected setpoint as WARN."""

MAX_RTF = 100.0
MAX_DT_S = 0.01
MAX_DURATION_S = 1.0e7

MAX_BATCH_STEPS = 100
"""Most solver steps per compiled call (≈ 10 ms of work): bounds a tick when nothing is due."""
_NS = 1_000_000_000
_SETPOINTS = ("rpm", "wob_n")
_DOUBLE_PARAMS = ("real_time_factor", "dt_s", "rpm", "wob_n", "duration_s")


@dataclass(frozen=True, slots=True)
class Rejection:
    """The last refused setpoint.

    Attributes:
        name: ``rpm`` or ``wob_n``.
        value: the value as received.
        reason: why it was refused.
        source: ``topic``, ``parameter`` or ``schedule``.
        wall_ns: steady-clock time of the refusal (ns).
        stamp_ns: node time (sim) of the refusal (ns).
    """

    name: str
    value: float
    reason: str
    source: str
    wall_ns: int
    stamp_ns: int


def validate_setpoint(name: str, value: object, limit: float) -> str | None:
    """Why a setpoint would be refused (the core's rules), or None when it is acceptable.

    Args:
        name: ``rpm`` or ``wob_n`` (only used by callers for messages).
        value: the value.
        limit: the rig limit (``top_drive.max_rpm`` / ``hoist.max_wob_n``).
    """
    _ = name
    if isinstance(value, bool) or not isinstance(value, int | float):
        return "not a number"
    if not math.isfinite(value):
        return "not finite"
    if value < 0.0:
        return "negative"
    if value > limit:
        return f"beyond the rig limit {limit:g}"
    return None


def build_case(case_path: str, msg_config: MsgConfig, dt_s: float = 0.0) -> Case:
    """The case the node runs: the file (or embedded default), the msg_config's telemetry
    points, the ``dt_s`` override.

    Args:
        case_path: case YAML; ``""`` = the embedded default case.
        msg_config: the validated msg_config.
        dt_s: time step override (s); 0 keeps the case's.

    Raises:
        CaseError: bad case, a telemetry point outside the string, a dt that is not a whole
            number of ns, or a rate above 1/dt.
    """
    case = load_case(case_path or None)
    points = msg_config.telemetry_points
    if points is not None:
        length = float(case.string.total_length_m)
        for i, point in enumerate(points):
            key = "md_m" if point.md_m is not None else "above_bit_m"
            distance = point.md_m if point.md_m is not None else point.above_bit_m
            assert distance is not None
            if distance > length:
                raise CaseError(
                    msg_config.source,
                    f"telemetry_points[{i}].{key}",
                    f"must be within the string [0, {length:g}] m of case {case.name!r}, "
                    f"got {distance:g}",
                )
        case = replace(case, telemetry_points=points)
    if dt_s > 0.0:
        dt_ns = dt_s * 1e9
        if abs(dt_ns - round(dt_ns)) > 1e-6 or round(dt_ns) < 1:
            raise CaseError("<parameters>", "dt_s", f"must be a whole number of ns, got {dt_s!r}")
        case = replace(case, solver=replace(case.solver, dt_s=round(dt_ns) * 1e-9))
    msg_config.check_rates(float(case.solver.dt_s))
    msg_config.check_points([p.name for p in case.telemetry_points])
    return case


def _descriptor(
    description: str,
    kind: int,
    *,
    low: float | None = None,
    high: float | None = None,
    read_only: bool = False,
    constraints: str = "",
) -> ParameterDescriptor:
    d = ParameterDescriptor(
        description=description,
        type=kind,
        read_only=read_only,
        additional_constraints=constraints,
    )
    if low is not None and high is not None:
        d.floating_point_range = [FloatingPointRange(from_value=low, to_value=high, step=0.0)]
    return d


class DrillSimNode(Node):
    """The virtual rig.

    Args:
        context: rclpy context (default: the global one).
        parameter_overrides: parameter values for in-process use (``rclpy.parameter.Parameter``
            objects or a name → value mapping); command-line ``-p`` values come through the
            context's arguments as usual.

    Raises:
        NodeParameterError: a parameter is out of range or of the wrong type.
        CaseError: bad case file or msg_config (the key is named).
        BagError: ``record`` with a ``bag_path`` that exists.
    """

    def __init__(
        self,
        *,
        context: Context | None = None,
        parameter_overrides: Mapping[str, Any] | Sequence[Parameter] | None = None,
    ) -> None:
        overrides: list[Parameter] = []
        if isinstance(parameter_overrides, Mapping):
            overrides = [Parameter(k, value=v) for k, v in parameter_overrides.items()]
        elif parameter_overrides is not None:
            overrides = list(parameter_overrides)
        super().__init__(NODE_NAME, context=context, parameter_overrides=overrides)
        self._coerce_integer_overrides()
        self.recorder: TelemetryBagWriter | None = None
        self.done = False
        self.exit_code = 0
        self.stop_reason = ""
        try:
            self._setup()
        except BaseException:
            self.close_outputs()
            raise

    # ------------------------------------------------------------------------------ set-up

    def _coerce_integer_overrides(self) -> None:
        # `-p real_time_factor:=1` arrives as an integer; accept it for double parameters.
        overrides = getattr(self, "_parameter_overrides", None)
        if not isinstance(overrides, dict):
            return
        for name in _DOUBLE_PARAMS:
            param = overrides.get(name)
            if param is not None and param.type_ == Parameter.Type.INTEGER:
                overrides[name] = Parameter(name, Parameter.Type.DOUBLE, float(param.value))

    def _declare(self, name: str, default: Any, descriptor: ParameterDescriptor) -> Any:
        try:
            return self.declare_parameter(name, default, descriptor).value
        except InvalidParameterValueException as exc:
            value = self._override_value(name)
            reason = str(exc).split("Reason:", 1)[-1].strip() or str(exc)
            msg = f"parameter {name} = {value!r} refused: {reason}"
            raise NodeParameterError(msg) from None
        except InvalidParameterTypeException:
            value = self._override_value(name)
            expected = Parameter.Type(descriptor.type).name.lower()
            msg = f"parameter {name} = {value!r} refused: must be of type {expected}"
            raise NodeParameterError(msg) from None
        except ParameterException as exc:
            raise NodeParameterError(f"parameter {name}: {exc}") from None

    def _override_value(self, name: str) -> Any:
        overrides = getattr(self, "_parameter_overrides", {})
        param = overrides.get(name) if isinstance(overrides, dict) else None
        return None if param is None else param.value

    def _setup(self) -> None:
        s, d, b = (
            ParameterType.PARAMETER_STRING,
            ParameterType.PARAMETER_DOUBLE,
            ParameterType.PARAMETER_BOOL,
        )
        case_path = self._declare(
            "case",
            "",
            _descriptor("Case YAML file; '' = the embedded paper case.", s, read_only=True),
        )
        msg_config_path = self._declare(
            "msg_config",
            "",
            _descriptor(
                "Telemetry config YAML (channels, topics, rates, QoS, telemetry points); "
                "'' = the package's msg_configs/default.yaml.",
                s,
                read_only=True,
            ),
        )
        dt_s = self._declare(
            "dt_s",
            0.0,
            _descriptor(
                "Solver time step (s, a whole number of ns); 0 = the case's solver.dt_s.",
                d,
                low=0.0,
                high=MAX_DT_S,
                read_only=True,
            ),
        )
        rtf = self._declare(
            "real_time_factor",
            1.0,
            _descriptor(
                "Sim time per wall time: 1.0 = wall clock, 0.5 = half speed, 0 = as fast as "
                "possible. Settable at run time.",
                d,
                low=0.0,
                high=MAX_RTF,
            ),
        )
        self.publish_clock = bool(
            self._declare(
                "publish_clock",
                True,
                _descriptor("Publish the simulation time on /clock.", b, read_only=True),
            )
        )
        self.busy_wait = bool(
            self._declare(
                "busy_wait",
                True,
                _descriptor(
                    "Between paced ticks, poll instead of sleeping, so the solver's core stays "
                    "warm (a sleeping core costs ~25 % on the next ticks' steps). False yields "
                    "the core between ticks.",
                    b,
                    read_only=True,
                ),
            )
        )
        record = bool(
            self._declare(
                "record",
                False,
                _descriptor(
                    "Record every published message (exact bytes) to a rosbag2 MCAP bag.",
                    b,
                    read_only=True,
                ),
            )
        )
        bag_path = str(
            self._declare(
                "bag_path",
                "",
                _descriptor(
                    "Bag directory to create when record is true (must not exist); "
                    "'' = bags/run_<UTC timestamp>.",
                    s,
                    read_only=True,
                ),
            )
        )
        self.duration_s = float(
            self._declare(
                "duration_s",
                0.0,
                _descriptor(
                    "Stop (exit 0) after this much sim time (s); 0 = run until stopped.",
                    d,
                    low=0.0,
                    high=MAX_DURATION_S,
                ),
            )
        )

        self.msg_config = load_msg_config(msg_config_path or None)
        self.case = build_case(str(case_path), self.msg_config, float(dt_s))
        case = self.case
        t0 = time.perf_counter()
        self.sim = Simulation(case)
        self.setup_time_s = time.perf_counter() - t0
        sim = self.sim
        self.dt_ns = int(sim.dt_ns)
        self._limits = {"rpm": float(case.top_drive.max_rpm), "wob_n": float(case.hoist.max_wob_n)}

        rpm = self._declare(
            "rpm",
            float(case.operation.rpm),
            _descriptor(
                "Top-drive speed setpoint (rev/min); settable at run time, same rules as "
                "/drill/setpoint/rpm.",
                d,
                low=0.0,
                high=self._limits["rpm"],
                constraints="finite, >= 0, <= the case's top_drive.max_rpm",
            ),
        )
        wob = self._declare(
            "wob_n",
            float(case.operation.wob_n),
            _descriptor(
                "Weight-on-bit setpoint (N); settable at run time, same rules as "
                "/drill/setpoint/wob.",
                d,
                low=0.0,
                high=self._limits["wob_n"],
                constraints="finite, >= 0, <= the case's hoist.max_wob_n",
            ),
        )
        sim.set_setpoints(rpm=float(rpm), wob_n=float(wob))

        if record:
            from drill_sim_ros.cli import default_bag_path

            path = Path(bag_path) if bag_path else default_bag_path()
            if path.parent != Path(""):
                path.parent.mkdir(parents=True, exist_ok=True)
            self.recorder = TelemetryBagWriter(
                path,
                [p.name for p in sim.telemetry_points],
                int(sim.blade_count),
                custom_data={
                    "recorded_by": "drill_sim_node (in-node recording, exact published bytes)",
                    "case": str(case.name),
                    "case_source": str(case.source),
                    "msg_config": self.msg_config.source,
                    "dt_s": f"{sim.dt_s:g}",
                },
            )
        self.output = TelemetryOutput(
            self, self.msg_config, sim, self.publish_clock, recorder=self.recorder
        )

        # State.
        self.time_offset_ns = 0
        self.paused = False
        self.diverged: str | None = None
        self.rejection: Rejection | None = None
        self.rejected_count = 0
        self.accepted_count = 0
        self.counters = TickCounters()
        self.steps_done = 0
        self._settle_step = max(0, round(case.operation.statistics_start_s / sim.dt_s))
        self._settled = self._settle_step == 0
        self._schedule: list[tuple[int, float | None, float | None]] = []
        self._step_hooks: list[Callable[[DrillSimNode], None]] = []
        self._burst_limit = self.output.burst_limit_steps()
        self._syncing_param = False
        self._bit_omega = [math.inf, -math.inf, 0.0, 0]  # window min, max, sum, count
        self._period_ns = round(_NS / TICK_HZ)
        now = time.perf_counter_ns()
        self.pacer = RealTimePacer(self.dt_ns, float(rtf))
        self.meter = RateMeter(now)
        self._last_tick_ns: int | None = None
        self._first_tick_ns: int | None = None
        diag_rate = self.output.diagnostics_rate_hz
        self._diag_period_ns = round(_NS / diag_rate) if diag_rate > 0 else 0
        self._next_diag_ns = now + self._diag_period_ns
        self._last_window_rtf = math.nan

        # Inputs, services, parameters at run time, the steady timer.
        for name, attr in (("rpm", "rpm"), ("wob", "wob_n")):
            cfg = self.msg_config.input(name)
            self.create_subscription(
                Float64, cfg.topic, self._setpoint_callback(attr), qos_profile(cfg.qos)
            )
        self.create_service(Trigger, "~/reset", self._srv_reset)
        self.create_service(Trigger, "~/pause", self._srv_pause)
        self.create_service(Trigger, "~/resume", self._srv_resume)
        self.add_pre_set_parameters_callback(self._pre_set_parameters)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._timer = self.create_timer(
            1.0 / TICK_HZ, self._on_tick, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )

        self.output.publish_clock_now(self.stamp_ns)
        self.output.publish_well_path(sim, self.time_offset_ns)
        rate = self.pacer.real_time_factor
        self.get_logger().info(
            f"case {case.name!r}: {sim.n_nodes} nodes, {sim.n_dofs} dofs, "
            f"dt {sim.dt_s * 1e6:g} us, setup {self.setup_time_s:.1f} s; real_time_factor "
            f"{'as fast as possible' if rate == 0 else f'{rate:g}'}; "
            f"{len(self.output.topics)} topics (msg_config {self.msg_config.source})"
            + (f"; recording to {self.recorder.path}" if self.recorder is not None else "")
        )

    # ------------------------------------------------------------------------------ time

    @property
    def stamp_ns(self) -> int:
        """Node time = stamps (ns): sim time, continued across resets."""
        return self.time_offset_ns + int(self.sim.time_ns)

    # ------------------------------------------------------------------------------ setpoints

    def apply_setpoint(self, name: str, value: float, source: str = "topic") -> str | None:
        """Validate and apply a setpoint (the one path for topics, parameters and schedules).

        A refused value never reaches the solver: the previous setpoint stays, a warning is
        logged and ``/diagnostics`` shows it.

        Args:
            name: ``rpm`` (rev/min) or ``wob_n`` (N).
            value: the value.
            source: where it came from (for the warning).

        Returns:
            None when applied, else the reason it was refused.
        """
        try:
            if name == "rpm":
                self.sim.set_setpoints(rpm=value)
            elif name == "wob_n":
                self.sim.set_setpoints(wob_n=value)
            else:
                raise SetpointError(name, value, "unknown setpoint")
        except SetpointError as err:
            self._reject(name, value, err.message, source)
            return err.message
        self.accepted_count += 1
        if source != "parameter":
            self._sync_parameter(name, float(value))
        return None

    def _setpoint_callback(self, name: str) -> Callable[[Any], None]:
        def callback(msg: Any) -> None:
            self.apply_setpoint(name, float(msg.data), "topic")

        return callback

    def _reject(self, name: str, value: Any, reason: str, source: str) -> None:
        self.rejection = Rejection(
            name=name,
            value=value,
            reason=reason,
            source=source,
            wall_ns=time.perf_counter_ns(),
            stamp_ns=self.stamp_ns,
        )
        self.rejected_count += 1
        unit = "rev/min" if name == "rpm" else "N"
        current = self.sim.rpm_setpoint if name == "rpm" else self.sim.wob_setpoint_n
        self.get_logger().warning(
            f"setpoint {name} = {value!r} ({source}) refused: {reason}; keeping {current:g} {unit}"
        )

    def _sync_parameter(self, name: str, value: float) -> None:
        self._syncing_param = True
        try:
            self.set_parameters([Parameter(name, Parameter.Type.DOUBLE, value)])
        finally:
            self._syncing_param = False

    def _pre_set_parameters(self, parameters: list[Parameter]) -> list[Parameter]:
        out = []
        for param in parameters:
            if param.name in _DOUBLE_PARAMS and param.type_ == Parameter.Type.INTEGER:
                param = Parameter(param.name, Parameter.Type.DOUBLE, float(param.value))
            if param.name in _SETPOINTS and not self._syncing_param:
                reason = validate_setpoint(param.name, param.value, self._limits[param.name])
                if reason is not None:  # rclpy's range check refuses it next; show it here
                    self._reject(param.name, param.value, reason, "parameter")
            out.append(param)
        return out

    def _on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        for param in parameters:
            if param.name in _SETPOINTS and not self._syncing_param:
                reason = self.apply_setpoint(param.name, float(param.value), "parameter")
                if reason is not None:
                    return SetParametersResult(successful=False, reason=reason)
            elif param.name == "real_time_factor":
                value = float(param.value)
                if not (math.isfinite(value) and 0.0 <= value <= MAX_RTF):
                    return SetParametersResult(
                        successful=False, reason=f"must be 0..{MAX_RTF:g}, got {value!r}"
                    )
                self.pacer.set_factor(value, time.perf_counter_ns(), self.steps_done)
            elif param.name == "duration_s":
                self.duration_s = float(param.value)
        return SetParametersResult(successful=True)

    def schedule_setpoints(self, rows: Iterable[tuple[float, float | None, float | None]]) -> None:
        """Apply setpoints at given node times (sim s since the start; resets do not rewind it).

        Args:
            rows: (time_s, rpm or None, wob_n or None), any order.
        """
        for t, rpm, wob in rows:
            self._schedule.append((round(t * _NS), rpm, wob))
        self._schedule.sort(key=lambda r: r[0])

    def add_step_hook(self, hook: Callable[[DrillSimNode], None]) -> None:
        """Call ``hook(node)`` after every solver step (in-process tools, tests)."""
        self._step_hooks.append(hook)

    # ------------------------------------------------------------------------------ services

    def _srv_reset(self, request: Any, response: Any) -> Any:
        _ = request
        self.reset()
        response.success = True
        response.message = (
            f"reset to the static initial state at t = {self.stamp_ns / _NS:.6f} s "
            f"(setpoints kept: {self.sim.rpm_setpoint:g} rev/min, {self.sim.wob_setpoint_n:g} N)"
        )
        return response

    def _srv_pause(self, request: Any, response: Any) -> Any:
        _ = request
        was = self.paused
        self.pause()
        response.success = True
        response.message = "already paused" if was else f"paused at t = {self.stamp_ns / _NS:.6f} s"
        return response

    def _srv_resume(self, request: Any, response: Any) -> Any:
        _ = request
        was = self.paused
        self.resume()
        response.success = True
        response.message = "resumed" if was else "not paused"
        return response

    def reset(self) -> None:
        """Back to the static initial state; the stamps keep counting from the current time."""
        self.time_offset_ns = self.stamp_ns
        self.sim.reset()
        self.diverged = None
        self._settled = self._settle_step == 0
        self.pacer.anchor(time.perf_counter_ns(), self.steps_done)
        self.output.publish_clock_now(self.stamp_ns)
        self.get_logger().info(f"reset at t = {self.stamp_ns / _NS:.6f} s")

    def pause(self) -> None:
        """Stop stepping (telemetry and /clock stop; diagnostics go on)."""
        if not self.paused:
            self.paused = True
            self.meter.pause(time.perf_counter_ns())

    def resume(self) -> None:
        """Step again from where it paused (no catch-up of the paused time)."""
        if self.paused:
            self.paused = False
            now = time.perf_counter_ns()
            self.meter.resume(now)
            self.pacer.anchor(now, self.steps_done)

    @property
    def keeps_core_warm(self) -> bool:
        """Whether the spin loop should poll rather than sleep now (``busy_wait``, paced,
        stepping)."""
        return (
            self.busy_wait
            and self.pacer.real_time_factor > 0.0
            and not (self.paused or self.done or self.diverged is not None)
        )

    def request_stop(self, reason: str = "stop requested", exit_code: int = 0) -> None:
        """Ask the spin loop to end (signal handlers call this)."""
        if not self.done:
            self.stop_reason = reason
            self.exit_code = exit_code
        self.done = True

    # ------------------------------------------------------------------------------ stepping

    def _on_tick(self) -> None:
        t0 = time.perf_counter_ns()
        c = self.counters
        c.ticks += 1
        if self._last_tick_ns is not None:
            gap = t0 - self._last_tick_ns
            if gap > 1.5 * self._period_ns:
                c.dropped_ticks += round(gap / self._period_ns) - 1
        else:
            # Pacing and the achieved factor count from the first tick, not from construction
            # (set-up and the first publications are not time the solver fell behind).
            self._first_tick_ns = t0
            self.pacer.anchor(t0, self.steps_done)
            self.meter = RateMeter(t0)
            if self.paused:
                self.meter.pause(t0)
        self._last_tick_ns = t0
        if not (self.paused or self.done or self.diverged is not None):
            self._run_steps(t0)
        if self._diag_period_ns and t0 >= self._next_diag_ns:
            self._next_diag_ns += self._diag_period_ns * max(
                1, (t0 - self._next_diag_ns) // self._diag_period_ns + 1
            )
            p0 = time.perf_counter_ns()
            self.publish_diagnostics(t0)
            c.publish_ns += time.perf_counter_ns() - p0
        t1 = time.perf_counter_ns()
        c.tick_ns += t1 - t0
        c.max_tick_ns = max(c.max_tick_ns, t1 - t0)
        assert self._first_tick_ns is not None
        c.wall_ns = t1 - self._first_tick_ns

    def _run_steps(self, t0: int) -> None:
        c = self.counters
        due = self.pacer.due_steps(t0, self.steps_done)
        if due == 0:
            return
        # As fast as possible: leave a fifth of each period to the executor (services,
        # setpoints, in-process subscribers; rclpy takes one message per subscription per
        # wait), and publish no more per tick than the topics' keep-last depths hold.
        deadline = t0 + (self._period_ns if due is not None else self._period_ns * 4 // 5)
        limit = due if due is not None else self._burst_limit
        sim = self.sim
        output = self.output
        n = 0
        clock = time.perf_counter_ns
        try:
            while n < limit:
                # Run up to the next step where anything happens (a publish, the schedule, the
                # statistics window, the end) in one compiled call; events are checked after it
                # exactly as after a single step.
                k = min(limit - n, self._steps_to_next_event())
                s0 = clock()
                start = sim.step_count
                try:
                    sim.advance(k)
                finally:
                    taken = sim.step_count - start
                    n += taken
                    self.steps_done += taken
                    c.solver_ns += clock() - s0
                s1 = clock()
                self._after_step()
                if output.after_step(sim, self.time_offset_ns):
                    bit = output.last_sample.bit.angular_velocity_rad_s
                    w = self._bit_omega
                    w[0] = min(w[0], bit)
                    w[1] = max(w[1], bit)
                    w[2] += bit
                    w[3] += 1
                s2 = clock()
                c.publish_ns += s2 - s1
                if self.done or s2 >= deadline:
                    break
        except SolverDivergedError as err:
            self.diverged = str(err)
            self.get_logger().error(f"{err}; stepping stopped (call ~/reset to start again)")
            self.publish_diagnostics(clock())
            if self.duration_s > 0.0:
                self.request_stop(str(err), exit_code=3)
        finally:
            c.steps += n
            c.stepping_ticks += 1
            if due is not None and n < due and not self.done:
                c.late_ticks += 1
            self.meter.add_sim(n * self.dt_ns)

    def _steps_to_next_event(self) -> int:
        """Solver steps until the next step after which the node must act (≥ 1)."""
        sim = self.sim
        if self._step_hooks:
            return 1
        k = min(MAX_BATCH_STEPS, self.output.steps_to_next_output(sim.step_count))
        if not self._settled:
            k = min(k, max(1, self._settle_step - sim.step_count))
        dt_ns = sim.dt_ns
        stamp = self.stamp_ns
        if self._schedule:
            k = min(k, max(1, -(-(self._schedule[0][0] - stamp) // dt_ns)))
        if self.duration_s > 0.0:
            k = min(k, max(1, -(-(round(self.duration_s * _NS) - stamp) // dt_ns)))
        return int(k)

    def _after_step(self) -> None:
        sim = self.sim
        if not self._settled and sim.step_count >= self._settle_step:
            sim.reset_statistics()
            self._settled = True
        schedule = self._schedule
        if schedule:
            t = self.stamp_ns
            while schedule and schedule[0][0] <= t:
                _, rpm, wob = schedule.pop(0)
                if rpm is not None:
                    self.apply_setpoint("rpm", rpm, "schedule")
                if wob is not None:
                    self.apply_setpoint("wob_n", wob, "schedule")
        for hook in self._step_hooks:
            hook(self)
        if self.duration_s > 0.0 and self.stamp_ns >= round(self.duration_s * _NS):
            self.request_stop(f"duration_s = {self.duration_s:g} s of sim time reached")

    # ------------------------------------------------------------------------------ diagnostics

    def diagnostics_status(self, now_ns: int) -> list[tuple[str, int, str, dict[str, str]]]:
        """The /diagnostics entries now (see docs/node.md)."""
        sim = self.sim
        target = self.pacer.real_time_factor
        window = self.meter.window(now_ns)
        total = self.meter.total(now_ns)
        self._last_window_rtf = window
        c = self.counters
        rt_values = {
            "target_real_time_factor": f"{target:g}",
            "achieved_real_time_factor": f"{window:.4g}",
            "achieved_real_time_factor_total": f"{total:.4g}",
            "sim_time_s": f"{sim.time_s:.6f}",
            "stamp_s": f"{self.stamp_ns / _NS:.6f}",
            "paused": str(self.paused).lower(),
            "steps": str(self.steps_done),
            "late_ticks": str(c.late_ticks),
            "dropped_ticks": str(c.dropped_ticks),
            "lag_resets": str(self.pacer.lag_resets),
            "solver_share_of_wall": f"{c.solver_ns / max(c.wall_ns, 1):.3f}",
            "publish_share_of_wall": f"{c.publish_ns / max(c.wall_ns, 1):.3f}",
        }
        if self.paused:
            rt = (0, "paused", rt_values)
        elif target > 0 and math.isfinite(window) and window < 0.95 * target:
            rt = (1, f"behind real time: achieved {window:.3g} of {target:g}", rt_values)
        else:
            rt = (0, "ok" if target > 0 else "as fast as possible", rt_values)

        stats = sim.statistics()
        sample = sim.sample()
        solver_values = {
            "newton_iterations": str(sample.newton_iterations),
            "converged": str(bool(sample.converged)).lower(),
            "nonconverged_steps": str(stats.nonconverged_steps),
            "refactorizations": str(stats.refactorizations),
            "dt_s": f"{sim.dt_s:g}",
        }
        if self.diverged is not None:
            solver = (2, f"diverged: {self.diverged}", solver_values)
        elif not sample.converged:
            solver = (1, "last step accepted without convergence", solver_values)
        else:
            solver = (0, "ok", solver_values)

        w = self._bit_omega
        ssi_window = (w[1] - w[0]) / (2.0 * (w[2] / w[3])) if w[3] and w[2] / w[3] > 0 else math.nan
        self._bit_omega = [math.inf, -math.inf, 0.0, 0]
        drilling_values = {
            "stick_slip_severity": f"{stats.stick_slip_severity:.4g}",
            "stick_slip_severity_window": f"{ssi_window:.4g}",
            "stuck_fraction": f"{stats.stuck_fraction:.4g}",
            "bounce_count": str(stats.bounce_count),
            "contact_count": str(sample.contact_count),
            "max_contact_force_n": f"{sample.max_contact_force_n:.6g}",
            "on_bottom": str(bool(sample.bit.on_bottom)).lower(),
            "bit_speed_rad_s": f"{sample.bit.angular_velocity_rad_s:.6g}",
            "wob_n": f"{sample.bit.wob_n:.6g}",
            "statistics_window_s": f"{stats.sim_time_s:.3f}",
        }
        ssi = stats.stick_slip_severity
        if math.isfinite(ssi) and ssi >= 1.0:
            drilling = (1, f"stick-slip (SSI {ssi:.2f})", drilling_values)
        else:
            drilling = (0, "ok", drilling_values)

        sp_values = {
            "rpm": f"{sim.rpm_setpoint:g}",
            "wob_n": f"{sim.wob_setpoint_n:g}",
            "accepted": str(self.accepted_count),
            "rejected": str(self.rejected_count),
        }
        rej = self.rejection
        if rej is not None:
            sp_values.update(
                {
                    "last_rejected_name": rej.name,
                    "last_rejected_value": repr(rej.value),
                    "last_rejected_reason": rej.reason,
                    "last_rejected_source": rej.source,
                    "last_rejected_stamp_s": f"{rej.stamp_ns / _NS:.6f}",
                }
            )
        if rej is not None and now_ns - rej.wall_ns < REJECTION_WARN_S * _NS:
            text = f"rejected {rej.name} = {rej.value!r}: {rej.reason}"
            setpoints = (1, text, sp_values)
        else:
            setpoints = (0, "ok", sp_values)
        return [
            ("drill_sim: real time", *rt),
            ("drill_sim: solver", *solver),
            ("drill_sim: drilling", *drilling),
            ("drill_sim: setpoints", *setpoints),
        ]

    def publish_diagnostics(self, now_ns: int | None = None) -> None:
        """Publish (and record) /diagnostics now."""
        now = time.perf_counter_ns() if now_ns is None else now_ns
        self.output.publish_diagnostics(self.stamp_ns, self.diagnostics_status(now))

    # ------------------------------------------------------------------------------ shutdown

    def close_outputs(self) -> None:
        """Final diagnostics into the bag, then close it (readable, every message kept)."""
        recorder = self.recorder
        if recorder is None or recorder.closed:
            return
        try:
            if getattr(self, "output", None) is not None and self.context.ok():
                self.publish_diagnostics()
        except Exception as exc:  # never lose the bag over a last diagnostics message
            self.get_logger().warning(f"final diagnostics not written: {exc}")
        finally:
            recorder.close()

    def bench_summary(self) -> dict[str, Any]:
        """Counters of the run so far: achieved RTF, shares of the tick, late/dropped ticks.

        The achieved factor is sim time over wall time both taken at tick starts: the steps a
        tick takes count at the wall time they were due (docs/node.md, "Real-time scaling").
        """
        now = self._last_tick_ns if self._last_tick_ns is not None else time.perf_counter_ns()
        total = self.meter.total(now)
        due = self.pacer.due_wall_ns(self.steps_done)
        if due is not None and self.done and self.meter.wall_s > 0.0:
            # A run that ends at its duration ends inside a tick: count its wall time to when
            # the last step was due (at most one tick earlier), not to that tick's start.
            early = min(max(now - due, 0), self._period_ns) / 1e9
            total = self.meter.sim_s / max(self.meter.wall_s - early, 1e-9)
        out: dict[str, Any] = dict(self.counters.as_dict())
        out.update(
            {
                "target_real_time_factor": self.pacer.real_time_factor,
                "achieved_real_time_factor": total,
                "sim_time_s": self.meter.sim_s,
                "wall_time_s": self.meter.wall_s,
                "messages_published": self.output.published,
                "topics": len(self.output.topics),
                "lag_resets": self.pacer.lag_resets,
                "tick_hz": TICK_HZ,
                "dt_s": float(self.sim.dt_s),
                "setup_s": self.setup_time_s,
            }
        )
        return out


class NodeSession:
    """A :class:`DrillSimNode` in its own context and executor (in-process use and ``main``).

    Args:
        parameters: parameter values (name → value), or None.
        args: command-line arguments for ``rclpy.init`` (``--ros-args ...``), or None.

    Raises:
        as :class:`DrillSimNode`.
    """

    def __init__(
        self, parameters: Mapping[str, Any] | None = None, args: Sequence[str] | None = None
    ) -> None:
        self.context = Context()
        rclpy.init(
            args=None if args is None else list(args),
            context=self.context,
            signal_handler_options=SignalHandlerOptions.NO,
        )
        try:
            self.node = DrillSimNode(context=self.context, parameter_overrides=parameters)
        except BaseException:
            rclpy.try_shutdown(context=self.context)
            raise
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._closed = False

    def spin(self, until: Callable[[], bool] | None = None, timeout_s: float | None = None) -> None:
        """Spin until the node is done, ``until()`` is true or ``timeout_s`` (wall) passed."""
        end = None if timeout_s is None else time.monotonic() + timeout_s
        node = self.node
        try:
            while not node.done and self.context.ok():
                if until is not None and until():
                    return
                if end is not None and time.monotonic() >= end:
                    return
                self.executor.spin_once(timeout_sec=0.0 if node.keeps_core_warm else 0.05)
        except ExternalShutdownException:
            node.request_stop("context shut down")

    def install_signal_handlers(self) -> None:
        """SIGINT / SIGTERM request a clean stop (bag closed, exit 0)."""

        def handler(signum: int, frame: FrameType | None) -> None:
            _ = frame
            self.node.request_stop(f"{signal.Signals(signum).name} received")

        signal.signal(signal.SIGINT, handler)
        signal.signal(signal.SIGTERM, handler)

    def close(self) -> None:
        """Close the bag, destroy the node, shut the context down; idempotent."""
        if self._closed:
            return
        self._closed = True
        try:
            self.node.close_outputs()
        finally:
            self.executor.shutdown(timeout_sec=1.0)
            self.node.destroy_node()
            rclpy.try_shutdown(context=self.context)

    def __enter__(self) -> NodeSession:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
