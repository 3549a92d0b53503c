"""The case file: one YAML document that fixes a simulation (well, string, rig, bit, solver).

Loading validates everything once and returns frozen, typed objects (:class:`Case` and its
parts); nothing downstream re-checks or reads YAML. Every unknown key is refused, every
missing, mistyped (``true`` is not a number), non-finite or impossible value raises
:class:`~drill_sim_ros.core.errors.CaseError` naming the file and the dotted key
(``string.sections[2].length_m``). The format is documented in ``docs/case_format.md``; the
embedded default (the paper's case) is ``drill_sim_ros/core/data/default_case.yaml``.

Typical use::

    case = load_case()                       # the embedded default
    case = load_case("my_case.yaml")
    raw = load_case_mapping(None)            # sweeps: edit the raw mapping, then validate
    case = case_from_mapping(apply_overrides(raw, {"operation.rpm": 120.0}), "sweep[3]")
"""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from numbers import Real
from pathlib import Path
from typing import Any, ClassVar, Literal, cast

import yaml

from drill_sim_ros.core.errors import CaseError
from drill_sim_ros.core.survey import (
    Survey,
    build_and_turn_survey,
    load_survey_csv,
    survey_from_stations,
)
from drill_sim_ros.core.units import dt_to_ns

__all__ = [
    "BETWEEN_NODES_MODES",
    "BIT_SENSOR_NAME",
    "DEFAULT_CASE_NAME",
    "FRICTION_RADII",
    "MAX_STAND_LENGTH_M",
    "POINT_NAME",
    "SHIPPED_CASES",
    "BitConfig",
    "Case",
    "ConnectionConfig",
    "ContactConfig",
    "CutterConfig",
    "DampingConfig",
    "FluidConfig",
    "HoistConfig",
    "MaterialConfig",
    "MeshConfig",
    "OffBottomBitConfig",
    "OperationConfig",
    "PdcBitConfig",
    "QuasiStaticBitConfig",
    "RollerConeBitConfig",
    "SectionConfig",
    "SolverConfig",
    "StringConfig",
    "TelemetryPointConfig",
    "TopDriveConfig",
    "WellConfig",
    "apply_overrides",
    "case_from_mapping",
    "default_case_text",
    "load_case",
    "load_case_mapping",
    "override_case",
    "parse_overrides",
    "parse_telemetry_points",
    "resolve_case_mapping",
    "shipped_case_name",
]

SHIPPED_CASES: dict[str, tuple[str, str]] = {
    "field": (
        "default_case.yaml",
        "the default: the paper's string and well with the project's cited choices (tool "
        "joints, contact between the nodes that bends the spans, Hunt-Crossley restitution, "
        "damping)",
    ),
    "paper": (
        "paper_case.yaml",
        "the paper's model as it states it: Table 1, the section 5 mesh, eq. 5's elastic "
        "penalty contact at the nodes, no tool joints, no damping it does not state",
    ),
}
"""The cases shipped as package data: name → (resource file, one-line description). A case
argument that is one of these names (``--case paper``, the node's ``case`` parameter, a
sweep's ``base_case``) loads it; anything else is a file path."""
DEFAULT_CASE_NAME = "field"
"""The case used when none is named."""
_DEFAULT_RESOURCE = SHIPPED_CASES[DEFAULT_CASE_NAME][0]

BIT_SENSOR_NAME = "bit"
"""The bit's own sensor point (the last node: its lateral motion, gauge contact and bursts),
which every run carries after the case's telemetry points; no telemetry point may take it."""

POINT_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
"""What a telemetry point name must fully match (``POINT_NAME.fullmatch``).

Names become ROS topic tokens and frame ids (``borehole_<name>``); a topic token must not
start with a digit, so names start with a letter."""


# ------------------------------------------------------------------------------ dataclasses


@dataclass(frozen=True, slots=True)
class WellConfig:
    """The borehole.

    Attributes:
        hole_diameter_m: hole (= bit) diameter (m).
        survey: the well path (minimum curvature), see :class:`Survey`.
    """

    hole_diameter_m: float
    survey: Survey


@dataclass(frozen=True, slots=True)
class MaterialConfig:
    """Drill-string steel.

    Attributes:
        density_kg_m3: density (kg/m³).
        youngs_modulus_pa: Young's modulus E (Pa).
        poisson_ratio: Poisson's ratio ν (-), in (-1, 0.5).
    """

    density_kg_m3: float
    youngs_modulus_pa: float
    poisson_ratio: float

    @property
    def shear_modulus_pa(self) -> float:
        """Shear modulus G = E / (2 (1 + ν)) (Pa)."""
        return self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))


@dataclass(frozen=True, slots=True)
class SectionConfig:
    """One section of the string (top to bottom).

    Attributes:
        name: unique section name.
        length_m: section length (m).
        outer_diameter_m: body outer diameter (m).
        inner_diameter_m: bore (m); 0 for a solid section.
        contact_diameter_m: diameter of the body that touches the wall (m); the outer
            diameter unless the case gives one (a stabiliser's blades, a wear pad).
        element_length_m: element length for this section (m), or None to use the mesh's
            vertical / deviated lengths.
        tool_joint_diameter_m: outer diameter of the tool joints (m), or None for a section
            without (collars, subs); the joints touch the wall before the body does.
        joint_length_m: joint length (m): the tool joints' spacing from the section's top;
            set with ``tool_joint_diameter_m``. Each joint is one or more whole elements.
    """

    name: str
    length_m: float
    outer_diameter_m: float
    inner_diameter_m: float
    contact_diameter_m: float
    element_length_m: float | None = None
    tool_joint_diameter_m: float | None = None
    joint_length_m: float | None = None


@dataclass(frozen=True, slots=True)
class StringConfig:
    """The drill string.

    Attributes:
        material: steel properties.
        eccentricity_m: mass-imbalance eccentricity e (m).
        sections: sections top to bottom; the last one is the bit.
        stress_free_shape: ``straight`` (the pipe is made straight and bent into the well: a
            stiff string) or ``chord`` (each element stress-free along its chord: curvature
            acts through tension only, the soft string).
    """

    material: MaterialConfig
    eccentricity_m: float
    sections: tuple[SectionConfig, ...]
    stress_free_shape: str = "straight"

    @property
    def total_length_m(self) -> float:
        """Sum of the section lengths (m)."""
        return math.fsum(section.length_m for section in self.sections)


@dataclass(frozen=True, slots=True)
class MeshConfig:
    """Default element lengths.

    Attributes:
        vertical_element_length_m: element length where the hole is near-vertical (m).
        deviated_element_length_m: element length in build and tangent (m).
        vertical_limit_deg: inclination below which the vertical length applies (°).
    """

    vertical_element_length_m: float
    deviated_element_length_m: float
    vertical_limit_deg: float


@dataclass(frozen=True, slots=True)
class FluidConfig:
    """Drilling fluid.

    Attributes:
        density_kg_m3: mud density (kg/m³) (buoyancy, added mass).
        added_mass_coefficient: lateral added-mass coefficient C_a (-) on the displaced volume.
        lateral_damping_n_s_m2: viscous lateral damping per length (N·s/m²).
        torsional_damping_n_m_s_m: viscous torsional damping per length (N·m·s/m).
    """

    density_kg_m3: float
    added_mass_coefficient: float
    lateral_damping_n_s_m2: float
    torsional_damping_n_m_s_m: float


@dataclass(frozen=True, slots=True)
class ContactConfig:
    """Wall contact and friction.

    Attributes:
        stiffness_n_m: wall contact stiffness k_c (N/m).
        restitution: coefficient of restitution e of a wall impact (-), in (0, 1]; it sets
            the Hunt–Crossley damping of the normal law (docs/model.md, §4).
        mu_static: static friction coefficient (-): the stick limit μ_s F_n.
        mu_kinetic: kinetic friction coefficient (-), ≤ mu_static.
        stribeck_velocity_m_s: slip speed of the static → kinetic decay (m/s).
        between_nodes: contact points between the nodes, one at the middle of an element
            (docs/model.md §4): ``auto`` on every element whose mid-point would sit more than
            a tenth of its clearance off the hole's axis when its nodes are on it (a chord
            in a curve, an element's own gravity sag), ``all`` on every element with a
            clearance, ``none`` at the nodes only.
        bit_gauge_clearance_m: how far the bit is under gauge, radially (m): its gauge pads
            touch the wall with this law once the bit node is that far off the hole's axis.
            0 (default) is a full-gauge bit, centred by its node's contact (docs/model.md §4).
        friction_radius: the lever of the wall friction's torque and of its circumferential
            slip: ``pipe`` (default) the pipe's contact radius, the torque about its own
            axis; ``hole`` the hole's radius, as the paper's eq. 5 writes T_f = (d_w / 2) F_t.
        tangential_stiffness_ratio: the wall's stick spring k_t / k_c (-), in (0, 4]; None
            (default) is Mindlin's 2 (1 − ν) / (2 − ν) of the steel (docs/model.md §4); above
            1 the stick spring is stiffer than the normal one (sensitivity studies only).
    """

    stiffness_n_m: float
    restitution: float
    mu_static: float
    mu_kinetic: float
    stribeck_velocity_m_s: float
    between_nodes: str = "auto"
    bit_gauge_clearance_m: float = 0.0
    friction_radius: str = "pipe"
    tangential_stiffness_ratio: float | None = None


