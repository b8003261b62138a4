# Paper Figure 9: the reference system over one orbit with the circuit closed, for three tether
# lengths (5, 10, 20 km).  ./edt sweep src/edt_sim_ros/sweeps/length.yaml
name: length
scenario: reference
orbits: 1
set: ["tether.elements=10"]
grid:
  tether.length_m: [5000, 10000, 20000]
controllers: [always_on]
plots: [current_mean_a, force_mean_n, libration_amplitude_max_deg]
