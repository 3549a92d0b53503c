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

from .bit_model import BV_SIZE, BitForces, BitKinematics, BitState
from .bit_selection import make_bit
from .case import Case
from .contact import wall_contact_forces
from .errors import SolverDivergedError
from .hoist import (
    HS_HOOK_LOAD,
    HS_OFF_BOTTOM_HOOK_LOAD,
    HS_STATE_SIZE,
    Hoist,
    HoistPhase,
    HoistState,
    hoist_command,
    hoist_commit,
    hoist_force_constant,
)
from .integrator import MechanicalState, NewmarkSolver, StepReport
from .kernel_cache import refresh_kernel_cache
from .model import DOF_PER_NODE, HALF_BANDWIDTH, FEModel, build_model
from .off_bottom_bit import OffBottomBit
from .pdc_bit import PdcBit
from .rig_loop import OUT_ITERATIONS, OUT_STATUS, OUT_STEPS, advance_rig, compiled_entry
from .setpoints import check_setpoint
from .static_equilibrium import StaticSolution, add_element_band, contact_tangent_band, solve_static
from .statistics import RunStatistics, StatisticsAccumulator
from .string_forces import model_string_forces
from .telemetry import BitSample, PointSample, SurfaceSample, TelemetrySample
from .top_drive import (
    TD_AT_SPEED_S,
    TD_INTEGRAL,
    TD_REFERENCE,
    TD_TORQUE,
    TopDrive,
    TopDriveState,
    rpm_to_rad_s,
    top_drive_commit,
    top_drive_ramp,
)
from .units import rad_s_to_rpm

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
        refresh_kernel_cache()  # before the first kernel call (the model build uses kernels)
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
        self._td = self.top_drive.initial_state()
        self._hs = np.zeros(HS_STATE_SIZE)
        self._bit_vec = np.zeros(BV_SIZE)
        self._bit_forces: BitForces | None = None
        self._rpm_setpoint = case.operation.rpm
        self._rpm_setpoint_rad_s = rpm_to_rad_s(self._rpm_setpoint)
        self._wob_setpoint_n = case.operation.wob_n
        self._loop: _CompiledLoop | None = None
        if solver_cfg.jacobian == "reuse" and isinstance(self.bit, PdcBit | OffBottomBit):
            self._loop = _CompiledLoop(self)
        self.reset()
        # Load the compiled loop as part of the set-up, not in the first (paced) step.
        self.warm_up()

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
        on_rock = not isinstance(self.bit, OffBottomBit)
        # The compiled loop holds these arrays: overwrite them, never rebind.
        self._hs[:] = self.hoist.initial_state(
            HoistPhase.ZEROING if on_rock else HoistPhase.HOLD, float(static.q[_U0])
        )
        self._td[:] = self.top_drive.initial_state()
        kin = self._bit_kinematics(self.state.q, self.state.v)
        self.bit_state = self.bit.initial_state(
            kin.md_m + self.case.hoist.off_bottom_m, kin, self.step_count
        )
        self._bit_forces = BitForces(0.0, 0.0, 0.0, (0.0,) * self.blade_count, False)
        self._bit_tangent[:] = 0.0
        if isinstance(self.bit, PdcBit):
            self.bit.kernel_out()[:] = 0.0
        self._last_report = StepReport(0, True, 0.0)
        self.total_iterations = 0
        self._stats.reset()

    # ----------------------------------------------------------------------------- rig state

    @property
    def top_drive_state(self) -> TopDriveState:
        """Top-drive controller state after the last step."""
        return TopDriveState.from_array(self._td)

    @property
    def hoist_state(self) -> HoistState:
        """Block, hook and autodriller state after the last step."""
        return HoistState.from_array(self._hs)

    @property
    def bit_state(self) -> BitState:
        """Bit-model state after the last step."""
        return BitState.from_array(self._bit_vec)

    @bit_state.setter
    def bit_state(self, value: BitState) -> None:
        value.to_array(self._bit_vec)

    @property
    def bit_forces(self) -> BitForces:
        """What the rock did to the bit in the last step."""
        if self._bit_forces is None:
            bit = self.bit
            if isinstance(bit, PdcBit):
                # The compiled step evaluated the bit at its last Newton iterate: report that
                # (within the convergence tolerance of the final state), not a new evaluation.
                self._bit_forces = bit.last_forces()
            else:
                self._bit_forces = BitForces(0.0, 0.0, 0.0, (0.0,) * self.blade_count, False)
        return self._bit_forces

    @property
    def compiled(self) -> bool:
        """Whether steps run in the compiled loop (else in the Python reference path)."""
        return self._loop is not None

    def warm_up(self) -> None:
        """Load (or compile) the compiled loop now, so that the first step is not slow.

        Real-time callers do this before they start pacing; nothing is stepped.
        """
        if self._loop is not None:
            self._loop.run(self, 0)

    def use_python_path(self) -> None:
        """Step with the Python reference path from now on (for comparisons and tests)."""
        self._loop = None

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
            check_setpoint("rpm", rpm, self.case.top_drive.max_rpm)
        if wob_n is not None:
            check_setpoint("wob_n", wob_n, self.case.hoist.max_wob_n)
        if rpm is not None:
            self._rpm_setpoint = float(rpm)
            self._rpm_setpoint_rad_s = rpm_to_rad_s(self._rpm_setpoint)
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
        linear = td.unsaturated_torque(self._td, float(v[_PHI0]))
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
        self.advance(1)

    def advance(self, n_steps: int) -> None:
        """Advance ``n_steps`` solver steps (in one compiled call when the case allows).

        Raises:
            SolverDivergedError: at the first step that cannot be solved; the steps before
                it are kept.
        """
        if self._loop is not None:
            self._loop.run(self, n_steps)
            return
        for _ in range(n_steps):
            self._python_step()

    def _python_step(self) -> None:
        """The reference path: the same updates as the compiled loop, called from Python."""
        dt = self.dt_s
        td = self.top_drive
        hoist = self.hoist
        top_drive_ramp(self._td, td.params, self._rpm_setpoint_rad_s, dt)
        hoist_command(
            self._hs, hoist.params, self._wob_setpoint_n, self.bit_forces.on_bottom, dt,
            float(self._td[TD_AT_SPEED_S]),
        )  # fmt: skip
        f = self._f_ext
        f[:] = self.model.gravity_load
        f[_PHI0] += td.params[0] * self._td[TD_REFERENCE] + td.params[1] * self._td[TD_INTEGRAL]
        f[_U0] += hoist_force_constant(self._hs, hoist.params, dt)
        time_s = (self.step_count + 1) * dt
        tangent = self._tangent_extra if self.case.solver.jacobian == "per_step" else None
        self._string_force_fresh = True
        try:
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
        top_drive_commit(self._td, td.params, float(v[_PHI0]), dt)
        hoist_commit(self._hs, hoist.params, float(q[_U0]), float(v[_U0]), dt)
        kin = self._bit_kinematics(q, v)
        bit = self.bit
        forces = bit.forces(self.bit_state, kin)
        self._bit_forces = forces
        self.bit_state = bit.commit(self.bit_state, kin, forces, dt)
        hs = self._hs
        self._stats.add_state(
            state.q,
            state.v,
            state.a,
            self._normal_force,
            self._point_nodes,
            td_torque_n_m=float(self._td[TD_TORQUE]),
            hook_load_n=float(hs[HS_HOOK_LOAD]),
            surface_wob_n=float(hs[HS_OFF_BOTTOM_HOOK_LOAD] - hs[HS_HOOK_LOAD]),
            wob_n=forces.wob_n,
            tob_n_m=forces.tob_n_m,
            rop_m_s=self.bit_state.rop_m_s,
            bit_omega_rad_s=kin.angular_velocity_rad_s,
            on_bottom=forces.on_bottom,
            stuck=bit.is_stuck(kin, forces),
            near_bit_axial_velocity_m_s=kin.axial_velocity_m_s,
            converged=report.converged,
        )

    @property
    def _hook_load_n(self) -> float:
        return float(self._hs[HS_HOOK_LOAD])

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
        forces = self.bit_forces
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
            surface_wob_n=hs.surface_wob_n,
            block_position_m=hs.block_position_m,
            block_velocity_m_s=hs.block_velocity_m_s,
            rpm_setpoint=rad_s_to_rpm(self.top_drive_state.reference_rad_s),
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