@dataclass(frozen=True, slots=True)
class DampingConfig:
    """Rayleigh-type structural damping.

    Attributes:
        lateral_alpha_1_s: mass-proportional damping on lateral DOFs (1/s).
        axial_alpha_1_s: mass-proportional damping on axial DOFs (1/s).
        torsional_alpha_1_s: mass-proportional damping on twist DOFs (1/s).
        stiffness_beta_s: stiffness-proportional coefficient β (s).
    """

    lateral_alpha_1_s: float
    axial_alpha_1_s: float
    torsional_alpha_1_s: float
    stiffness_beta_s: float


@dataclass(frozen=True, slots=True)
class TopDriveConfig:
    """PI speed-controlled top drive.

    Attributes:
        inertia_kg_m2: rotor + gearbox inertia (kg·m²).
        kp_n_m_s_rad: proportional gain (N·m·s/rad).
        ki_n_m_rad: integral gain (N·m/rad), ≥ 0.
        ramp_rpm_per_s: setpoint rate limit (rpm/s).
        max_torque_n_m: motor torque limit (N·m).
        max_rpm: highest accepted RPM setpoint (rpm).
    """

    inertia_kg_m2: float
    kp_n_m_s_rad: float
    ki_n_m_rad: float
    ramp_rpm_per_s: float
    max_torque_n_m: float
    max_rpm: float


@dataclass(frozen=True, slots=True)
class HoistConfig:
    """Hook and autodriller.

    Attributes:
        hook_stiffness_n_m: drill-line / derrick stiffness between block and string (N/m).
        hook_damping_n_s_m: its damping (N·s/m).
        kp_m_s_per_n: autodriller proportional gain, block speed per WOB error (m/s/N).
        ki_1_s_per_n: autodriller integral gain (1/(s·N)).
        wob_ramp_n_per_s: WOB setpoint rate limit (N/s).
        tag_speed_m_s: lowering speed while tagging bottom (m/s).
        max_block_speed_m_s: block speed limit (m/s).
        max_wob_n: highest accepted WOB setpoint (N).
        off_bottom_m: bit distance off bottom at start (m).
    """

    hook_stiffness_n_m: float
    hook_damping_n_s_m: float
    kp_m_s_per_n: float
    ki_1_s_per_n: float
    wob_ramp_n_per_s: float
    tag_speed_m_s: float
    max_block_speed_m_s: float
    max_wob_n: float
    off_bottom_m: float


@dataclass(frozen=True, slots=True)
class OffBottomBitConfig:
    """No bit–rock interaction: the bit end of the string is free."""

    type_name: ClassVar[str] = "off_bottom"


@dataclass(frozen=True, slots=True)
class QuasiStaticBitConfig:
    """Simple bit on bottom: contact spring against a bottom removed by delay-free Detournay laws.

    Attributes:
        radius_m: bit radius (m).
        contact_stiffness_n_m: axial rock contact stiffness (N/m).
        contact_damping_n_s_m: axial rock contact damping (N·s/m).
        intrinsic_specific_energy_pa: rock intrinsic specific energy ε (Pa).
        zeta: cutting-force orientation ζ (-).
        contact_strength_pa: wear-flat contact strength σ (Pa).
        wear_flat_length_m: total wear-flat length (m).
        friction_coefficient: bit–rock friction coefficient μ (-).
        gamma: bit geometry factor γ (-).
        blades: number of blades (-).
    """

    type_name: ClassVar[str] = "quasi_static"

    radius_m: float
    contact_stiffness_n_m: float
    contact_damping_n_s_m: float
    intrinsic_specific_energy_pa: float
    zeta: float
    contact_strength_pa: float
    wear_flat_length_m: float
    friction_coefficient: float
    gamma: float
    blades: int


@dataclass(frozen=True, slots=True)
class CutterConfig:
    """One circular PDC cutter on the bit face.

    Attributes:
        radius_m: distance of the cutter centre from the bit axis (m).
        blade_angle_rad: angular position on the bit, measured in the drilling rotation
            direction (rad).
        profile_height_m: axial offset of the cutter tip above the bit's lowest point (m).
        diameter_m: cutter diameter (m).
        back_rake_rad: back-rake angle (rad).
    """

    radius_m: float
    blade_angle_rad: float
    profile_height_m: float
    diameter_m: float
    back_rake_rad: float


@dataclass(frozen=True, slots=True)
class PdcBitConfig:
    """PDC bit with state-dependent delays (paper §3, eqs. 6–8; docs/model.md §6).

    Cutting forces from the rock's intrinsic specific energy ε on each cutter's engaged
    area (tangential ε A, axial ζ ε A), wear-flat friction from σ, l, μ, γ
    (Richard–Germay–Detournay form).

    Attributes:
        radius_m: bit radius a (m).
        intrinsic_specific_energy_pa: ε (Pa).
        zeta: ratio of axial to tangential cutting force ζ (-).
        contact_strength_pa: wear-flat contact strength σ (Pa).
        wear_flat_length_m: total wear-flat length l (m).
        friction_coefficient: wear-flat friction coefficient μ (-).
        gamma: bit geometry factor γ (-).
        predecessors: N_r, previous cutter passes searched for each cutter (-).
        history_revolutions: angular span of the delay history (revolutions).
        contact_depth_m: depth over which the wear-flat contact force ramps in (m).
        cutters: the cutter layout.
    """

    type_name: ClassVar[str] = "pdc"

    radius_m: float
    intrinsic_specific_energy_pa: float
    zeta: float
    contact_strength_pa: float
    wear_flat_length_m: float
    friction_coefficient: float
    gamma: float
    predecessors: int
    history_revolutions: float
    contact_depth_m: float
    cutters: tuple[CutterConfig, ...]

    @property
    def blades(self) -> int:
        """Number of distinct blade angles."""
        return len({round(c.blade_angle_rad, 9) for c in self.cutters})


@dataclass(frozen=True, slots=True)
class RollerConeBitConfig:
    """Roller-cone bit on a lobed bottom (paper eqs. 9–10).

    Attributes:
        radius_m: bit radius r_h (m).
        cones: number of cones n_b = lobes of the bottom pattern (-).
        formation_stiffness_n_m: formation contact stiffness K_f (N/m).
        formation_damping_n_s_m: formation contact damping (N·s/m).
        lobe_amplitude_m: peak-to-peak height of the lobed bottom (m).
        friction_coefficient: μ_f of T = r_h μ_f W / 3 (-).
        drillability_m_per_n_rev: hole deepening per newton of WOB per revolution (m/(N·rev)).
    """

    type_name: ClassVar[str] = "roller_cone"

    radius_m: float
    cones: int
    formation_stiffness_n_m: float
    formation_damping_n_s_m: float
    lobe_amplitude_m: float
    friction_coefficient: float
    drillability_m_per_n_rev: float


BitConfig = OffBottomBitConfig | QuasiStaticBitConfig | PdcBitConfig | RollerConeBitConfig


@dataclass(frozen=True, slots=True)
class SolverConfig:
    """Newmark time integration with modified Newton iterations.

    Attributes:
        dt_s: time step (s), an integer number of nanoseconds.
        newmark_gamma: Newmark γ (-).
        newmark_beta: Newmark β (-).
        max_iterations: Newton iterations per step (-).
        tolerance: relative convergence tolerance on the step increment (-).
        jacobian: ``reuse`` (factorisation kept across steps) or ``per_step``.
        acceptance: ``bounded`` (a step is accepted once its next correction is proven
            within half the tolerance, that correction not applied; ``reuse`` only) or
            ``applied`` (the last correction always solved and applied).
        threads: 2: the string's forces on a second thread beside the predictor's K0
            product (``reuse`` only; the same trajectory bit for bit); 1: one thread.
    """

    dt_s: float
    newmark_gamma: float
    newmark_beta: float
    max_iterations: int
    tolerance: float
    jacobian: Literal["reuse", "per_step"]
    acceptance: Literal["bounded", "applied"] = "bounded"
    threads: int = 2

    @property
    def dt_ns(self) -> int:
        """Time step in integer nanoseconds (exact: validated at load)."""
        return round(self.dt_s * 1e9)


@dataclass(frozen=True, slots=True)
class KickConfig:
    """A lateral blow to the string: an impulse on one node within one solver step.

    Attributes:
        time_s: simulated time of the blow (s): it acts in the step that starts there.
        md_m: distance of the struck point from the top of the string (m); the nearest node
            takes it.
        impulse_n_s: the impulse J (N·s): the struck string's lateral momentum changes by J.
        direction_deg: its direction in the node's borehole frame, from the high side y
            towards z (°): 0 = up (high side), 90 = z, 180 = down.
    """

    time_s: float
    md_m: float
    impulse_n_s: float
    direction_deg: float = 0.0


@dataclass(frozen=True, slots=True)
class OperationConfig:
    """Initial operator setpoints, and the scenario's lateral blows.

    Attributes:
        rpm: rotary speed setpoint (rpm).
        wob_n: surface weight-on-bit setpoint (N).
        statistics_start_s: simulated time from which statistics are accumulated (s).
        kicks: lateral blows to the string (``operation.kicks``; none by default), in time
            order.
    """

    rpm: float
    wob_n: float
    statistics_start_s: float
    kicks: tuple[KickConfig, ...] = ()


