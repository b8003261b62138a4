# The paper's reference system (Jang et al. 2025, Table 1 and Section 4.1): a 10 km, 0.5 mm
# tether between a 10,000 kg main satellite and a 50 kg sub-satellite, circular equatorial
# orbit at 450 km, tether along the local vertical, no capture.
description: "Reference system, paper Table 1 / Section 4.1"
model: ancf
tether:
  length_m: 10000.0
  diameter_m: 0.0005
  density_kg_m3: 1450.0
  youngs_modulus_pa: 131.0e+9
  damping_s: 0.01
main:
  mass_kg: 10000.0
sub:
  mass_kg: 50.0
orbit:
  altitude_m: 450000.0
  inclination_rad: 0.0
# The Lorentz force of the OML current, coupled into the motion (paper Section 2; MODEL.md's
# plasma and emitter choices, every key's default in core/scenario.py).  The mechanics alone:
# --set electro.enabled=false.
electro:
  enabled: true