class _CompiledLoop:
    """The arguments of :func:`.rig_loop.advance_rig` for one simulation, built once.

    Every array is the simulation's own (updated in place by the kernel), so the Python side
    reads the rig, bit and statistics state between calls without copying.
    """

    def __init__(self, sim: Simulation) -> None:
        model = sim.model
        solver = sim.solver
        n = sim.n_dofs
        self._state = tuple(np.zeros(n) for _ in range(6))
        self._scratch = (
            np.zeros(n), solver._work, solver._delta, solver._rhs, solver._fnl,
            solver._fnl_new, sim._f_ext,
        )  # fmt: skip
        self._solver = (
            solver._linear, solver._stiffness_t, solver._mass_t, solver._k0_rows,
            solver.factor_blocks, solver.damping_diagonal, solver._z, solver._s, solver._corr,
            np.array([solver.dt_s, solver.beta_r, solver.c1, solver.c4, solver.tolerance]),
        )  # fmt: skip
        self._dofs = solver._boundary_dofs
        c = sim.case.contact
        self._model = (
            model.axial_force_row, model.torque_row, sim._reference_tension,
            model.node_to_chord, model.geometric_axial_4, model.geometric_torque_4,
            model.gyroscopic_4, model.imbalance_mass_m, sim._string_force, sim._axial_force,
            sim._torque, model.clearance_m, model.contact_radius_m,
            np.array([
                c.stiffness_n_m, c.damping_n_s_m, c.mu_static, c.mu_kinetic,
                c.stribeck_velocity_m_s, c.regularisation_velocity_m_s,
            ]),
            sim._normal_force, model.gravity_load,
        )  # fmt: skip
        bit = sim.bit
        self.has_bit = isinstance(bit, PdcBit)
        if isinstance(bit, PdcBit):
            h = bit.history
            self._bit = (
                h.angle, h.surface, h.step, bit.radius, bit.half_diameter, bit.cos_rake,
                bit.height, bit.pred_angle, bit.pred_height, bit.kernel_params(),
                bit.depth_m, bit.delay_steps, bit.kernel_out(), sim._bit_tangent,
                sim._bit_vec, np.array([h.resolution_rad, h.lead_rad]),
            )  # fmt: skip
            self._cursor, self._clock = h.cursor, bit.clock
        else:
            empty = np.zeros(1)
            empty2 = np.zeros((1, 1))
            self._bit = (
                empty, empty, empty, empty, empty, empty, empty, empty2, empty2, np.zeros(10),
                empty, empty, np.zeros(8), sim._bit_tangent, sim._bit_vec, np.zeros(2),
            )  # fmt: skip
            self._cursor = np.zeros(2, dtype=np.int64)
            self._clock = np.zeros(1, dtype=np.int64)
        td = sim.top_drive
        self._rig = (sim._td, td.params, np.zeros(4), sim._hs, sim.hoist.params)
        self._report = np.zeros(5)
        self._counts = np.zeros(3, dtype=np.int64)
        self._call: Any = advance_rig

    def run(self, sim: Simulation, n_steps: int) -> None:
        """Advance ``sim`` by up to ``n_steps`` (see :meth:`Simulation.advance`); 0 only
        loads (or compiles) the kernel."""
        q, v, a = self._state[0], self._state[1], self._state[2]
        st = sim.state
        np.copyto(q, st.q)
        np.copyto(v, st.v)
        np.copyto(a, st.a)
        solver = sim.solver
        counts = self._counts
        report = self._report
        try:
            self._call(
                n_steps, self._state, self._scratch, self._solver, self._dofs, solver.refresh,
                solver.max_iterations, self._model, self.has_bit, sim._bit_dof,
                float(sim.model.node_md_m[-1]), self._bit, self._cursor, self._clock, self._rig,
                sim._rpm_setpoint_rad_s, sim._wob_setpoint_n, sim._stats.arrays(),
                sim._point_nodes, report, counts,
            )  # fmt: skip
        except (ArithmeticError, np.linalg.LinAlgError, ValueError) as exc:
            # Raised inside the kernel (a singular bit update on a blown-up state): the same
            # divergence; the batch's partial work is not kept (a reset starts again).
            solver.invalidate()
            raise SolverDivergedError(
                time_s=(sim.step_count + 1) * sim.dt_s,
                what=f"{type(exc).__name__} in the steps from here: {exc}",
            ) from exc
        if self._call is advance_rig:
            self._call = compiled_entry(advance_rig)
        done = int(counts[OUT_STEPS])
        if done:
            sim.state = MechanicalState(q.copy(), v.copy(), a.copy())
            sim.step_count += done
            sim.total_iterations += int(counts[OUT_ITERATIONS])
            sim._last_report = StepReport(int(report[0]), report[1] > 0.5, float(report[2]))
            sim._contact_count = int(report[3])
            sim._bit_forces = None
        status = int(counts[OUT_STATUS])
        if status != 0:
            what = "non-finite Newton correction" if status == 1 else "Newton correction growing"
            raise SolverDivergedError(time_s=(sim.step_count + 1) * sim.dt_s, what=what)