@dataclass(frozen=True, slots=True)
class TelemetryPointConfig:
    """A point of the string whose motion is reported; exactly one of the two positions is set.

    Attributes:
        name: unique point name (letters, digits, ``_``; starts with a letter).
        md_m: distance from the top of the string (m), or None.
        above_bit_m: distance above the bit end of the string (m), or None.
    """

    name: str
    md_m: float | None
    above_bit_m: float | None

    def along_string_m(self, string_length_m: float) -> float:
        """Distance of the point from the top of the string (m).

        Args:
            string_length_m: total string length (m).
        """
        if self.md_m is not None:
            return self.md_m
        assert self.above_bit_m is not None  # guaranteed by the loader
        return string_length_m - self.above_bit_m


@dataclass(frozen=True, slots=True)
class ConnectionConfig:
    """How a stand is added at the top (docs/model.md §7, "Connections").

    A connection is the driller's routine: pick up off bottom, stop the rotation, set the
    slips, make up a stand on top, pull the slips, start rotating, zero the WOB off bottom and
    go back to bottom (the autodriller's start-up again).

    Attributes:
        stand_length_m: the stand added at each connection (m): a whole number of the top
            section's joints (default three); made of the top section's pipe.
        pickup_m: how far the block is raised off bottom before the rotation stops (m).
        pickup_speed_m_s: the block's speed while picking up (m/s).
        spin_down_s: how long the string is left to stop turning and to unwind before the
            slips are set (s).
        slips_time_s: time in slips, the stand being made up (s).
    """

    stand_length_m: float = 3 * 9.144
    pickup_m: float = 1.0
    pickup_speed_m_s: float = 0.1
    spin_down_s: float = 10.0
    slips_time_s: float = 90.0


@dataclass(frozen=True, slots=True)
class Case:
    """A complete, validated simulation case.

    Attributes:
        name: case name.
        description: free text.
        gravity_m_s2: gravitational acceleration (m/s²).
        well: hole diameter and survey.
        string: material and sections.
        mesh: default element lengths.
        fluid: drilling fluid.
        contact: wall contact and friction.
        damping: structural damping.
        top_drive: rotary drive.
        hoist: hook and autodriller.
        bit: bit–rock interaction model.
        solver: time integration.
        operation: initial setpoints.
        telemetry_points: reported points.
        connection: how a stand is added at the top.
        burst_interval_s: the vibration sub's burst interval (s): each telemetry point's
            RMS, peak and shock counts are logged per interval (:mod:`.vibration_sub`).
        source: file (or label) the case was read from.
        mapping: the raw mapping it was validated from (what :func:`override_case` edits).
        base_dir: the directory relative survey files were read from, or None.
    """

    name: str
    description: str
    gravity_m_s2: float
    well: WellConfig
    string: StringConfig
    mesh: MeshConfig
    fluid: FluidConfig
    contact: ContactConfig
    damping: DampingConfig
    top_drive: TopDriveConfig
    hoist: HoistConfig
    bit: BitConfig
    solver: SolverConfig
    operation: OperationConfig
    telemetry_points: tuple[TelemetryPointConfig, ...]
    source: str
    burst_interval_s: float = 1.0
    connection: ConnectionConfig = field(default_factory=ConnectionConfig)
    mapping: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)
    base_dir: Path | None = field(default=None, repr=False, compare=False)

    def telemetry_point_geometry(self) -> dict[str, tuple[float, float]]:
        """Telemetry point name → (distance along the string m, radial clearance m).

        The clearance is the hole radius less the contact radius at the point's node (a tool
        joint's where the node is one; never negative), what the reports scale lateral
        motion by.
        """
        from .mesh import build_mesh  # the mesh module builds on this one

        mesh = build_mesh(self)
        length = sum(float(s.length_m) for s in self.string.sections)
        hole_r = 0.5 * float(self.well.hole_diameter_m)
        out: dict[str, tuple[float, float]] = {}
        for tp in self.telemetry_points:
            s = tp.along_string_m(length)
            radius = float(mesh.node_contact_radius_m[mesh.nearest_node(s)])
            out[tp.name] = (s, max(hole_r - radius, 0.0))
        return out


# ------------------------------------------------------------------------------ YAML loading

