"""Finite-element mesh of the string along the well: node MDs and element sections.

The string hangs from the rig floor (MD 0 at the top node) and its nodes are placed along the
hole axis at reference measured depths. Element lengths follow the paper (§5): the section's
own ``element_length_m`` where given, otherwise the vertical length above the kick-off and the
deviated length below it; each stretch is split into equal elements no longer than the target.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .case import Case
from .section import SectionProperties, section_properties

__all__ = ["Mesh", "build_mesh"]


@dataclass(frozen=True, slots=True)
class Mesh:
    """Nodes and elements of the string.

    Attributes:
        node_md_m: reference MD of each node, top (0) to bit (m).
        element_section: index into ``sections`` for each element.
        sections: properties of each case section, top to bottom.
        section_names: names of the case sections.
    """

    node_md_m: NDArray[np.float64]
    element_section: NDArray[np.int64]
    sections: tuple[SectionProperties, ...]
    section_names: tuple[str, ...]

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return int(self.node_md_m.size)

    @property
    def n_elements(self) -> int:
        """Number of elements."""
        return int(self.element_section.size)

    def nearest_node(self, md_m: float) -> int:
        """Index of the node closest to a measured depth (m)."""
        return int(np.argmin(np.abs(self.node_md_m - md_m)))


def _split(start: float, end: float, target: float) -> list[float]:
    count = max(1, math.ceil((end - start) / target - 1e-9))
    return [start + (end - start) * k / count for k in range(1, count + 1)]


def build_mesh(case: Case) -> Mesh:
    """Mesh the case's string.

    Args:
        case: the validated case.

    Returns:
        The mesh, nodes from the top (MD 0) to the bit.
    """
    survey = case.well.survey
    mesh_cfg = case.mesh
    material = case.string.material
    # MD below which the hole counts as vertical for the element-length rule.
    probe = np.linspace(0.0, float(survey.total_depth_m), 20001)
    inc = survey.inclination_azimuth_rad(probe)[0]
    deviated = np.nonzero(inc > math.radians(mesh_cfg.vertical_limit_deg))[0]
    md_deviate = float(probe[deviated[0]]) if deviated.size else math.inf

    sections = []
    names = []
    md = [0.0]
    element_section: list[int] = []
    top = 0.0
    for index, sec in enumerate(case.string.sections):
        props = section_properties(
            outer_diameter_m=sec.outer_diameter_m,
            inner_diameter_m=sec.inner_diameter_m,
            contact_diameter_m=sec.contact_diameter_m,
            density_kg_m3=material.density_kg_m3,
            youngs_modulus_pa=material.youngs_modulus_pa,
            poisson_ratio=material.poisson_ratio,
            fluid_density_kg_m3=case.fluid.density_kg_m3,
            added_mass_coefficient=case.fluid.added_mass_coefficient,
            gravity_m_s2=case.gravity_m_s2,
        )
        sections.append(props)
        names.append(sec.name)
        bottom = top + sec.length_m
        if sec.element_length_m is not None:
            new = _split(top, bottom, sec.element_length_m)
        elif top < md_deviate < bottom:
            new = _split(top, md_deviate, mesh_cfg.vertical_element_length_m)
            new += _split(md_deviate, bottom, mesh_cfg.deviated_element_length_m)
        elif bottom <= md_deviate:
            new = _split(top, bottom, mesh_cfg.vertical_element_length_m)
        else:
            new = _split(top, bottom, mesh_cfg.deviated_element_length_m)
        md.extend(new)
        element_section.extend([index] * len(new))
        top = bottom
    return Mesh(
        node_md_m=np.asarray(md, dtype=np.float64),
        element_section=np.asarray(element_section, dtype=np.int64),
        sections=tuple(sections),
        section_names=tuple(names),
    )
