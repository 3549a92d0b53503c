"""Cross-section properties of the drill string's tubulars (paper Table 1).

A hollow circular steel section filled with, and immersed in, drilling fluid. Masses per length
separate what moves axially and in torsion (steel only: the mud column is assumed not to follow
fast axial/torsional vibration) from what moves laterally (steel + internal mud + added mass of
the displaced annular fluid).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["SectionProperties", "section_properties"]


@dataclass(frozen=True, slots=True)
class SectionProperties:
    """Mechanical properties of one tubular section (SI units).

    Attributes:
        outer_radius_m: pipe body outer radius (m).
        inner_radius_m: bore radius (m), 0 for a solid section.
        contact_radius_m: radius of the surface that touches the wall (m).
        area_m2: steel cross-section area A (m²).
        inertia_m4: second moment of area I about a diameter (m⁴).
        polar_m4: polar moment J = 2 I (m⁴).
        youngs_modulus_pa: E (Pa).
        shear_modulus_pa: G = E / (2(1 + ν)) (Pa).
        steel_mass_per_length_kg_m: ρ_s A (kg/m), axial and torsional inertia.
        lateral_mass_per_length_kg_m: ρ_s A + ρ_f A_bore + C_a ρ_f A_outer (kg/m).
        rotary_inertia_per_length_kg_m: ρ_s I (kg·m), bending rotary inertia.
        polar_inertia_per_length_kg_m: ρ_s J (kg·m), torsional inertia.
        buoyed_weight_per_length_n_m: (ρ_s − ρ_f) A g (N/m), fluid-filled string.
    """

    outer_radius_m: float
    inner_radius_m: float
    contact_radius_m: float
    area_m2: float
    inertia_m4: float
    polar_m4: float
    youngs_modulus_pa: float
    shear_modulus_pa: float
    steel_mass_per_length_kg_m: float
    lateral_mass_per_length_kg_m: float
    rotary_inertia_per_length_kg_m: float
    polar_inertia_per_length_kg_m: float
    buoyed_weight_per_length_n_m: float

    @property
    def ea_n(self) -> float:
        """Axial rigidity EA (N)."""
        return self.youngs_modulus_pa * self.area_m2

    @property
    def ei_n_m2(self) -> float:
        """Bending rigidity EI (N·m²)."""
        return self.youngs_modulus_pa * self.inertia_m4

    @property
    def gj_n_m2(self) -> float:
        """Torsional rigidity GJ (N·m²)."""
        return self.shear_modulus_pa * self.polar_m4


def section_properties(
    outer_diameter_m: float,
    inner_diameter_m: float,
    contact_diameter_m: float,
    density_kg_m3: float,
    youngs_modulus_pa: float,
    poisson_ratio: float,
    fluid_density_kg_m3: float,
    added_mass_coefficient: float,
    gravity_m_s2: float,
) -> SectionProperties:
    """Properties of a hollow circular section.

    Args:
        outer_diameter_m: outer diameter (m).
        inner_diameter_m: inner diameter (m), 0 for solid.
        contact_diameter_m: diameter of the wall-contact surface (m).
        density_kg_m3: steel density (kg/m³).
        youngs_modulus_pa: Young's modulus (Pa).
        poisson_ratio: Poisson's ratio (-).
        fluid_density_kg_m3: drilling-fluid density (kg/m³).
        added_mass_coefficient: lateral added-mass coefficient of the annular fluid (-).
        gravity_m_s2: gravitational acceleration (m/s²).

    Returns:
        The section properties.

    Raises:
        ValueError: if the geometry is impossible (checked again here for direct callers).
    """
    if not 0.0 <= inner_diameter_m < outer_diameter_m:
        msg = f"inner diameter {inner_diameter_m} m must be in [0, outer {outer_diameter_m} m)"
        raise ValueError(msg)
    ro = 0.5 * outer_diameter_m
    ri = 0.5 * inner_diameter_m
    area = math.pi * (ro**2 - ri**2)
    inertia = math.pi / 4.0 * (ro**4 - ri**4)
    polar = 2.0 * inertia
    shear = youngs_modulus_pa / (2.0 * (1.0 + poisson_ratio))
    bore_area = math.pi * ri**2
    outer_area = math.pi * ro**2
    return SectionProperties(
        outer_radius_m=ro,
        inner_radius_m=ri,
        contact_radius_m=0.5 * contact_diameter_m,
        area_m2=area,
        inertia_m4=inertia,
        polar_m4=polar,
        youngs_modulus_pa=youngs_modulus_pa,
        shear_modulus_pa=shear,
        steel_mass_per_length_kg_m=density_kg_m3 * area,
        lateral_mass_per_length_kg_m=density_kg_m3 * area
        + fluid_density_kg_m3 * bore_area
        + added_mass_coefficient * fluid_density_kg_m3 * outer_area,
        rotary_inertia_per_length_kg_m=density_kg_m3 * inertia,
        polar_inertia_per_length_kg_m=density_kg_m3 * polar,
        buoyed_weight_per_length_n_m=(density_kg_m3 - fluid_density_kg_m3) * area * gravity_m_s2,
    )