# YAML 1.1 (PyYAML) reads 2.0e8 and 1e-5 as strings: its float pattern wants a dot and a
# signed exponent. Case files are written by people who expect YAML 1.2 / JSON numbers, so
# the loader also resolves those as floats. Everything else is plain SafeLoader.
_FLOAT_12 = re.compile(
    r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""",
    re.VERBOSE,
)


def _construct_unique_mapping(loader: Any, node: Any, deep: bool = False) -> Any:
    """SafeLoader mapping constructor that refuses duplicate keys (YAML keeps the last)."""
    seen: set[object] = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            duplicate = key in seen
            seen.add(key)
        except TypeError:
            continue  # unhashable keys: SafeLoader reports them itself
        if duplicate:
            raise yaml.constructor.ConstructorError(
                "while constructing a mapping",
                node.start_mark,
                f"found duplicate key {key!r}",
                key_node.start_mark,
            )
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


# Built with type() rather than a class statement: PyYAML has no type stubs here, and
# subclassing an Any-typed class is an error under mypy --strict.
_CaseLoader: Any = type("_CaseLoader", (yaml.SafeLoader,), {})
_CaseLoader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12, list("-+0123456789."))
_CaseLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_unique_mapping
)


def default_case_text(name: str = DEFAULT_CASE_NAME) -> str:
    """A shipped case file, verbatim (comments included).

    Args:
        name: one of :data:`SHIPPED_CASES` (default: the field case).

    Raises:
        KeyError: for a name that is not a shipped case.
    """
    resource = resources.files("drill_sim_ros.core.data").joinpath(SHIPPED_CASES[name][0])
    return resource.read_text(encoding="utf-8")


def _default_source(name: str = DEFAULT_CASE_NAME) -> str:
    return str(resources.files("drill_sim_ros.core.data").joinpath(SHIPPED_CASES[name][0]))


def shipped_case_name(path: str | Path | None) -> str | None:
    """The shipped case a case argument names, or None when it is a file path.

    Args:
        path: a case argument: None or ``""`` (the default case), a shipped case's name, or a
            file path.

    Returns:
        The shipped case's name, or None for a path.
    """
    if path is None or path == "":
        return DEFAULT_CASE_NAME
    text = str(path)
    return text if text in SHIPPED_CASES else None


def _parse_yaml(text: str, source: str) -> dict[str, Any]:
    try:
        data = yaml.load(text, Loader=_CaseLoader)  # a SafeLoader subclass: safe
    except yaml.YAMLError as exc:
        raise CaseError(source, "<file>", f"not valid YAML: {exc}") from exc
    if not isinstance(data, dict):
        msg = f"the case file must be a YAML mapping, got {type(data).__name__}"
        raise CaseError(source, "<file>", msg)
    return data


MAX_FILLED_KEYS = 400
"""Most keys the default case may fill in one case file (it has about 170)."""


def _dotted_get(mapping: Any, dotted: str) -> tuple[bool, Any]:
    """(found, value) at a dotted key without list indices (``contact.mu_static``)."""
    node = mapping
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return False, None
        node = node[part]
    return True, node


def resolve_case_mapping(
    mapping: dict[str, Any], source: str, base_dir: Path | None = None
) -> tuple[dict[str, Any], Case]:
    """A case file's mapping with every **required** key it omits taken from the default
    (field) case, and its validated case.

    A required key the file leaves out takes the default case's value; an optional key keeps
    its own default (what the file meant when it was written); a key inside a list (a string
    section, a survey station) or under a mapping of another ``type`` than the default's (a
    survey of stations) is never filled — those are given whole. An unnamed case is named after
    its file; the default's description is not taken.

    Args:
        mapping: the file's parsed mapping.
        source: the file (for messages).
        base_dir: where a CSV survey path is relative to.

    Returns:
        (the mapping with the filled keys, the validated case).

    Raises:
        CaseError: the first refusal that a default cannot answer.
    """
    defaults = _parse_yaml(default_case_text(DEFAULT_CASE_NAME), _default_source())
    defaults.pop("description", None)
    defaults["name"] = Path(source).stem
    current = copy.deepcopy(mapping)
    for _ in range(MAX_FILLED_KEYS):
        try:
            return current, case_from_mapping(current, source, base_dir=base_dir)
        except CaseError as err:
            key = err.key
            if err.message != "missing required key" or "[" in key:
                raise
            found, value = _dotted_get(defaults, key)
            parent_key = key.rpartition(".")[0]
            _, parent = _dotted_get(current, parent_key) if parent_key else (True, current)
            _, default_parent = (
                _dotted_get(defaults, parent_key) if parent_key else (True, defaults)
            )
            if (
                not found
                or not isinstance(parent, dict)
                or not isinstance(default_parent, dict)
                or parent.get("type") != default_parent.get("type")
            ):
                raise
            parent[key.rpartition(".")[2]] = copy.deepcopy(value)
    raise CaseError(source, "<file>", f"more than {MAX_FILLED_KEYS} keys left out")


def parse_overrides(items: Sequence[str], source: str, key: str) -> dict[str, Any]:
    """``KEY=VALUE`` texts (the value read as YAML) as an override mapping for
    :func:`apply_overrides`: what ``--set`` and the node's ``case_set`` parameter give.

    Args:
        items: the texts, ``contact.mu_static=0.4``.
        source: where they came from (``<command line>``, ``<parameters>``).
        key: the option or parameter that gave them, named in a refusal.

    Raises:
        CaseError: an item that is not ``KEY=VALUE`` or whose value is not YAML.
    """
    overrides: dict[str, Any] = {}
    for text in items:
        name, sep, value = text.partition("=")
        if not sep or not name.strip():
            raise CaseError(source, key, f"must be KEY=VALUE, got {text!r}")
        try:
            overrides[name.strip()] = yaml.safe_load(value)
        except yaml.YAMLError as exc:
            raise CaseError(source, key, f"{name.strip()}: not a YAML value ({exc})") from exc
    return overrides


def load_case_mapping(path: str | Path | None = None) -> dict[str, Any]:
    """Read a case file as a YAML mapping: a shipped case as it is (not validated), a file
    with the required keys it omits filled from the default case (:func:`resolve_case_mapping`,
    which validates it).

    Args:
        path: case file, a shipped case's name (:data:`SHIPPED_CASES`), or None for the
            default one.

    Returns:
        The parsed mapping.

    Raises:
        CaseError: key ``<file>`` if the file is missing, unreadable, not YAML or not a
            mapping; a file's first refusal the default case cannot answer.
    """
    shipped = shipped_case_name(path)
    if shipped is not None or path is None:
        name = shipped or DEFAULT_CASE_NAME
        return _parse_yaml(default_case_text(name), _default_source(name))
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError as exc:
        raise CaseError(source, "<file>", "no such file") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise CaseError(source, "<file>", f"cannot read: {exc}") from exc
    base_dir = Path(path).resolve().parent
    return resolve_case_mapping(_parse_yaml(text, source), source, base_dir)[0]


def load_case(path: str | Path | None = None) -> Case:
    """Read and validate a case file.

    Args:
        path: case file, a shipped case's name (``field``, ``paper``: :data:`SHIPPED_CASES`),
            or None for the default one (``field``). A CSV survey path in the file is relative
            to the file's directory.

    Returns:
        The validated case.

    Raises:
        CaseError: (or its subclass SurveyError) naming the file and the dotted key.
    """
    mapping = load_case_mapping(path)
    shipped = shipped_case_name(path)
    source = _default_source(shipped) if shipped is not None else str(path)
    base_dir = None if shipped is not None or path is None else Path(path).resolve().parent
    return case_from_mapping(mapping, source, base_dir=base_dir)


# ----------------------------------------------------------------------------- validation


def _join(prefix: str, name: str) -> str:
    return f"{prefix}.{name}" if prefix else name


def _describe(value: object) -> str:
    return f"{type(value).__name__} {value!r}"


class _Fields:
    """One YAML mapping being validated: refuses unknown keys, reports missing ones."""

    def __init__(
        self,
        value: object,
        source: str,
        key: str,
        required: Sequence[str],
        optional: Sequence[str] = (),
    ) -> None:
        if not isinstance(value, Mapping):
            raise CaseError(source, key or "<file>", f"must be a mapping, got {_describe(value)}")
        allowed = (*required, *optional)
        for name in value:
            if name not in allowed:
                msg = f"unknown key (expected one of: {', '.join(allowed)})"
                raise CaseError(source, _join(key, str(name)), msg)
        for name in required:
            if name not in value:
                raise CaseError(source, _join(key, name), "missing required key")
        self.mapping: Mapping[str, Any] = value
        self.source = source
        self.key = key

    def path(self, name: str) -> str:
        return _join(self.key, name)

    def has(self, name: str) -> bool:
        return name in self.mapping

    def raw(self, name: str) -> object:
        return self.mapping[name]

    def error(self, name: str, message: str) -> CaseError:
        return CaseError(self.source, self.path(name), message)

    def number(
        self,
        name: str,
        *,
        gt: float | None = None,
        ge: float | None = None,
        lt: float | None = None,
        le: float | None = None,
        default: float | None = None,
        why: str = "",
    ) -> float:
        """A finite real (int or float, never bool) within the given bounds.

        Args:
            name: the key.
            gt, ge, lt, le: the bounds (None: none).
            default: the value when the key is absent (None: required).
            why: the bounds' reason, said with a refusal.

        Raises:
            CaseError: naming the key, the value, the bound and its reason.
        """
        if name not in self.mapping and default is not None:
            return default
        value = self.mapping[name]
        if isinstance(value, bool) or not isinstance(value, Real):
            raise self.error(name, f"must be a number, got {_describe(value)}")
        number = float(value)
        if not math.isfinite(number):
            raise self.error(name, f"must be finite, got {number}")
        for bound, ok, words in (
            (gt, gt is None or number > gt, "> {}"),
            (ge, ge is None or number >= ge, ">= {}"),
            (lt, lt is None or number < lt, "< {}"),
            (le, le is None or number <= le, "<= {}"),
        ):
            if not ok:
                reason = f" ({why})" if why else ""
                raise self.error(
                    name, f"must be {words.format(f'{bound:g}')}, got {number:g}{reason}"
                )
        return number

    def integer(
        self, name: str, *, ge: int, le: int | None = None, default: int | None = None
    ) -> int:
        if name not in self.mapping and default is not None:
            return default
        value = self.mapping[name]
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(name, f"must be an integer, got {_describe(value)}")
        if value < ge:
            raise self.error(name, f"must be >= {ge}, got {value}")
        if le is not None and value > le:
            raise self.error(name, f"must be <= {le}, got {value}")
        return value

    def string(self, name: str, *, default: str | None = None) -> str:
        if name not in self.mapping and default is not None:
            return default
        value = self.mapping[name]
        if not isinstance(value, str):
            raise self.error(name, f"must be a string, got {_describe(value)}")
        return value

    def choice(self, name: str, choices: Sequence[str], *, default: str | None = None) -> str:
        value = self.string(name, default=default)
        if value not in choices:
            msg = f"unknown value {value!r} (expected one of: {', '.join(choices)})"
            raise self.error(name, msg)
        return value


def _discriminator(value: object, source: str, key: str, choices: Sequence[str]) -> str:
    """The ``type`` of a discriminated mapping, checked before its other keys."""
    if not isinstance(value, Mapping):
        raise CaseError(source, key, f"must be a mapping, got {_describe(value)}")
    if "type" not in value:
        msg = f"missing required key (expected one of: {', '.join(choices)})"
        raise CaseError(source, _join(key, "type"), msg)
    kind = value["type"]
    if not isinstance(kind, str) or kind not in choices:
        msg = f"unknown type {kind!r} (expected one of: {', '.join(choices)})"
        raise CaseError(source, _join(key, "type"), msg)
    return kind


_BUILD_AND_TURN_KEYS = (
    "kop_md_m",
    "build_rate_deg_per_30m",
    "final_inclination_deg",
    "azimuth_start_deg",
    "azimuth_end_deg",
    "td_md_m",
)


def _survey(value: object, source: str, key: str, base_dir: Path | None) -> Survey:
    kind = _discriminator(value, source, key, ("build_and_turn", "stations", "csv"))
    if kind == "build_and_turn":
        fields = _Fields(
            value, source, key, ("type", *_BUILD_AND_TURN_KEYS), ("station_spacing_m",)
        )
        kop = fields.number("kop_md_m", ge=0.0)
        return build_and_turn_survey(
            kop,
            fields.number(
                "build_rate_deg_per_30m",
                gt=0.0,
                le=MAX_BUILD_RATE_DEG_PER_30M,
                why="a short-radius well's 3°/ft, radius ≈ 6 m, is the tightest drilled",
            ),
            fields.number("final_inclination_deg", gt=0.0, le=180.0),
            fields.number("azimuth_start_deg"),
            fields.number("azimuth_end_deg"),
            # deeper than any well drilled (Kola SG-3 12 262 m; extended-reach wells ≈ 15 km)
            fields.number("td_md_m", gt=kop, le=MAX_MD_M),
            # finer than any survey needs (a gyro's continuous stations are ≈ 1 m apart)
            fields.number("station_spacing_m", ge=MIN_STATION_SPACING_M, default=30.0),
            source=source,
            key=key,
        )
    if kind == "stations":
        fields = _Fields(value, source, key, ("type", "stations"))
        stations = fields.raw("stations")
        if isinstance(stations, (str, bytes)) or not isinstance(stations, Sequence):
            raise fields.error("stations", f"must be a list of stations, got {_describe(stations)}")
        return survey_from_stations(stations, source, fields.path("stations"))
    fields = _Fields(value, source, key, ("type", "path"))
    relative = Path(fields.string("path"))
    path = relative if relative.is_absolute() or base_dir is None else base_dir / relative
    if not path.is_file():
        raise fields.error("path", f"survey CSV not found: {path}")
    return load_survey_csv(path)


def _well(value: object, source: str, base_dir: Path | None) -> WellConfig:
    fields = _Fields(value, source, "well", ("hole_diameter_m", "survey"))
    return WellConfig(
        hole_diameter_m=fields.number("hole_diameter_m", gt=0.0),
        survey=_survey(fields.raw("survey"), source, fields.path("survey"), base_dir),
    )


def _section(value: object, source: str, key: str) -> SectionConfig:
    fields = _Fields(
        value,
        source,
        key,
        ("name", "length_m", "outer_diameter_m", "inner_diameter_m"),
        SECTION_OPTIONAL,
    )
    name = fields.string("name")
    if not name.strip():
        raise fields.error("name", "must not be empty")
    outer = fields.number("outer_diameter_m", gt=0.0)
    inner = fields.number("inner_diameter_m", ge=0.0)
    if inner >= outer:
        msg = f"must be smaller than outer_diameter_m ({outer:g} m), got {inner:g}"
        raise fields.error("inner_diameter_m", msg)
    element = fields.number("element_length_m", gt=0.0) if fields.has("element_length_m") else None
    contact = (
        fields.number("contact_diameter_m", gt=0.0) if fields.has("contact_diameter_m") else outer
    )
    joint_od: float | None = None
    joint_length: float | None = None
    if fields.has("tool_joint_diameter_m") or fields.has("joint_length_m"):
        for needed in ("tool_joint_diameter_m", "joint_length_m"):
            if not fields.has(needed):
                other = "joint_length_m" if needed == "tool_joint_diameter_m" else needed
                raise fields.error(
                    needed, "is required with the other tool-joint key (tool joints need "
                    f"both their diameter and their spacing; {other} alone means nothing)",
                )  # fmt: skip
        joint_od = fields.number("tool_joint_diameter_m", gt=0.0)
        if joint_od <= max(outer, contact):
            msg = (
                f"a tool joint is larger than the body it joins: must be > "
                f"{max(outer, contact):g} m (outer / contact diameter), got {joint_od:g}"
            )
            raise fields.error("tool_joint_diameter_m", msg)
        joint_length = fields.number(
            "joint_length_m", gt=0.0, le=MAX_JOINT_LENGTH_M,
            why="API range 3 pipe, the longest joints, is 11.6-13.7 m",
        )  # fmt: skip
    return SectionConfig(
        name=name,
        length_m=fields.number("length_m", gt=0.0),
        outer_diameter_m=outer,
        inner_diameter_m=inner,
        contact_diameter_m=contact,
        element_length_m=element,
        tool_joint_diameter_m=joint_od,
        joint_length_m=joint_length,
    )


SECTION_OPTIONAL = (
    "element_length_m",
    "contact_diameter_m",
    "tool_joint_diameter_m",
    "joint_length_m",
)
"""A section's optional keys (an override may add them)."""


