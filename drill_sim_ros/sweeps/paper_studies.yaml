# The paper's parameter studies (§5) as one sweep of explicit points.
#
#   drill-sim studies (figures into docs/studies) or drill-sim sweep --paper-studies [--out sweeps/paper_studies] [--workers N] [--scheduler tcp://H:P]
#
# Base: the embedded default case (paper Table 1 string, 4 deg/30 m build-and-turn well, PDC bit
# with eps = sigma = 60 MPa). Each study varies one factor around the reference point 60 rpm /
# 40 kN / rock x1 / 4 deg/30 m, which is listed once (point "ref_rpm60_wob40") and belongs to
# every study; the report's line plots pick the studies out by themselves (keys that change
# together, eps and sigma, count as one factor).
name: paper_studies
description: >-
  Paper studies: RPM 30/60/90/120 at WOB 40 kN; WOB 10/20/40/60 kN at 60 rpm; rock strength
  (eps and sigma) x0.5, x1, x2 at 60 rpm / 40 kN; build rate 3, 4, 6 deg/30 m at 60 rpm / 40 kN.
  130 s simulated per point, statistics over the last 120 s (each point's summary says whether
  that window is stationary). Two time-step checks: the reference point and 120 rpm / 40 kN
  again at dt/2.
base_case: default
run:
  duration_s: 130.0
  settle_s: 10.0
  telemetry_rate_hz: 200.0
  record_bags: true
  compression: false
points:
  # reference point (RPM study 60 rpm, WOB study 40 kN, rock x1, build 4 deg/30 m)
  - name: ref_rpm60_wob40
    overrides: {operation.rpm: 60.0, operation.wob_n: 40000.0}
  # RPM study at WOB 40 kN
  - name: rpm30_wob40
    overrides: {operation.rpm: 30.0, operation.wob_n: 40000.0}
  - name: rpm90_wob40
    overrides: {operation.rpm: 90.0, operation.wob_n: 40000.0}
  - name: rpm120_wob40
    overrides: {operation.rpm: 120.0, operation.wob_n: 40000.0}
  # WOB study at 60 rpm
  - name: wob10_rpm60
    overrides: {operation.rpm: 60.0, operation.wob_n: 10000.0}
  - name: wob20_rpm60
    overrides: {operation.rpm: 60.0, operation.wob_n: 20000.0}
  - name: wob60_rpm60
    overrides: {operation.rpm: 60.0, operation.wob_n: 60000.0}
  # rock strength: eps and sigma together, x0.5 and x2 of 60 MPa (x1 is the reference)
  - name: rock_x0.5
    overrides:
      operation.rpm: 60.0
      operation.wob_n: 40000.0
      bit.intrinsic_specific_energy_pa: 30.0e+6
      bit.contact_strength_pa: 30.0e+6
  - name: rock_x2
    overrides:
      operation.rpm: 60.0
      operation.wob_n: 40000.0
      bit.intrinsic_specific_energy_pa: 120.0e+6
      bit.contact_strength_pa: 120.0e+6
  # local build rate of the curve (4 deg/30 m is the reference)
  - name: build3
    overrides: {operation.rpm: 60.0, operation.wob_n: 40000.0, well.survey.build_rate_deg_per_30m: 3.0}
  - name: build6
    overrides: {operation.rpm: 60.0, operation.wob_n: 40000.0, well.survey.build_rate_deg_per_30m: 6.0}
  # time-step checks: two points again at half the case's dt (250 us in field); results.md
  # tabulates them against their twins (not part of any study)
  - name: ref_rpm60_wob40_dt_half
    overrides: {operation.rpm: 60.0, operation.wob_n: 40000.0, solver.dt_s: {times: 0.5}}
  - name: rpm120_wob40_dt_half
    overrides: {operation.rpm: 120.0, operation.wob_n: 40000.0, solver.dt_s: {times: 0.5}}
