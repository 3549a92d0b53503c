"""Survey: minimum-curvature positions, arc interpolation, borehole frames, loaders."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from drill_sim_ros.core.errors import CaseError, SurveyError
from drill_sim_ros.core.survey import (
    Survey,
    build_and_turn_survey,
    load_survey_csv,
    save_survey_csv,
    survey_from_stations,
)


def _survey_deg(md: list[float], inc_deg: list[float], azi_deg: list[float]) -> Survey:
    return Survey(np.array(md), np.radians(inc_deg), np.radians(azi_deg))


def _default_well() -> Survey:
    # docs/model.md §1 default well.
    return build_and_turn_survey(1200.0, 4.0, 90.0, 0.0, 20.0, 2175.0)


# ------------------------------------------------------------------- minimum curvature


def test_minimum_curvature_textbook_example() -> None:
    """The classic two-station example of directional-drilling textbooks.

    Station 1: MD 3500, I = 15°, A = 20°; station 2: MD 3600, I = 19°, A = 25° (the
    worked-example layout of Bourgoyne et al., *Applied Drilling Engineering*, §8.1, SPE
    Textbook Series vol. 2; units are immaterial, we use metres). Values recomputed by hand:

        cos β = cos(I2 − I1) − sin I1 sin I2 (1 − cos(A2 − A1))
              = 0.99756405 − 0.25881905 · 0.32556815 · (1 − 0.99619470)
              = 0.99756405 − 0.08426324 · 0.00380530 = 0.99724340
        β     = 0.07426795 rad = 4.25524°
        RF    = 2/β · tan(β/2) = 26.92951 · 0.03715105 = 1.00045990
        ΔN    = ΔMD/2 · RF · (sin I1 cos A1 + sin I2 cos A2)
              = 50 · 1.00045990 · (0.24321035 + 0.29506495) = 26.9261 m
        ΔE    = 50 · 1.00045990 · (sin I1 sin A1 + sin I2 sin A2)
              = 50 · 1.00045990 · (0.08852133 + 0.13759105) = 11.3108 m
        ΔTVD  = 50 · 1.00045990 · (cos I1 + cos I2)
              = 50 · 1.00045990 · (0.96592583 + 0.94551858) = 95.6162 m
    """
    survey = _survey_deg([3500.0, 3600.0], [15.0, 19.0], [20.0, 25.0])
    delta = survey.position_ned_m(3600.0) - survey.position_ned_m(3500.0)
    np.testing.assert_allclose(delta, [26.9261, 11.3108, 95.6162], atol=1e-4)
    dogleg = survey.dogleg_severity_rad_per_m(3550.0) * 100.0
    assert math.degrees(dogleg) == pytest.approx(4.25524, abs=1e-5)


def test_first_station_is_reached_straight_from_the_wellhead() -> None:
    survey = _survey_deg([100.0, 200.0], [10.0, 10.0], [30.0, 30.0])
    tangent = survey.tangent(100.0)
    np.testing.assert_allclose(survey.position_ned_m(100.0), 100.0 * tangent, atol=1e-12)
    np.testing.assert_allclose(survey.position_ned_m(0.0), [0.0, 0.0, 0.0], atol=1e-12)


@pytest.mark.parametrize("fraction", [0.0, 0.1, 0.37, 0.5, 0.9, 1.0])
def test_interpolated_points_lie_on_the_circular_arc(fraction: float) -> None:
    # A 3-D arc with a large dogleg, so that a chord or linear interpolation would be far off.
    md1, md2 = 1000.0, 1090.0
    survey = _survey_deg([md1, md2], [20.0, 75.0], [10.0, 80.0])
    t1, t2 = survey.tangent(md1), survey.tangent(md2)
    beta = math.acos(float(np.dot(t1, t2)))
    radius = (md2 - md1) / beta
    # Centre of the arc: from station 1 along the in-plane normal to t1, at distance R.
    normal = t2 - np.dot(t1, t2) * t1
    normal /= np.linalg.norm(normal)
    centre = survey.position_ned_m(md1) + radius * normal

    md = md1 + fraction * (md2 - md1)
    point = survey.position_ned_m(md)
    # Constant curvature: every point is at distance R from the centre, in the arc's plane,
    # and the tangent there is perpendicular to the radius.
    assert np.linalg.norm(point - centre) == pytest.approx(radius, rel=1e-12)
    binormal = np.cross(t1, normal)
    assert np.dot(point - centre, binormal) == pytest.approx(0.0, abs=1e-9)
    assert np.dot(survey.tangent(md), point - centre) == pytest.approx(0.0, abs=1e-9)
    # Chord from station 1 subtends the angle fraction·β: |chord| = 2R sin(fraction·β/2).
    chord = np.linalg.norm(point - survey.position_ned_m(md1))
    assert chord == pytest.approx(2.0 * radius * math.sin(0.5 * fraction * beta), abs=1e-9)


def test_arc_length_between_stations_equals_measured_depth() -> None:
    survey = _survey_deg([0.0, 500.0, 620.0, 800.0], [0.0, 0.0, 40.0, 41.0], [0.0, 0.0, 60.0, 95.0])
    md = np.linspace(0.0, 800.0, 80001)
    points = survey.position_ned_m(md)
    length = np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1))
    # A polyline inscribed in arcs is shorter by O(h²); with h = 0.01 m that is < 1e-6 m.
    assert length == pytest.approx(800.0, abs=1e-5)


def test_tangent_is_the_derivative_of_position() -> None:
    survey = _default_well()
    md = np.array([600.0, 1201.0, 1333.3, 1600.0, 1874.0, 2000.0])
    step = 1e-3
    derivative = (survey.position_ned_m(md + step) - survey.position_ned_m(md - step)) / (2 * step)
    np.testing.assert_allclose(derivative, survey.tangent(md), atol=1e-8)


def test_pure_build_arc_is_a_circle() -> None:
    # Vertical at MD 0 to horizontal at MD L in one station pair: a quarter circle of
    # radius R = L / (π/2) in the north-down plane. Closed form at arc angle θ = MD / R:
    # TVD = R sin θ, northing (departure) = R (1 − cos θ), easting 0.
    length = 300.0
    radius = length / (0.5 * math.pi)
    survey = _survey_deg([0.0, length], [0.0, 90.0], [0.0, 0.0])
    md = np.linspace(0.0, length, 31)
    theta = md / radius
    expected = np.stack(
        (radius * (1.0 - np.cos(theta)), np.zeros_like(theta), radius * np.sin(theta)), axis=-1
    )
    np.testing.assert_allclose(survey.position_ned_m(md), expected, atol=1e-9)
    inclination, _ = survey.inclination_azimuth_rad(md)
    np.testing.assert_allclose(inclination, theta, atol=1e-12)
    np.testing.assert_allclose(survey.dogleg_severity_rad_per_m(md), 1.0 / radius, rtol=1e-12)


def test_build_without_turn_follows_the_circle_across_many_stations() -> None:
    # KOP 300 m, 3°/30 m to 60° at azimuth 45°: R = 30 / (3° in rad) = 572.958 m.
    survey = build_and_turn_survey(300.0, 3.0, 60.0, 45.0, 45.0, 1000.0)
    radius = 30.0 / math.radians(3.0)
    end_of_build = 300.0 + 600.0
    md = np.array([300.0, 317.0, 450.0, 777.7, end_of_build])
    theta = (md - 300.0) / radius
    departure = radius * (1.0 - np.cos(theta))
    points = survey.position_ned_m(md)
    np.testing.assert_allclose(points[:, 2], 300.0 + radius * np.sin(theta), atol=1e-9)
    np.testing.assert_allclose(np.hypot(points[:, 0], points[:, 1]), departure, atol=1e-9)
    np.testing.assert_allclose(points[:, 0], points[:, 1], atol=1e-9)  # azimuth 45°


def test_straight_extensions_beyond_the_survey() -> None:
    survey = _survey_deg([10.0, 100.0], [0.0, 30.0], [0.0, 90.0])
    below = survey.position_ned_m(150.0)
    expected = survey.position_ned_m(100.0) + 50.0 * survey.tangent(100.0)
    np.testing.assert_allclose(below, expected, atol=1e-12)
    np.testing.assert_allclose(survey.tangent(150.0), survey.tangent(100.0), atol=1e-15)
    np.testing.assert_allclose(survey.position_ned_m(-5.0), [0.0, 0.0, -5.0], atol=1e-12)
    assert survey.dogleg_severity_rad_per_m(150.0) == 0.0
    assert survey.dogleg_severity_rad_per_m(5.0) == 0.0


def test_query_shapes() -> None:
    survey = _default_well()
    assert survey.position_ned_m(100.0).shape == (3,)
    assert survey.position_ned_m(np.zeros((2, 5))).shape == (2, 5, 3)
    assert survey.frames(np.zeros(4)).shape == (4, 3, 3)
    assert survey.frames(1500.0).shape == (3, 3)
    inclination, azimuth = survey.inclination_azimuth_rad(np.zeros(3))
    assert inclination.shape == azimuth.shape == (3,)


# ------------------------------------------------------------------------------- frames


def test_frames_are_orthonormal_and_right_handed() -> None:
    survey = _default_well()
    frames = survey.frames(np.linspace(0.0, 2300.0, 2301))
    identity = np.broadcast_to(np.eye(3), frames.shape)
    np.testing.assert_allclose(np.swapaxes(frames, 1, 2) @ frames, identity, atol=1e-13)
    np.testing.assert_allclose(np.linalg.det(frames), 1.0, atol=1e-13)


def test_frame_columns_are_tangent_high_side_and_their_cross_product() -> None:
    survey = _default_well()
    md = np.array([100.0, 1500.0, 2000.0])
    frames = survey.frames(md)
    np.testing.assert_allclose(frames[:, :, 0], survey.tangent(md), atol=1e-13)
    inclination, azimuth = survey.inclination_azimuth_rad(md)
    high_side = np.stack(
        (
            np.cos(inclination) * np.cos(azimuth),
            np.cos(inclination) * np.sin(azimuth),
            -np.sin(inclination),
        ),
        axis=-1,
    )
    np.testing.assert_allclose(frames[:, :, 1], high_side, atol=1e-13)
    np.testing.assert_allclose(
        frames[:, :, 2], np.cross(frames[:, :, 0], frames[:, :, 1]), atol=1e-13
    )


def test_frames_are_continuous_through_the_kick_off() -> None:
    survey = _default_well()
    md = np.arange(0.0, 2175.0, 0.1)
    frames = survey.frames(md)
    jumps = np.linalg.norm(np.diff(frames, axis=0), axis=(1, 2))
    # Largest legitimate change over 0.1 m: 4°/30 m of build (plus the turn) ≈ 2.5e-4 rad
    # per column; a high-side flip at the kick-off would be O(1).
    assert jumps.max() < 1e-3
    # In the vertical part the high side is already the azimuth of the first build station.
    first_build_azimuth = survey.azimuth_rad[np.flatnonzero(survey.inclination_rad > 0)[0]]
    high_side = frames[0, :, 1]
    np.testing.assert_allclose(
        high_side, [math.cos(first_build_azimuth), math.sin(first_build_azimuth), 0.0], atol=1e-12
    )


def test_high_side_points_up_in_deviated_hole_and_gravity_pulls_to_the_low_side() -> None:
    survey = _default_well()
    md = np.linspace(1201.0, 2175.0, 200)
    frames = survey.frames(md)
    assert np.all(frames[:, 2, 1] < 0.0)  # down component of the high side
    gravity = np.swapaxes(frames, 1, 2) @ np.array([0.0, 0.0, 9.81])
    inclination, _ = survey.inclination_azimuth_rad(md)
    np.testing.assert_allclose(gravity[:, 0], 9.81 * np.cos(inclination), atol=1e-12)
    np.testing.assert_allclose(gravity[:, 1], -9.81 * np.sin(inclination), atol=1e-12)
    np.testing.assert_allclose(gravity[:, 2], 0.0, atol=1e-12)


def test_vertical_well_high_side_is_north() -> None:
    survey = _survey_deg([0.0, 1000.0], [0.0, 0.0], [123.0, 45.0])
    frame = survey.frames(500.0)
    np.testing.assert_allclose(frame, np.eye(3)[:, [2, 0, 1]], atol=1e-15)


def test_vertical_stretch_below_the_last_deviating_station_uses_its_azimuth() -> None:
    # Drop back to vertical: below the last deviating station no station deviates any more.
    survey = _survey_deg([0.0, 100.0, 200.0, 300.0], [0.0, 5.0, 0.0, 0.0], [0.0, 70.0, 0.0, 0.0])
    _, azimuth = survey.inclination_azimuth_rad(np.array([50.0, 250.0]))
    np.testing.assert_allclose(azimuth, math.radians(70.0), atol=1e-12)


# --------------------------------------------------------------------------- default well


def test_default_well_geometry() -> None:
    survey = _default_well()
    assert survey.total_depth_m == 2175.0
    for md in (1200.0, 1875.0, 2175.0):
        assert np.any(survey.md_m == md)  # exact KOP, end-of-build and TD stations
    assert np.all(np.diff(survey.md_m) <= 30.0 + 1e-9)
    inclination, azimuth = survey.inclination_azimuth_rad(np.array([1000.0, 1875.0, 2175.0]))
    assert inclination[0] == 0.0
    assert math.degrees(inclination[1]) == pytest.approx(90.0, abs=1e-9)
    assert math.degrees(inclination[2]) == pytest.approx(90.0, abs=1e-9)
    assert math.degrees(azimuth[1]) == pytest.approx(20.0, abs=1e-9)
    assert math.degrees(azimuth[2]) == pytest.approx(20.0, abs=1e-9)
    # Build + turn: the dogleg severity is at least the 4°/30 m build everywhere in the build.
    dls_deg_30m = np.degrees(survey.dogleg_severity_rad_per_m(np.array([1300.0, 1800.0]))) * 30
    assert np.all(dls_deg_30m >= 4.0 - 1e-9)
    assert np.all(dls_deg_30m < 4.2)
    assert survey.dogleg_severity_rad_per_m(1000.0) == 0.0
    assert survey.dogleg_severity_rad_per_m(2000.0) == 0.0


# ------------------------------------------------------------------------------ validation


@pytest.mark.parametrize(
    ("md", "inc", "azi", "key"),
    [
        ([0.0, 100.0, 100.0], [0.0, 1.0, 2.0], [0.0, 0.0, 0.0], "stations[2].md_m"),
        ([0.0, 100.0, 90.0], [0.0, 1.0, 2.0], [0.0, 0.0, 0.0], "stations[2].md_m"),
        ([0.0, 100.0], [0.0, 190.0], [0.0, 0.0], "stations[1].inclination_deg"),
        ([-1.0, 100.0], [0.0, 10.0], [0.0, 0.0], "stations[0].md_m"),
        ([0.0, 100.0], [0.0, float("nan")], [0.0, 0.0], "stations[1].inclination_deg"),
        ([0.0, 100.0], [0.0, 180.0], [0.0, 0.0], "stations[1].inclination_deg"),
        ([0.0], [0.0], [0.0], "stations"),
    ],
)
def test_invalid_stations_are_refused_with_the_key(
    md: list[float], inc: list[float], azi: list[float], key: str
) -> None:
    with pytest.raises(SurveyError) as info:
        _survey_deg(md, inc, azi)
    assert info.value.key == key
    assert isinstance(info.value, CaseError)


def test_azimuth_is_normalised() -> None:
    survey = _survey_deg([0.0, 100.0, 200.0], [0.0, 10.0, 10.0], [-30.0, -30.0, 370.0])
    np.testing.assert_allclose(np.degrees(survey.azimuth_rad), [330.0, 330.0, 10.0])
    assert not survey.md_m.flags.writeable


def test_survey_from_stations_names_the_offending_station() -> None:
    stations = [
        {"md_m": 0.0, "inclination_deg": 0.0, "azimuth_deg": 0.0},
        {"md_m": 100.0, "inclination_deg": 5.0, "azimuth_deg": 0.0},
        {"md_m": 200.0, "inclination_deg": 10.0, "azimuth_deg": 0.0},
        {"md_m": 150.0, "inclination_deg": 15.0, "azimuth_deg": 0.0},
    ]
    with pytest.raises(SurveyError, match=r"well\.survey\.stations\[3\]\.md_m"):
        survey_from_stations(stations, "case.yaml", "well.survey.stations")
    stations[3] = {"md_m": 300.0, "inclination_deg": True, "azimuth_deg": 0.0}
    with pytest.raises(SurveyError) as info:
        survey_from_stations(stations, "case.yaml", "well.survey.stations")
    assert info.value.key == "well.survey.stations[3].inclination_deg"
    stations[3] = {"md_m": 300.0, "inc": 15.0, "azimuth_deg": 0.0}
    with pytest.raises(SurveyError, match="unknown key"):
        survey_from_stations(stations, "case.yaml", "well.survey.stations")


def test_build_and_turn_parameters_are_checked() -> None:
    with pytest.raises(SurveyError) as info:
        build_and_turn_survey(1200.0, 0.0, 90.0, 0.0, 20.0, 2175.0, key="well.survey")
    assert info.value.key == "well.survey.build_rate_deg_per_30m"
    with pytest.raises(SurveyError) as info:
        build_and_turn_survey(1200.0, 4.0, 90.0, 0.0, 20.0, 1000.0, key="well.survey")
    assert info.value.key == "well.survey.td_md_m"


def test_build_and_turn_ending_in_the_build() -> None:
    survey = build_and_turn_survey(100.0, 3.0, 90.0, 0.0, 0.0, 400.0)
    inclination, _ = survey.inclination_azimuth_rad(400.0)
    assert math.degrees(float(inclination)) == pytest.approx(30.0, abs=1e-9)


# ------------------------------------------------------------------------------------ CSV


def test_csv_round_trip(tmp_path: Path) -> None:
    survey = _default_well()
    path = tmp_path / "survey.csv"
    save_survey_csv(survey, path)
    loaded = load_survey_csv(path)
    np.testing.assert_array_equal(loaded.md_m, survey.md_m)
    np.testing.assert_allclose(loaded.inclination_rad, survey.inclination_rad, rtol=1e-15)
    np.testing.assert_allclose(loaded.azimuth_rad, survey.azimuth_rad, rtol=1e-15)
    md = np.linspace(0.0, 2175.0, 101)
    np.testing.assert_allclose(loaded.position_ned_m(md), survey.position_ned_m(md), atol=1e-9)
    assert loaded.source == str(path)


def test_csv_aliases_comments_and_column_order(tmp_path: Path) -> None:
    path = tmp_path / "survey.csv"
    path.write_text(
        "# a comment line\n\n AZI , md , Inc\n0, 0, 0\n# station at KOP\n0, 100, 0\n"
        "45, 130, 3  # trailing comment\n",
        encoding="utf-8",
    )
    survey = load_survey_csv(path)
    np.testing.assert_allclose(survey.md_m, [0.0, 100.0, 130.0])
    np.testing.assert_allclose(np.degrees(survey.inclination_rad), [0.0, 0.0, 3.0])
    np.testing.assert_allclose(np.degrees(survey.azimuth_rad[2]), 45.0)


def test_example_csv_in_docs_loads() -> None:
    path = Path(__file__).resolve().parents[1] / "docs" / "examples" / "survey_example.csv"
    survey = load_survey_csv(path)
    assert survey.total_depth_m == 1000.0


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("md_m,inclination_deg,azimuth_deg\n0,0,0\n100,abc,0\n", "row 3: inclination_deg"),
        ("md_m,inclination_deg,azimuth_deg\n0,0,0\n# c\n100,0,0\n90,1,0\n", "row 5: md_m"),
        ("md_m,inclination_deg,azimuth_deg\n0,0,0\n100,190,0\n", "row 3: inclination_deg"),
        ("md_m,inclination_deg,azimuth_deg\n0,0,0\n100,0\n", "row 3"),
        ("md_m,inclination_deg,azimuth_deg\n0,0,0\n100,inf,0\n", "row 3: inclination_deg"),
        ("0,0,0\n100,0,0\n", "header"),
        ("md_m,inclination_deg\n0,0\n100,0\n", "header"),
        ("# only a comment\n", "<file>"),
    ],
)
def test_csv_errors_name_the_row(tmp_path: Path, text: str, key: str) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SurveyError) as info:
        load_survey_csv(path)
    assert info.value.key == key
    assert info.value.source == str(path)
    assert str(info.value).startswith(f"{path}: {key}: ")


def test_missing_csv_is_a_survey_error(tmp_path: Path) -> None:
    with pytest.raises(SurveyError) as info:
        load_survey_csv(tmp_path / "nope.csv")
    assert info.value.key == "<file>"