STRESS_FREE_SHAPES = ("straight", "chord")
"""Values of ``string.stress_free_shape`` (:class:`StringConfig`)."""


def _string(value: object, source: str, hole_diameter_m: float) -> StringConfig:
    fields = _Fields(
        value,
        source,
        "string",
        ("material", "eccentricity_m", "sections"),
        ("stress_free_shape",),
    )
    material_fields = _Fields(
        fields.raw("material"),
        source,
        fields.path("material"),
        ("density_kg_m3", "youngs_modulus_pa", "poisson_ratio"),
    )
    material = MaterialConfig(
        density_kg_m3=material_fields.number("density_kg_m3", gt=0.0),
        youngs_modulus_pa=material_fields.number("youngs_modulus_pa", gt=0.0),
        poisson_ratio=material_fields.number("poisson_ratio", gt=-1.0, lt=0.5),
    )
    raw_sections = fields.raw("sections")
    if isinstance(raw_sections, (str, bytes)) or not isinstance(raw_sections, Sequence):
        raise fields.error("sections", f"must be a list, got {_describe(raw_sections)}")
    if not raw_sections:
        raise fields.error("sections", "at least one section is required")
    sections: list[SectionConfig] = []
    for i, raw in enumerate(raw_sections):
        key = f"string.sections[{i}]"
        section = _section(raw, source, key)
        if any(other.name == section.name for other in sections):
            raise CaseError(source, f"{key}.name", f"duplicate section name {section.name!r}")
        # The bottom section is the bit: it may be full gauge. Anything above must clear the
        # hole, or it could never move laterally (and the contact law would start in overlap).
        last = i == len(raw_sections) - 1
        for name, diameter in (
            ("outer_diameter_m", section.outer_diameter_m),
            ("contact_diameter_m", section.contact_diameter_m),
            ("tool_joint_diameter_m", section.tool_joint_diameter_m or 0.0),
        ):
            too_big = diameter > hole_diameter_m if last else diameter >= hole_diameter_m
            if too_big:
                relation = "<=" if last else "<"
                msg = (
                    f"{diameter:g} m must be {relation} well.hole_diameter_m "
                    f"({hole_diameter_m:g} m)"
                )
                raise CaseError(source, f"{key}.{name}", msg)
        sections.append(section)
    return StringConfig(
        material=material,
        eccentricity_m=fields.number("eccentricity_m", ge=0.0),
        sections=tuple(sections),
        stress_free_shape=fields.choice(
            "stress_free_shape", STRESS_FREE_SHAPES, default="straight"
        ),
    )


def _mesh(value: object, source: str) -> MeshConfig:
    fields = _Fields(
        value,
        source,
        "mesh",
        ("vertical_element_length_m", "deviated_element_length_m", "vertical_limit_deg"),
    )
    return MeshConfig(
        vertical_element_length_m=fields.number("vertical_element_length_m", gt=0.0),
        deviated_element_length_m=fields.number("deviated_element_length_m", gt=0.0),
        vertical_limit_deg=fields.number("vertical_limit_deg", ge=0.0, le=90.0),
    )


def _fluid(value: object, source: str) -> FluidConfig:
    fields = _Fields(
        value,
        source,
        "fluid",
        (
            "density_kg_m3",
            "added_mass_coefficient",
            "lateral_damping_n_s_m2",
            "torsional_damping_n_m_s_m",
        ),
    )
    return FluidConfig(
        density_kg_m3=fields.number("density_kg_m3", ge=0.0),
        added_mass_coefficient=fields.number("added_mass_coefficient", ge=0.0),
        lateral_damping_n_s_m2=fields.number("lateral_damping_n_s_m2", ge=0.0),
        torsional_damping_n_m_s_m=fields.number("torsional_damping_n_m_s_m", ge=0.0),
    )


BETWEEN_NODES_MODES = ("auto", "all", "none")
"""Values of ``contact.between_nodes`` (:class:`ContactConfig`)."""
FRICTION_RADII = ("pipe", "hole")
"""Values of ``contact.friction_radius`` (:class:`ContactConfig`)."""

_REMOVED_CONTACT_KEYS = {
    "damping_n_s_m": (
        "the linear wall damper was replaced by the Hunt–Crossley normal law: set "
        "contact.restitution (coefficient of restitution, 0 < e <= 1) instead"
    ),
    "regularisation_velocity_m_s": (
        "wall friction has a true stick state now (no regularisation): remove the key; "
        "contact.mu_static is the stick limit"
    ),
}
"""Contact keys of earlier case formats, refused with what replaces them."""


def _contact(value: object, source: str) -> ContactConfig:
    if isinstance(value, Mapping):
        for name, why in _REMOVED_CONTACT_KEYS.items():
            if name in value:
                raise CaseError(source, f"contact.{name}", why)
    fields = _Fields(
        value,
        source,
        "contact",
        (
            "stiffness_n_m",
            "restitution",
            "mu_static",
            "mu_kinetic",
            "stribeck_velocity_m_s",
        ),
        (
            "between_nodes",
            "bit_gauge_clearance_m",
            "friction_radius",
            "tangential_stiffness_ratio",
        ),
    )
    mu_static = fields.number(
        "mu_static", ge=0.0, le=MAX_FRICTION,
        why="steel on rock or casing measures 0.1-0.6 (torque-and-drag friction factors)",
    )  # fmt: skip
    gauge = (
        fields.number("bit_gauge_clearance_m", ge=0.0, lt=0.05)
        if fields.has("bit_gauge_clearance_m")
        else 0.0
    )
    return ContactConfig(
        stiffness_n_m=fields.number(
            "stiffness_n_m",
            gt=0.0,
            le=MAX_CONTACT_STIFFNESS_N_M,
            why="harder than the steel pipe's own radial stiffness against a rock wall",
        ),
        restitution=fields.number("restitution", gt=0.0, le=1.0),
        mu_static=mu_static,
        mu_kinetic=fields.number("mu_kinetic", ge=0.0, le=mu_static),
        stribeck_velocity_m_s=fields.number("stribeck_velocity_m_s", gt=0.0),
        between_nodes=fields.choice("between_nodes", BETWEEN_NODES_MODES, default="auto"),
        bit_gauge_clearance_m=gauge,
        friction_radius=fields.choice("friction_radius", FRICTION_RADII, default="pipe"),
        tangential_stiffness_ratio=(
            fields.number("tangential_stiffness_ratio", gt=0.0, le=4.0)
            if fields.has("tangential_stiffness_ratio")
            else None
        ),
    )


def _damping(value: object, source: str) -> DampingConfig:
    names = ("lateral_alpha_1_s", "axial_alpha_1_s", "torsional_alpha_1_s", "stiffness_beta_s")
    fields = _Fields(value, source, "damping", names)
    return DampingConfig(*(fields.number(name, ge=0.0) for name in names))


def _top_drive(value: object, source: str) -> TopDriveConfig:
    fields = _Fields(
        value,
        source,
        "top_drive",
        (
            "inertia_kg_m2",
            "kp_n_m_s_rad",
            "ki_n_m_rad",
            "ramp_rpm_per_s",
            "max_torque_n_m",
            "max_rpm",
        ),
    )
    return TopDriveConfig(
        inertia_kg_m2=fields.number("inertia_kg_m2", gt=0.0),
        kp_n_m_s_rad=fields.number("kp_n_m_s_rad", gt=0.0),
        ki_n_m_rad=fields.number("ki_n_m_rad", ge=0.0),
        ramp_rpm_per_s=fields.number("ramp_rpm_per_s", gt=0.0),
        max_torque_n_m=fields.number("max_torque_n_m", gt=0.0),
        max_rpm=fields.number("max_rpm", gt=0.0),
    )


