# Paper Section 4.3, Table 2, Case 2: the reference system with a 1 mm tether captures
# 100.0 kg of debris travelling at 7800.0 m/s (inertial) parallel to the system, at the sub-satellite.
description: "Debris capture Case 2, paper Table 2 (d = 1 mm)"
model: ancf
tether:
  length_m: 10000.0
  diameter_m: 0.001
main:
  mass_kg: 10000.0
sub:
  mass_kg: 50.0
orbit:
  altitude_m: 450000.0
capture:
  enabled: true
  node: sub
  time_s: 0.0
  mass_kg: 100.0
  speed_mps: 7800.0
  speed_frame: inertial
# The Lorentz force of the OML current, coupled into the motion (paper Section 2; MODEL.md's
# plasma and emitter choices, every key's default in core/scenario.py).  The mechanics alone:
# --set electro.enabled=false.
electro:
  enabled: true
