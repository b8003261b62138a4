# Sets every key of the schema (tests/test_scenario.py checks that none is missing).
description: "every option set"
model: ancf
earth:
  gravitational_constant_m3_kg_s2: 6.674e-11
  mass_kg: 5.972e+24
  equatorial_radius_m: 6378137.0
  rotation_rate_rad_s: 7.2921159e-5
tether:
  length_m: 5000.0
  diameter_m: 0.001
  density_kg_m3: 2700.0
  youngs_modulus_pa: 70.0e+9
  damping_s: 0.02
  elements: 8
  slack: false
  gauss_points: 3
  cross_section: tape
  width_m: 0.01
  thickness_m: 4.0e-5
  drag_coefficient: 2.4
main:
  mass_kg: 2000.0
  drag_area_m2: 4.0
  drag_coefficient: 2.3
sub:
  mass_kg: 20.0
  drag_area_m2: 0.3
  drag_coefficient: 2.1
orbit:
  altitude_m: 600000.0
  inclination_rad: 0.9
  eccentricity: 0.01
  raan_rad: 0.4
  argument_of_perigee_rad: 1.2
  true_anomaly_rad: 0.3
  tle_line1: "1 25544U 98067A   19343.69339541  .00001764  00000-0  38792-4 0  9991"
  tle_line2: "2 25544  51.6439 211.2001 0007417  17.6667  85.6398 15.50103472202482"
initial:
  in_plane_offset_rad: 0.1
  out_of_plane_offset_rad: -0.05
  prestretch: false
integrator:
  method: generalized_alpha
  step_s: 0.05
  stability_fraction: 0.7
  dumbbell_step_s: 0.5
  generalized_alpha_step_s: 2.0
  generalized_alpha_lorentz_force_at: step_start
  spectral_radius: 0.3
  newton_tolerance_m: 1.0e-7
  step_control: adaptive
  step_tolerance_m: 0.005
  min_step_s: 0.002
  max_newton_iterations: 15
  max_strain: 0.08
  constraint_rate_rad_s: 0.02
  allow_unstable_step: true
capture:
  enabled: true
  node: main
  time_s: 5.0
  mass_kg: 10.0
  speed_mps: 1.0
  speed_frame: relative
electro:
  enabled: true
  epoch: "2023-06-15T12:00:00+02:00"
  conductivity_s_m: 3.0e+7
  electron_density_m3: 2.0e+11
  ion_mass_kg: 2.7e-26
  cathode_drop_v: 10.0
  emitter_impedance_ohm: 50.0
  update_period_s: 0.5
  switch: false
  oml_steps: 60
  field_model: midpoints
  dumbbell_load: uniform
field:
  model: igrf14
gravity:
  j2: true
  j2_coefficient: 1.0826e-3
environment:
  plasma: iri
  f107_sfu: 120.0
  f107a_sfu: 110.0
  ap: 12.0
  atmosphere: msis
  exponential_density_kg_m3: 2.0e-12
  exponential_altitude_m: 400000.0
  exponential_scale_height_m: 58000.0
  update_period_s: 0.5