def _hoist(value: object, source: str) -> HoistConfig:
    fields = _Fields(
        value,
        source,
        "hoist",
        (
            "hook_stiffness_n_m",
            "hook_damping_n_s_m",
            "kp_m_s_per_n",
            "ki_1_s_per_n",
            "wob_ramp_n_per_s",
            "tag_speed_m_s",
            "max_block_speed_m_s",
            "max_wob_n",
            "off_bottom_m",
        ),
    )
    max_block_speed = fields.number("max_block_speed_m_s", gt=0.0)
    return HoistConfig(
        hook_stiffness_n_m=fields.number("hook_stiffness_n_m", gt=0.0),
        hook_damping_n_s_m=fields.number("hook_damping_n_s_m", ge=0.0),
        kp_m_s_per_n=fields.number("kp_m_s_per_n", ge=0.0),
        ki_1_s_per_n=fields.number("ki_1_s_per_n", ge=0.0),
        wob_ramp_n_per_s=fields.number("wob_ramp_n_per_s", gt=0.0),
        tag_speed_m_s=fields.number("tag_speed_m_s", gt=0.0, le=max_block_speed),
        max_block_speed_m_s=max_block_speed,
        max_wob_n=fields.number("max_wob_n", gt=0.0),
        off_bottom_m=fields.number("off_bottom_m", ge=0.0),
    )


_QUASI_STATIC_KEYS = (
    "radius_m",
    "contact_stiffness_n_m",
    "contact_damping_n_s_m",
    "intrinsic_specific_energy_pa",
    "zeta",
    "contact_strength_pa",
    "wear_flat_length_m",
    "friction_coefficient",
    "gamma",
    "blades",
)


_PDC_KEYS = (
    "radius_m",
    "intrinsic_specific_energy_pa",
    "zeta",
    "contact_strength_pa",
    "wear_flat_length_m",
    "friction_coefficient",
    "gamma",
    "predecessors",
)
_PDC_OPTIONAL = ("history_revolutions", "contact_depth_m", "layout", "cutters")
_LAYOUT_KEYS = (
    "blades",
    "cutters_per_blade",
    "cutter_diameter_m",
    "back_rake_deg",
    "inner_radius_m",
)
_CUTTER_KEYS = ("radius_m", "blade_angle_deg", "diameter_m", "back_rake_deg")
_ROLLER_CONE_KEYS = (
    "radius_m",
    "cones",
    "formation_stiffness_n_m",
    "formation_damping_n_s_m",
    "lobe_amplitude_m",
    "friction_coefficient",
    "drillability_m_per_n_rev",
)


def _pdc(value: object, source: str, hole_diameter_m: float) -> PdcBitConfig:
    fields = _Fields(value, source, "bit", ("type", *_PDC_KEYS), _PDC_OPTIONAL)
    radius = fields.number("radius_m", gt=0.0, le=0.5 * hole_diameter_m * (1.0 + 1e-9))
    if fields.has("layout") == fields.has("cutters"):
        raise fields.error("layout", "give exactly one of 'layout' (generated) or 'cutters'")
    cutters: list[CutterConfig] = []
    if fields.has("layout"):
        lay = _Fields(fields.raw("layout"), source, "bit.layout", _LAYOUT_KEYS)
        blades = lay.integer("blades", ge=1)
        per_blade = lay.integer("cutters_per_blade", ge=1)
        diameter = lay.number("cutter_diameter_m", gt=0.0, lt=radius)
        rake = math.radians(lay.number("back_rake_deg", ge=0.0, lt=80.0))
        inner = lay.number("inner_radius_m", ge=0.0, lt=radius - 0.5 * diameter)
        outer = radius - 0.5 * diameter
        for b in range(blades):
            for k in range(per_blade):
                r = inner if per_blade == 1 else inner + (outer - inner) * k / (per_blade - 1)
                cutters.append(CutterConfig(r, 2.0 * math.pi * b / blades, 0.0, diameter, rake))
    else:
        raw = fields.raw("cutters")
        if not isinstance(raw, list) or not raw:
            raise fields.error("cutters", "must be a non-empty list of cutters")
        for i, item in enumerate(raw):
            key = f"bit.cutters[{i}]"
            cf = _Fields(item, source, key, _CUTTER_KEYS, ("profile_height_m",))
            diameter = cf.number("diameter_m", gt=0.0)
            r = cf.number("radius_m", ge=0.0)
            if r + 0.5 * diameter > radius * (1.0 + 1e-9):
                msg = f"cutter (radius + diameter/2) outside the bit radius {radius:g} m"
                raise cf.error("radius_m", msg)
            cutters.append(
                CutterConfig(
                    r,
                    math.radians(cf.number("blade_angle_deg")) % (2.0 * math.pi),
                    cf.number("profile_height_m", ge=0.0, default=0.0),
                    diameter,
                    math.radians(cf.number("back_rake_deg", ge=0.0, lt=80.0)),
                )
            )
        seen: dict[tuple[float, float], int] = {}
        for i, c in enumerate(cutters):
            spot = (round(c.radius_m, 6), round(c.blade_angle_rad, 6))
            if spot in seen:
                msg = f"duplicate cutter position (same radius and angle as cutters[{seen[spot]}])"
                raise CaseError(source, f"bit.cutters[{i}]", msg)
            seen[spot] = i
    return PdcBitConfig(
        radius_m=radius,
        intrinsic_specific_energy_pa=fields.number("intrinsic_specific_energy_pa", gt=0.0),
        zeta=fields.number("zeta", gt=0.0),
        contact_strength_pa=fields.number("contact_strength_pa", gt=0.0),
        wear_flat_length_m=fields.number("wear_flat_length_m", ge=0.0),
        friction_coefficient=fields.number("friction_coefficient", ge=0.0),
        gamma=fields.number("gamma", gt=0.0),
        predecessors=fields.integer("predecessors", ge=1),
        history_revolutions=fields.number("history_revolutions", gt=1.0, default=4.0),
        contact_depth_m=fields.number("contact_depth_m", gt=0.0, default=1.0e-4),
        cutters=tuple(cutters),
    )


def _roller_cone(value: object, source: str, hole_diameter_m: float) -> RollerConeBitConfig:
    fields = _Fields(value, source, "bit", ("type", *_ROLLER_CONE_KEYS))
    return RollerConeBitConfig(
        radius_m=fields.number("radius_m", gt=0.0, le=0.5 * hole_diameter_m * (1.0 + 1e-9)),
        cones=fields.integer("cones", ge=1),
        formation_stiffness_n_m=fields.number("formation_stiffness_n_m", gt=0.0),
        formation_damping_n_s_m=fields.number("formation_damping_n_s_m", ge=0.0),
        lobe_amplitude_m=fields.number("lobe_amplitude_m", ge=0.0),
        friction_coefficient=fields.number("friction_coefficient", ge=0.0),
        drillability_m_per_n_rev=fields.number("drillability_m_per_n_rev", gt=0.0),
    )


def _bit(value: object, source: str, hole_diameter_m: float) -> BitConfig:
    kind = _discriminator(
        value, source, "bit", ("pdc", "roller_cone", "quasi_static", "off_bottom")
    )
    if kind == "off_bottom":
        _Fields(value, source, "bit", ("type",))
        return OffBottomBitConfig()
    if kind == "pdc":
        return _pdc(value, source, hole_diameter_m)
    if kind == "roller_cone":
        return _roller_cone(value, source, hole_diameter_m)
    fields = _Fields(value, source, "bit", ("type", *_QUASI_STATIC_KEYS))
    # 1e-9 relative slack: radius 0.0825 against hole 0.165 / 2 must pass whatever rounding.
    return QuasiStaticBitConfig(
        radius_m=fields.number("radius_m", gt=0.0, le=0.5 * hole_diameter_m * (1.0 + 1e-9)),
        contact_stiffness_n_m=fields.number("contact_stiffness_n_m", gt=0.0),
        contact_damping_n_s_m=fields.number("contact_damping_n_s_m", ge=0.0),
        intrinsic_specific_energy_pa=fields.number("intrinsic_specific_energy_pa", gt=0.0),
        zeta=fields.number("zeta", gt=0.0),
        contact_strength_pa=fields.number("contact_strength_pa", ge=0.0),
        wear_flat_length_m=fields.number("wear_flat_length_m", ge=0.0),
        friction_coefficient=fields.number("friction_coefficient", ge=0.0),
        gamma=fields.number("gamma", gt=0.0),
        blades=fields.integer("blades", ge=1),
    )


MAX_DT_S = 1.0e-2
"""Largest time step a case may give (s)."""

MAX_MD_M = 2.0e4
"""Deepest survey a case may give (m)."""

MAX_BUILD_RATE_DEG_PER_30M = 300.0
"""Tightest build a case may give (°/30 m): a short-radius well's 3°/ft (radius ≈ 6 m)."""

MAX_JOINT_LENGTH_M = 15.0
"""Longest joint a case may give (m): API range 3 pipe is 11.6–13.7 m."""

MAX_CONTACT_STIFFNESS_N_M = 1.0e11
"""Stiffest wall a case may give (N/m): 500× the default 2×10⁸, beyond a steel pipe's own radial
stiffness against rock (≈ 10⁹–10¹⁰ N/m)."""

MAX_FRICTION = 1.5
"""Largest friction coefficient a case may give (-): steel on rock or casing measures 0.1–0.6
(torque-and-drag friction factors; Johancsik et al., SPE 11380, 1984)."""

