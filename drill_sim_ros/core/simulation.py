"""The simulation: case → model → static start → stepping → telemetry (no ROS here).

``Simulation`` wires the model, the rig (top drive, hoist/autodriller), the bit and the
integrator, and keeps time as an integer step count (stamps are ``step × dt_ns``: never an
accumulated float). ``step()`` advances one solver step; ``sample()`` and ``statistics()``
read what the adapters publish.

Within a step, the string's own nonlinear forces (geometric stiffness from the change of axial
force and from torque, gyroscopics, mass imbalance) are evaluated once, at the step's
predicted state, and held through the Newton iterations; wall contact, friction, the bit and
the top-drive saturation are re-evaluated at every iteration. The held terms are second-order
small and change by O(dt² ȧ) between the predictor and the converged state; holding them
halves the cost of an iteration (measured) while the strongly nonlinear, switching forces
stay fully implicit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .bit_boundary import BitForces, BitKinematics, OffBottomBit, make_bit
from .case import Case
from .contact import wall_contact_forces
from .errors import SetpointError, SolverDivergedError
from .fused_step import fused_step
from .hoist import Hoist, HoistPhase, HoistState
from .integrator import MechanicalState, NewmarkSolver, StepReport
from .model import DOF_PER_NODE, HALF_BANDWIDTH, FEModel, build_model
from .pdc_bit import PdcBit
from .static_equilibrium import StaticSolution, add_element_band, contact_tangent_band, solve_static
from .statistics import RunStatistics, StatisticsAccumulator
from .string_forces import model_string_forces
from .telemetry import BitSample, PointSample, SurfaceSample, TelemetrySample
from .top_drive import TopDrive, TopDriveState, rpm_to_rad_s

__all__ = ["Simulation", "TelemetryPointInfo"]

FloatArray = NDArray[np.float64]
_U0 = 0
_PHI0 = 3


@dataclass(frozen=True, slots=True)
class TelemetryPointInfo:
    """Where a telemetry point sits in the mesh.

    Attributes:
        name: point name from the case.
        md_m: MD of the node the point is attached to (m).
        node_index: that node's index.
        frame_id: ROS frame id of its borehole frame.
    """

    name: str
    md_m: float
    node_index: int
    frame_id: str


class Simulation:
    """A running virtual rig.

    Args:
        case: the validated case.

    Raises:
        SolverDivergedError: if the static start cannot be found.
    """

    def __init__(self, case: Case) -> None:
        self.case = case
        self.model: FEModel = build_model(case)
        model = self.model
        self.dt_s = case.solver.dt_s
        self.dt_ns = case.solver.dt_ns
        self.top_drive = TopDrive(case.top_drive)
        self.hoist = Hoist(case.hoist)
        self.bit = make_bit(case.bit, self.dt_s)
        self.blade_count = int(self.bit.blade_count)
        kd = HALF_BANDWIDTH
        n = model.n_dofs
        self.n_nodes = model.n_nodes
        self.n_dofs = n
        self._bit_dof = DOF_PER_NODE * (model.n_nodes - 1)

        mass = model.mass_band.copy()
        mass[kd, _PHI0] += self.top_drive.inertia_kg_m2
        damping = model.damping_diagonal.copy()
        damping[_PHI0] += self.top_drive.kp_n_m_s
        damping[_U0] += self.hoist.damping_n_s_m
        stiffness = model.stiffness_band.copy()
        stiffness[kd, _U0] += self.hoist.stiffness_n_m

        self.static: StaticSolution = solve_static(
            model, stiffness, model.gravity_load, case.contact.stiffness_n_m, mass
        )
        self._reference_tension = self.static.element_tension_n.copy()
        k0 = stiffness.copy()
        add_element_band(k0, model.geometric_axial, self._reference_tension)
        self._k0 = k0
        solver_cfg = case.solver
        self.solver = NewmarkSolver(
            mass,
            k0,
            damping,
            model.stiffness_beta_s,
            self.dt_s,
            gamma=solver_cfg.newmark_gamma,
            beta=solver_cfg.newmark_beta,
            max_iterations=solver_cfg.max_iterations,
            tolerance=solver_cfg.tolerance,
            jacobian=solver_cfg.jacobian,
        )

        self.bit.set_c4(self.solver.c4)
        self._has_bit = not isinstance(self.bit, OffBottomBit)
        self._fused: dict[str, FloatArray] | None = None
        self._fused_call: Any = fused_step
        if solver_cfg.jacobian == "reuse" and isinstance(self.bit, PdcBit | OffBottomBit):
            c = case.contact
            s = self.solver
            self._fused = {
                "td_params": np.zeros(4),
                "report": np.zeros(5),
                "empty": np.zeros(10),
                "empty2": np.zeros((0, 1)),
                "bit_out": np.zeros(8),
                "solver_params": np.array([s.dt_s, s.beta_r, s.c1, s.c4, s.tolerance]),
                "contact_params": np.array(
                    [
                        c.stiffness_n_m,
                        c.damping_n_s_m,
                        c.mu_static,
                        c.mu_kinetic,
                        c.stribeck_velocity_m_s,
                        c.regularisation_velocity_m_s,
                    ]
                ),
            }
        if not isinstance(self.bit, OffBottomBit):
            self.solver.set_boundary_dofs((self._bit_dof, self._bit_dof + 3))
        self.telemetry_points = tuple(
            self._point_info(p.name, p.along_string_m(case.string.total_length_m))
            for p in case.telemetry_points
        )
        self._point_nodes = np.array([p.node_index for p in self.telemetry_points], dtype=np.int64)
        self._stats = StatisticsAccumulator(
            tuple(p.name for p in self.telemetry_points),
            tuple(p.md_m for p in self.telemetry_points),
            self.dt_s,
        )
        self._axial_force = np.zeros(model.n_elements)
        self._torque = np.zeros(model.n_elements)
        self._normal_force = np.zeros(model.n_nodes)
        self._string_force = np.zeros(n)
        self._bit_tangent = np.zeros((2, 2))
        self._string_force_fresh = True
        self._f_ext = np.empty(n)
        self._rpm_setpoint = case.operation.rpm
        self._wob_setpoint_n = case.operation.wob_n
        self.reset()

    # ----------------------------------------------------------------------------- set-up

    def _point_info(self, name: str, md_m: float) -> TelemetryPointInfo:
        node = self.model.mesh.nearest_node(md_m)
        return TelemetryPointInfo(name, float(self.model.node_md_m[node]), node, f"borehole_{name}")

    def reset(self) -> None:
        """Return to the static initial state (setpoints are kept)."""
        static = self.static
        n = self.n_dofs
        self.state = MechanicalState(static.q.copy(), np.zeros(n), np.zeros(n))
        self.solver.invalidate()
        self.step_count = 0
        self._normal_force[:] = static.contact_force_n
        self._contact_count = int((static.contact_force_n > 0).sum())
        hook = self.hoist.hook_load(
            HoistState(HoistPhase.HOLD, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), float(static.q[_U0]), 0.0
        )
        on_rock = not isinstance(self.bit, OffBottomBit)
        self.hoist_state = HoistState(
            phase=HoistPhase.ZEROING if on_rock else HoistPhase.HOLD,
            block_position_m=0.0,
            block_velocity_m_s=0.0,
            integral_m_s=0.0,
            wob_reference_n=0.0,
            off_bottom_hook_load_n=hook,
            filtered_hook_load_n=hook,
        )
        self._hook_load_n = hook
        self.top_drive_state = TopDriveState()
        self._at_speed_s = 0.0
        kin = self._bit_kinematics(self.state.q, self.state.v)
        self.bit_state = self.bit.initial_state(
            kin.md_m + self.case.hoist.off_bottom_m, kin, self.step_count
        )
        self._bit_forces = BitForces(0.0, 0.0, 0.0, (0.0,) * self.blade_count, False)
        self._last_report = StepReport(0, True, 0.0)
        self.total_iterations = 0
        self._stats.reset()

    # ----------------------------------------------------------------------------- setpoints

    def set_setpoints(self, rpm: float | None = None, wob_n: float | None = None) -> None:
        """Change the operator setpoints.

        Args:
            rpm: rotary speed setpoint (rev/min), or None to keep.
            wob_n: surface WOB setpoint (N), or None to keep.

        Raises:
            SetpointError: for NaN, ±inf, negative or beyond the rig's limits; nothing changes.
        """
        if rpm is not None:
            _check_setpoint("rpm", rpm, self.case.top_drive.max_rpm)
        if wob_n is not None:
            _check_setpoint("wob_n", wob_n, self.case.hoist.max_wob_n)
        if rpm is not None:
            self._rpm_setpoint = float(rpm)
        if wob_n is not None:
            self._wob_setpoint_n = float(wob_n)

    @property
    def rpm_setpoint(self) -> float:
        """Current RPM setpoint (rev/min)."""
        return self._rpm_setpoint

    @property
    def wob_setpoint_n(self) -> float:
        """Current WOB setpoint (N)."""
        return self._wob_setpoint_n

    # ----------------------------------------------------------------------------- stepping

    @property
    def time_ns(self) -> int:
        """Simulation time (integer ns)."""
        return self.step_count * self.dt_ns

    @property
    def time_s(self) -> float:
        """Simulation time (s)."""
        return self.step_count * self.dt_s

    def _bit_kinematics(self, q: FloatArray, v: FloatArray) -> BitKinematics:
        b = self._bit_dof
        return BitKinematics(
            md_m=float(self.model.node_md_m[-1] + q[b]),
            axial_velocity_m_s=float(v[b]),
            angle_rad=float(q[b + 3]),
            angular_velocity_rad_s=float(v[b + 3]),
        )

    def _nonlinear(self, q: FloatArray, v: FloatArray, a: FloatArray, out: FloatArray) -> None:
        model = self.model
        contact = self.case.contact
        if self._string_force_fresh:
            self._string_force[:] = 0.0
            model_string_forces(
                model, q, v, a, self._reference_tension, True, self._string_force,
                self._axial_force, self._torque,
            )  # fmt: skip
            self._string_force_fresh = False
        out[:] = self._string_force
        self._contact_count = wall_contact_forces(
            q,
            v,
            model.clearance_m,
            model.contact_radius_m,
            contact.stiffness_n_m,
            contact.damping_n_s_m,
            contact.mu_static,
            contact.mu_kinetic,
            contact.stribeck_velocity_m_s,
            contact.regularisation_velocity_m_s,
            out,
            self._normal_force,
        )
        if self._has_bit:
            wob, tob = self.bit.evaluate(
                self.bit_state, self._bit_kinematics(q, v), self._bit_tangent
            )
            b = self._bit_dof
            out[b] -= wob
            out[b + 3] -= tob
        td = self.top_drive
        linear = td.unsaturated_torque(self.top_drive_state, float(v[_PHI0]))
        if abs(linear) > td.max_torque_n_m:
            out[_PHI0] += math.copysign(td.max_torque_n_m, linear) - linear

    def _boundary_tangent(self) -> FloatArray:
        return self._bit_tangent

    def _tangent_extra(self, q: FloatArray, v: FloatArray) -> FloatArray:
        model = self.model
        extra = np.zeros_like(self._k0)
        scale = 1.0 + self.solver.c4 * model.stiffness_beta_s
        add_element_band(
            extra, model.geometric_axial, (self._axial_force - self._reference_tension) * scale
        )
        add_element_band(extra, model.geometric_torque, self._torque * scale)
        contact_tangent_band(
            extra, q, model.clearance_m, self._normal_force, self.case.contact.stiffness_n_m, 1.0
        )
        return extra

    def step(self) -> None:
        """Advance one solver step.

        Raises:
            SolverDivergedError: if the step cannot be solved.
        """
        dt = self.dt_s
        td = self.top_drive
        self.top_drive_state = td.ramp(self.top_drive_state, rpm_to_rad_s(self._rpm_setpoint), dt)
        at_speed = abs(self.top_drive_state.reference_rad_s - rpm_to_rad_s(self._rpm_setpoint))
        self._at_speed_s = self._at_speed_s + dt if at_speed < 1e-9 else 0.0
        self.hoist_state = self.hoist.command(
            self.hoist_state,
            self._wob_setpoint_n,
            self._hook_load_n,
            self._bit_forces.on_bottom,
            dt,
            self._at_speed_s,
        )
        f = self._f_ext
        f[:] = self.model.gravity_load
        tds = self.top_drive_state
        f[_PHI0] += td.kp_n_m_s * tds.reference_rad_s + td.ki_n_m * tds.integral_rad
        f[_U0] += self.hoist.hook_force_constant(self.hoist_state, dt)
        time_s = (self.step_count + 1) * dt
        try:
            if self._fused is not None:
                state, report = self._fused_step(f, time_s)
            else:
                tangent = self._tangent_extra if self.case.solver.jacobian == "per_step" else None
                self._string_force_fresh = True
                state, report = self.solver.step(
                    self.state, f, self._nonlinear, time_s, tangent, self._boundary_tangent
                )
        except (ArithmeticError, np.linalg.LinAlgError, ValueError) as exc:
            # A blown-up state surfaces as a floating-point error somewhere in the kernels;
            # it is the same divergence, reported with its sim time.
            self.solver.invalidate()
            raise SolverDivergedError(time_s=time_s, what=f"{type(exc).__name__}: {exc}") from exc
        self.state = state
        self._last_report = report
        self.total_iterations += report.iterations
        q, v = state.q, state.v
        self.step_count += 1
        self.top_drive_state = td.commit(self.top_drive_state, float(v[_PHI0]), dt)
        self.hoist_state = self.hoist.commit(self.hoist_state, dt)
        self._hook_load_n = self.hoist.hook_load(self.hoist_state, float(q[_U0]), float(v[_U0]))
        kin = self._bit_kinematics(q, v)
        bit = self.bit
        if self._fused is not None and isinstance(bit, PdcBit):
            # The compiled step evaluated the bit at its last Newton iterate: report that
            # (within the convergence tolerance of the final state) instead of a second call.
            self._bit_forces = bit.last_forces()
        else:
            self._bit_forces = bit.forces(self.bit_state, kin)
        self.bit_state = bit.commit(self.bit_state, kin, self._bit_forces, dt)
        self._accumulate(kin, report)

    def _fused_step(self, f_ext: FloatArray, time_s: float) -> tuple[MechanicalState, StepReport]:
        fused = self._fused
        assert fused is not None
        solver = self.solver
        model = self.model
        state = self.state
        n = self.n_dofs
        q, v, a, dq = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
        solver.prepare_linear(state)
        td = self.top_drive
        tds = self.top_drive_state
        td_params = fused["td_params"]
        td_params[0] = td.kp_n_m_s
        td_params[1] = tds.reference_rad_s
        td_params[2] = td.ki_n_m * tds.integral_rad
        td_params[3] = td.max_torque_n_m
        bit = self.bit
        has_bit = isinstance(bit, PdcBit)
        if has_bit:
            assert isinstance(bit, PdcBit)
            hist = bit.history
            bit_params = bit.kernel_params()
            cut = (bit.radius, bit.half_diameter, bit.cos_rake, bit.height)
            pred = (bit.pred_angle, bit.pred_height)
            depth, delay = bit.depth_m, bit.delay_steps
            bit_out = bit.kernel_out()
            h_arrays = (hist.angle, hist.surface, hist.step, hist.head, hist.count)
        else:
            bit_params = fused["empty"]
            empty = fused["empty"]
            cut = (empty, empty, empty, empty)
            pred = (fused["empty2"], fused["empty2"])
            depth, delay = empty, empty
            bit_out = fused["bit_out"]
            h_arrays = (empty, empty, empty, -1, 0)
        report = fused["report"]
        status = self._fused_call(
            state.q, state.v, state.a, q, v, a, dq,
            solver._work, solver._delta, solver._rhs, solver._fnl, solver._fnl_new,
            solver._linear, f_ext, solver._stiffness_t, solver.factor, solver._inv_diag,
            solver.damping_diagonal, solver._z, solver._s,
            solver._boundary_dofs if has_bit else solver._no_dofs,
            solver._corr if has_bit else solver._no_corr,
            fused["solver_params"], solver.max_iterations,
            model.axial_force_row, model.torque_row, self._reference_tension,
            model.node_to_chord, model.geometric_axial_4, model.geometric_torque_4,
            model.gyroscopic_4, model.imbalance_mass_m, self._string_force,
            self._axial_force, self._torque,
            model.clearance_m, model.contact_radius_m, fused["contact_params"],
            self._normal_force,
            has_bit, self._bit_dof, float(model.node_md_m[-1]),
            *h_arrays, *cut, *pred, bit_params, self.bit_state.max_angle_rad,
            depth, delay, bit_out, self._bit_tangent, td_params, report,
        )  # fmt: skip
        if self._fused_call is fused_step and len(fused_step.signatures) == 1:
            # After the first (compiling / cache-loading) call, call the compiled entry point
            # directly: the dispatcher's type resolution of ~60 arguments costs ~10 µs a step.
            self._fused_call = fused_step.overloads[fused_step.signatures[0]].entry_point
        if status != 0:
            solver.invalidate()
            what = "non-finite Newton correction" if status == 1 else "Newton correction growing"
            raise SolverDivergedError(time_s=time_s, what=what)
        self._contact_count = int(report[3])
        return MechanicalState(q, v, a), StepReport(int(report[0]), report[1] > 0.5, report[2])

    def advance(self, n_steps: int) -> None:
        """Advance ``n_steps`` solver steps."""
        for _ in range(n_steps):
            self.step()

    def _accumulate(self, kin: BitKinematics, report: StepReport) -> None:
        if self.time_s < self._stats_start_s:
            return
        st = self.state
        stats = self._stats
        if not report.converged:
            stats.nonconverged_steps += 1
        stats.add_state(
            st.q,
            st.v,
            st.a,
            self._normal_force,
            self._point_nodes,
            td_torque_n_m=self.top_drive_state.torque_n_m,
            hook_load_n=self._hook_load_n,
            surface_wob_n=self.hoist_state.surface_wob_n(self._hook_load_n),
            wob_n=self._bit_forces.wob_n,
            tob_n_m=self._bit_forces.tob_n_m,
            rop_m_s=self.bit_state.rop_m_s,
            bit_omega_rad_s=kin.angular_velocity_rad_s,
            on_bottom=self._bit_forces.on_bottom,
            stuck=self.bit.is_stuck(kin, self._bit_forces),
            near_bit_axial_velocity_m_s=kin.axial_velocity_m_s,
        )

    _stats_start_s = 0.0

    # ----------------------------------------------------------------------------- outputs

    def statistics(self) -> RunStatistics:
        """Indicators since the last :meth:`reset_statistics` (or the start)."""
        stats = self._stats
        stats.refactorizations = self.solver.factorizations
        return stats.result()

    def reset_statistics(self) -> None:
        """Start a new statistics window now."""
        self._stats.reset()

    def sample(self) -> TelemetrySample:
        """Snapshot of the current state for publishing."""
        q, v, a = self.state.q, self.state.v, self.state.a
        points = []
        for info in self.telemetry_points:
            b = DOF_PER_NODE * info.node_index
            points.append(
                PointSample(
                    name=info.name,
                    frame_id=info.frame_id,
                    md_m=info.md_m,
                    acceleration_m_s2=(float(a[b]), float(a[b + 1]), float(a[b + 2])),
                    angular_velocity_rad_s=(float(v[b + 3]), float(v[b + 4]), float(v[b + 5])),
                    lateral_displacement_m=(float(q[b + 1]), float(q[b + 2])),
                    axial_displacement_m=float(q[b]),
                    contact_force_n=float(self._normal_force[info.node_index]),
                )
            )
        kin = self._bit_kinematics(q, v)
        forces = self._bit_forces
        bit = BitSample(
            axial_velocity_m_s=kin.axial_velocity_m_s,
            angular_velocity_rad_s=kin.angular_velocity_rad_s,
            depth_of_cut_m=forces.depth_of_cut_m,
            depth_of_cut_per_blade_m=forces.depth_of_cut_per_blade_m,
            wob_n=forces.wob_n,
            tob_n_m=forces.tob_n_m,
            on_bottom=forces.on_bottom,
            stuck=self.bit.is_stuck(kin, forces),
            rop_m_s=self.bit_state.rop_m_s,
            bit_depth_m=kin.md_m,
            hole_depth_m=self.bit_state.hole_depth_m,
        )
        hs = self.hoist_state
        surface = SurfaceSample(
            top_drive_speed_rad_s=float(v[_PHI0]),
            top_drive_torque_n_m=self.top_drive_state.torque_n_m,
            hook_load_n=self._hook_load_n,
            surface_wob_n=hs.surface_wob_n(self._hook_load_n),
            block_position_m=hs.block_position_m,
            block_velocity_m_s=hs.block_velocity_m_s,
            rpm_setpoint=self.top_drive_state.reference_rad_s * 60.0 / (2.0 * math.pi),
            wob_setpoint_n=hs.wob_reference_n,
        )
        report = self._last_report
        return TelemetrySample(
            step=self.step_count,
            time_ns=self.time_ns,
            points=tuple(points),
            bit=bit,
            surface=surface,
            max_contact_force_n=float(self._normal_force.max()),
            contact_count=self._contact_count,
            newton_iterations=report.iterations,
            converged=report.converged,
        )

    def well_path_ned_m(self) -> FloatArray:
        """Hole-axis positions at the node MDs (n_nodes, 3), NED (m)."""
        return self.model.node_position_ned_m.copy()

    def string_shape_ned_m(self) -> FloatArray:
        """Current pipe-centre positions (n_nodes, 3), NED (m)."""
        q = self.state.q.reshape(-1, DOF_PER_NODE)
        frames = self.model.node_frame
        offset = np.einsum("nij,nj->ni", frames, q[:, 0:3])
        shape: FloatArray = self.model.node_position_ned_m + offset
        return shape


def _check_setpoint(name: str, value: float, limit: float) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise SetpointError(name, value, "not a number")
    if not math.isfinite(value):
        raise SetpointError(name, value, "not finite")
    if value < 0.0:
        raise SetpointError(name, value, "negative")
    if value > limit:
        raise SetpointError(name, value, f"beyond the rig limit {limit:g}")
