# Issue 18's deorbit setting: paper Case 1 (d = 1 mm, L = 10 km, 50 kg captured at the
# sub-satellite at 7800 m/s) in a real environment: an epoch in 2027 (IGRF-14, valid to 2030),
# the IRI-2020 ionosphere and NRLMSIS 2.1 drag at F10.7 = 150, J2, and the ISS inclination.
# The first load computes the IRI and MSIS grids of the epoch's day (about 10-20 s each) and
# caches them (~/.cache/edt_sim_ros, or $EDT_CACHE_DIR).
description: "Case 1 deorbit, 2027, IGRF-14 + IRI + MSIS + J2, i = 51.6 deg"
model: ancf
tether:
  length_m: 10000.0
  diameter_m: 0.001
main:
  mass_kg: 10000.0
  drag_area_m2: 20.0  # a 10 t satellite's frontal area (choice)
  drag_coefficient: 2.2
sub:
  mass_kg: 50.0
  drag_area_m2: 0.5  # a 50 kg microsatellite (choice)
  drag_coefficient: 2.2
orbit:
  altitude_m: 450000.0
  inclination_rad: 0.9005898940290741  # 51.6 deg
capture:
  enabled: true
  node: sub
  time_s: 0.0
  mass_kg: 50.0
  speed_mps: 7800.0
  speed_frame: inertial
integrator:
  # The dumbbell steps at the paper's 1 s. 10 s (this file's setting until 2026-12-18) is not
  # converged once the always-on tether tumbles: RK4 at 10 s damps the spin (0.036 rad/s in
  # every member of a 10 s ensemble, 0.195 rad/s at 1 s), and the deorbit came down in
  # 120.0 days at 10 s against 101.4 days at 1 s (reproduction/DEORBIT.md, its ensemble).
  # The ANCF's error-controlled generalized-alpha (integrator.step_control: adaptive, not the
  # default) at 1 mm, not the default 1 cm: at 1 cm the tumbling tether settled upside down
  # where RK4's kept tumbling; at 1 mm its mean a is within 2 m of RK4's at orbit 7 and 59 m
  # at orbit 26 of a 6.1 km decay (bench/deorbit.py). RK4 ignores it. Even at 1 mm whether a
  # tumbling tether keeps tumbling or settles upside down is not robust to perturbations far
  # below the environment's uncertainty (docs/benchmarks.md, "Deorbit").
  step_tolerance_m: 0.001
electro:
  enabled: true
  epoch: "2027-03-01T00:00:00Z"
field:
  model: igrf14
gravity:
  j2: true
environment:
  plasma: iri
  f107_sfu: 150.0
  f107a_sfu: 150.0
  ap: 15.0
  atmosphere: msis