MIN_STATION_SPACING_M = 0.1
"""Finest spacing of a build-and-turn survey's stations (m)."""

MAX_NODES = 20_000
"""Most nodes a mesh may have: 120 000 DOFs, far beyond what runs in real time (the field
case has 287), and refused before anything is allocated."""


def _check_node_count(string: StringConfig, mesh: MeshConfig, source: str) -> None:
    """Refuse element lengths that would mesh the string into more than :data:`MAX_NODES`.

    The estimate takes each section at its own element length or the mesh's shorter one (at
    its tool joints' spacing where that is shorter), an upper bound of the nodes
    :func:`.mesh.build_mesh` makes.

    Raises:
        CaseError: naming the element-length key that sets the finest elements.
    """
    shortest_mesh = min(mesh.vertical_element_length_m, mesh.deviated_element_length_m)
    mesh_key = (
        "mesh.vertical_element_length_m"
        if mesh.vertical_element_length_m <= mesh.deviated_element_length_m
        else "mesh.deviated_element_length_m"
    )
    nodes = 1.0
    finest = (math.inf, mesh_key)
    for i, section in enumerate(string.sections):
        length = section.element_length_m
        key = f"string.sections[{i}].element_length_m"
        if length is None:
            length, key = shortest_mesh, mesh_key
        if section.joint_length_m is not None:
            # A node at every tool joint, each joint split into the whole number of elements
            # nearest the target: elements as short as the joint or ⅔ of the target.
            spacing = min(section.joint_length_m, 2.0 * length / 3.0)
            if section.joint_length_m < length:
                key = f"string.sections[{i}].joint_length_m"
            length = spacing
        nodes += math.ceil(section.length_m / length) if length > 0.0 else math.inf
        finest = min(finest, (length, key))
    if not nodes <= MAX_NODES:
        msg = (
            f"meshes the string into about {nodes:.3g} nodes, more than the {MAX_NODES} a "
            f"case may have (element length {finest[0]:g} m)"
        )
        raise CaseError(source, finest[1], msg)


def _solver(value: object, source: str) -> SolverConfig:
    fields = _Fields(
        value,
        source,
        "solver",
        ("dt_s", "newmark_gamma", "newmark_beta", "max_iterations", "tolerance", "jacobian"),
        ("acceptance", "threads"),
    )
    # Above 10 ms a step would not resolve even the bit's delay (one blade pass at 150 rpm
    # with 4 blades is 0.1 s) nor the string's lateral modes (tens of Hz).
    dt_s = fields.number("dt_s", gt=0.0, le=MAX_DT_S)
    # Stamps are integer ns and time is step count × dt_ns: dt must be a whole number of
    # nanoseconds or stamps and simulated time drift apart.
    nanoseconds = dt_to_ns(dt_s)
    if nanoseconds is None:
        raise fields.error("dt_s", f"must be a whole number of nanoseconds, got {dt_s!r} s")
    gamma = fields.number(
        "newmark_gamma", ge=0.5, le=1.0,
        why="γ < ½ amplifies every mode; above 1 no scheme in use damps that much",
    )  # fmt: skip
    return SolverConfig(
        dt_s=nanoseconds * 1e-9,
        newmark_gamma=gamma,
        newmark_beta=fields.number(
            "newmark_beta",
            ge=0.5 * gamma,
            le=1.0,
            why="unconditionally stable needs 2β ≥ γ: the string's axial and contact modes "
            "are far above 1/dt",
        ),
        max_iterations=fields.integer("max_iterations", ge=1),
        tolerance=fields.number("tolerance", gt=0.0),
        jacobian=cast(
            Literal["reuse", "per_step"], fields.choice("jacobian", ("reuse", "per_step"))
        ),
        acceptance=cast(
            Literal["bounded", "applied"],
            fields.choice("acceptance", ("bounded", "applied"), default="bounded"),
        ),
        threads=fields.integer("threads", ge=1, le=2, default=2),
    )


def _operation(
    value: object,
    source: str,
    top_drive: TopDriveConfig,
    hoist: HoistConfig,
    string_length_m: float,
) -> OperationConfig:
    fields = _Fields(value, source, "operation", ("rpm", "wob_n", "statistics_start_s"), ("kicks",))
    kicks: list[KickConfig] = []
    if fields.has("kicks"):
        raw = fields.raw("kicks")
        if isinstance(raw, (str, bytes)) or not isinstance(raw, Sequence):
            raise fields.error("kicks", f"must be a list, got {_describe(raw)}")
        for i, entry in enumerate(raw):
            kick = _Fields(
                entry, source, f"operation.kicks[{i}]", ("time_s", "md_m", "impulse_n_s"),
                ("direction_deg",),
            )  # fmt: skip
            direction = kick.number("direction_deg") if kick.has("direction_deg") else 0.0
            kicks.append(
                KickConfig(
                    time_s=kick.number("time_s", ge=0.0),
                    md_m=kick.number("md_m", ge=0.0, le=string_length_m),
                    impulse_n_s=kick.number("impulse_n_s", gt=0.0),
                    direction_deg=direction,
                )
            )
    return OperationConfig(
        rpm=fields.number("rpm", ge=0.0, le=top_drive.max_rpm),
        wob_n=fields.number("wob_n", ge=0.0, le=hoist.max_wob_n),
        statistics_start_s=fields.number("statistics_start_s", ge=0.0),
        kicks=tuple(sorted(kicks, key=lambda k: k.time_s)),
    )


def parse_telemetry_points(
    value: object, source: str, key_prefix: str, string_length_m: float | None = None
) -> tuple[TelemetryPointConfig, ...]:
    """Validate a list of telemetry points: the one parser of case files and msg_configs.

    Each entry is ``{name, md_m}`` or ``{name, above_bit_m}``. Names are unique, letters,
    digits and ``_``, starting with a letter (:data:`POINT_NAME`); exactly one position is
    given, a finite distance (m) ≥ 0 and, when the string length is known, within the string.

    Args:
        value: the parsed YAML list.
        source: file (or label) named in errors.
        key_prefix: dotted key of the list in that file (``telemetry.points``,
            ``telemetry_points``); errors name ``<key_prefix>[i].<field>``.
        string_length_m: total string length (m) the positions must lie within, or None
            when the string is not known yet (only ≥ 0 is checked).

    Returns:
        The points in file order (empty for an empty list).

    Raises:
        CaseError: not a list, an entry not a mapping, an unknown / missing key, a bad or
            duplicate name, no or both positions, a position outside the string.
    """
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
        raise CaseError(source, key_prefix, f"must be a list, got {_describe(value)}")
    points: list[TelemetryPointConfig] = []
    for i, raw in enumerate(value):
        key = f"{key_prefix}[{i}]"
        point = _Fields(raw, source, key, ("name",), ("md_m", "above_bit_m"))
        name = point.string("name")
        if not POINT_NAME.fullmatch(name):
            msg = f"must be letters, digits and _, starting with a letter, got {name!r}"
            raise point.error("name", msg)
        if name == BIT_SENSOR_NAME:
            msg = f"{name!r} is the bit's own sensor (its channels are /drill/bit/...)"
            raise point.error("name", msg)
        if any(other.name == name for other in points):
            raise point.error("name", f"duplicate telemetry point name {name!r}")
        if point.has("md_m") == point.has("above_bit_m"):
            raise CaseError(source, key, "give exactly one of md_m / above_bit_m")
        position = "md_m" if point.has("md_m") else "above_bit_m"
        distance = point.number(position)
        if string_length_m is None:
            if distance < 0.0:
                raise point.error(position, f"must be >= 0 m, got {distance:g}")
        elif not 0.0 <= distance <= string_length_m:
            limit = f"must be within the string [0, {string_length_m:g}] m"
            raise point.error(position, f"{limit}, got {distance:g}")
        points.append(
            TelemetryPointConfig(
                name=name,
                md_m=distance if position == "md_m" else None,
                above_bit_m=distance if position == "above_bit_m" else None,
            )
        )
    return tuple(points)


def _telemetry(
    value: object, source: str, string_length_m: float, dt_s: float
) -> tuple[tuple[TelemetryPointConfig, ...], float]:
    fields = _Fields(value, source, "telemetry", ("points",), ("burst_interval_s",))
    burst = fields.number("burst_interval_s", gt=0.0, default=1.0)
    if burst < dt_s:
        raise fields.error(
            "burst_interval_s",
            f"must be at least one step (solver.dt_s = {dt_s:g} s), got {burst:g}",
        )
    raw_points = fields.raw("points")
    if raw_points is None:
        return (), burst
    points = parse_telemetry_points(raw_points, source, fields.path("points"), string_length_m)
    return points, burst


_TOP_LEVEL_REQUIRED = (
    "name",
    "well",
    "string",
    "mesh",
    "fluid",
    "contact",
    "damping",
    "top_drive",
    "hoist",
    "bit",
    "solver",
    "operation",
    "telemetry",
)
_TOP_LEVEL_OPTIONAL = ("description", "gravity_m_s2", "connection")

_CONNECTION_KEYS = (
    "stand_length_m",
    "pickup_m",
    "pickup_speed_m_s",
    "spin_down_s",
    "slips_time_s",
)

#: The longest stand accepted (m): four range-3 joints (API Spec 5DP: 38–45 ft), more than any
#: derrick racks.
MAX_STAND_LENGTH_M = 4 * 13.72


