# The control laws side by side on Case 1 captured at the main satellite (issue 8), in the
# dumbbell model: libration per orbit, settle time, switch-on fraction, altitude lost.
# ./edt sweep src/edt_sim_ros/sweeps/laws.yaml --workers 2
name: laws
scenario: case1
orbits: 3
set: ["model=dumbbell", "capture.node=main"]
controllers: [passive, on_off, always_on, libration_damper]
plots: [libration_amplitude_deg_per_orbit, libration_oscillation_deg_per_orbit,
        switch_on_fraction, altitude_change_m]