def _connection(
    value: object, source: str, string: StringConfig, hoist: HoistConfig
) -> ConnectionConfig:
    fields = _Fields(value, source, "connection", (), _CONNECTION_KEYS)
    top = string.sections[0]
    joint = top.joint_length_m
    stand = fields.number(
        "stand_length_m",
        gt=0.0,
        le=MAX_STAND_LENGTH_M,
        default=3.0 * joint if joint is not None else 3 * 9.144,
    )
    if joint is not None:
        joints = stand / joint
        if abs(joints - round(joints)) > 1e-6 or round(joints) < 1:
            msg = (
                f"must be a whole number of the top section's {joint:g} m joints "
                f"(section {top.name!r}), got {stand:g} m"
            )
            raise fields.error("stand_length_m", msg)
    return ConnectionConfig(
        stand_length_m=stand,
        pickup_m=fields.number("pickup_m", gt=0.0, le=30.0, default=1.0),
        pickup_speed_m_s=fields.number(
            "pickup_speed_m_s",
            gt=0.0,
            le=hoist.max_block_speed_m_s,
            default=min(0.1, hoist.max_block_speed_m_s),
        ),
        spin_down_s=fields.number("spin_down_s", ge=0.0, le=3600.0, default=10.0),
        slips_time_s=fields.number("slips_time_s", ge=0.0, le=3600.0, default=90.0),
    )


def case_from_mapping(
    mapping: Mapping[str, Any], source: str, *, base_dir: Path | None = None
) -> Case:
    """Validate a raw case mapping (e.g. after :func:`apply_overrides`).

    Args:
        mapping: the parsed YAML document.
        source: file or label used in error messages and kept as ``Case.source``.
        base_dir: directory that a relative CSV survey path is relative to; defaults to the
            directory of ``source`` when that is an existing file, else the current directory.

    Returns:
        The validated case.

    Raises:
        CaseError: naming ``source`` and the dotted key of the first problem found.
    """
    if base_dir is None:
        source_path = Path(source)
        base_dir = source_path.resolve().parent if source_path.is_file() else None
    fields = _Fields(mapping, source, "", _TOP_LEVEL_REQUIRED, _TOP_LEVEL_OPTIONAL)
    name = fields.string("name")
    if not name.strip():
        raise fields.error("name", "must not be empty")
    well = _well(fields.raw("well"), source, base_dir)
    string = _string(fields.raw("string"), source, well.hole_diameter_m)
    total_length = string.total_length_m
    if total_length > well.survey.total_depth_m * (1.0 + 1e-12):
        msg = (
            f"total string length {total_length:g} m exceeds the survey's total depth "
            f"{well.survey.total_depth_m:g} m"
        )
        raise CaseError(source, "string.sections", msg)
    top_drive = _top_drive(fields.raw("top_drive"), source)
    hoist = _hoist(fields.raw("hoist"), source)
    description = fields.string("description", default="")
    gravity_m_s2 = fields.number("gravity_m_s2", gt=0.0, default=9.81)
    mesh = _mesh(fields.raw("mesh"), source)
    _check_node_count(string, mesh, source)
    fluid = _fluid(fields.raw("fluid"), source)
    contact = _contact(fields.raw("contact"), source)
    damping = _damping(fields.raw("damping"), source)
    bit = _bit(fields.raw("bit"), source, well.hole_diameter_m)
    solver = _solver(fields.raw("solver"), source)
    operation = _operation(fields.raw("operation"), source, top_drive, hoist, total_length)
    telemetry_points, burst_interval_s = _telemetry(
        fields.raw("telemetry"), source, total_length, solver.dt_s
    )
    connection = _connection(
        fields.raw("connection") if fields.has("connection") else {}, source, string, hoist
    )
    return Case(
        name=name,
        description=description,
        gravity_m_s2=gravity_m_s2,
        well=well,
        string=string,
        mesh=mesh,
        fluid=fluid,
        contact=contact,
        damping=damping,
        top_drive=top_drive,
        hoist=hoist,
        bit=bit,
        solver=solver,
        operation=operation,
        telemetry_points=telemetry_points,
        burst_interval_s=burst_interval_s,
        connection=connection,
        source=source,
        mapping=copy.deepcopy(dict(mapping)),
        base_dir=base_dir,
    )


def override_case(case: Case, overrides: Mapping[str, Any], label: str) -> Case:
    """The case with dotted-key overrides applied and validated again as a whole.

    Every override of a loaded case — a node's ``dt_s``, a msg_config's telemetry points, the
    time-step study's dt, a sweep point — goes through here, so the same rules and the same
    error messages hold wherever a value comes from.

    Args:
        case: a validated case (it keeps the mapping it was read from).
        overrides: dotted key (see :func:`apply_overrides`) → new value; an empty mapping
            returns ``case`` itself.
        label: where the overrides come from, for the source of error messages
            (``"<parameters>"``, a msg_config path, ...).

    Returns:
        The new validated case; its ``source`` is ``"<case source> + <label>"``.

    Raises:
        CaseError: naming the source and the dotted key of the first problem.
    """
    if not overrides:
        return case
    if not case.mapping:
        raise CaseError(label, "<case>", "the case was not built from a mapping; cannot override")
    try:
        mapping = apply_overrides(case.mapping, overrides)
    except CaseError as err:
        raise CaseError(label, err.key, err.message) from None
    return case_from_mapping(mapping, f"{case.source} + {label}", base_dir=case.base_dir)


# ------------------------------------------------------------------------------ overrides

_OVERRIDE_SOURCE = "<overrides>"
_PATH_TOKEN = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")

# Keys that are optional in the schema, so an override may add them where they are absent.
_ADDABLE: dict[tuple[str, ...], tuple[str, ...]] = {
    (): _TOP_LEVEL_OPTIONAL,
    ("well", "survey"): ("station_spacing_m",),
    ("string", "sections"): SECTION_OPTIONAL,
    ("telemetry", "points"): ("md_m", "above_bit_m"),
    ("telemetry",): ("burst_interval_s",),
    ("operation",): ("kicks",),
    ("contact",): (
        "between_nodes",
        "bit_gauge_clearance_m",
        "friction_radius",
        "tangential_stiffness_ratio",
    ),
    ("operation", "kicks"): ("direction_deg",),
    ("connection",): _CONNECTION_KEYS,
}
# Setting one of these removes the other: a telemetry point has exactly one position.
_EXCLUSIVE = {"md_m": "above_bit_m", "above_bit_m": "md_m"}


def _parse_path(dotted: str) -> list[str | int]:
    tokens: list[str | int] = []
    for part in dotted.split("."):
        match = _PATH_TOKEN.fullmatch(part)
        if match is None:
            raise CaseError(_OVERRIDE_SOURCE, dotted, f"malformed key path (at {part!r})")
        tokens.append(match.group(1))
        tokens.extend(int(index) for index in re.findall(r"\[(\d+)\]", match.group(2)))
    return tokens


def apply_overrides(mapping: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Return a deep copy of a raw case mapping with dotted-key overrides applied.

    Keys are dotted paths with list indices, e.g. ``operation.rpm`` or
    ``string.sections[2].length_m``. Every container on the path must exist; the last key
    must exist already, unless it is an optional schema key (``description``,
    ``gravity_m_s2``, ``well.survey.station_spacing_m``, a section's ``element_length_m`` /
    ``contact_diameter_m`` / ``tool_joint_diameter_m`` / ``joint_length_m``, a telemetry
    point's ``md_m`` / ``above_bit_m``). Setting a telemetry point's ``md_m`` removes its
    ``above_bit_m`` and vice versa. Values are not validated here: pass the result to
    :func:`case_from_mapping`.

    Args:
        mapping: raw case mapping (not modified).
        overrides: dotted key → new value.

    Returns:
        The updated copy.

    Raises:
        CaseError: source ``<overrides>``, key = the dotted path, if the path does not exist.
    """
    result: dict[str, Any] = copy.deepcopy(dict(mapping))
    for dotted, value in overrides.items():
        tokens = _parse_path(dotted)
        container: Any = result
        names: list[str] = []
        for depth, token in enumerate(tokens[:-1]):
            where = ".".join(str(t) for t in tokens[: depth + 1])
            if isinstance(token, int):
                if not isinstance(container, list) or not 0 <= token < len(container):
                    raise CaseError(_OVERRIDE_SOURCE, dotted, f"no list element at {where}")
            elif not isinstance(container, dict) or token not in container:
                raise CaseError(_OVERRIDE_SOURCE, dotted, f"unknown key path (at {token!r})")
            else:
                names.append(token)
            container = container[token]
        last = tokens[-1]
        if isinstance(last, int):
            if not isinstance(container, list) or not 0 <= last < len(container):
                raise CaseError(_OVERRIDE_SOURCE, dotted, "no such list element")
            container[last] = copy.deepcopy(value)
            continue
        if not isinstance(container, dict):
            raise CaseError(_OVERRIDE_SOURCE, dotted, "parent is not a mapping")
        if last not in container and last not in _ADDABLE.get(tuple(names), ()):
            known = ", ".join(str(k) for k in container)
            msg = f"unknown key path (at {last!r}; existing keys: {known})"
            raise CaseError(_OVERRIDE_SOURCE, dotted, msg)
        if tuple(names) == ("telemetry", "points") and last in _EXCLUSIVE:
            container.pop(_EXCLUSIVE[last], None)
        container[last] = copy.deepcopy(value)
    return result
