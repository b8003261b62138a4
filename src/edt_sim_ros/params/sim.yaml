# Parameters of the edt_sim_ros `sim` node, each with its default (SI units; wall-clock times
# say so).  `ros2 param describe /edt_sim NAME` shows the same descriptions, units and bounds.
#
#   ros2 run edt_sim_ros sim --ros-args --params-file $(ros2 pkg prefix edt_sim_ros)/share/edt_sim_ros/params/sim.yaml
#
# Copy it, edit what you need and pass your copy; a later --params-file or -p NAME:=VALUE wins.
# The key `/**/edt_sim` applies to the sim node under any namespace (-r __ns:=/run7).
/**/edt_sim:
  ros__parameters:
    scenario: reference        # scenario file path or shipped name (case1, case2, case3, reference)
    # overrides: ["tether.elements=4"]  # scenario overrides, each key=value; default none
    #   (left out: rcl's parameter YAML cannot spell an empty list)
    control_period_s: 1.0      # simulated time between two published states, s (> 0)
    lockstep: true             # wait for the command answering each state (false: free-run)
    command_timeout_s: 5.0     # lockstep: wall-clock wait for a command before a miss, s (> 0)
    connect_timeout_s: 60.0    # lockstep: wall-clock wait for a controller, s (> 0)
    real_time_factor: 0.0      # free-run: sim seconds per wall second, 0 = flat out (>= 0)
    until_altitude_m: 0.0      # stop after the first orbit whose mean perigee is below this, m; 0 = off (>= 0)
    duration_s: 0.0            # simulated time to run, s; 0 = `orbits` orbital periods (>= 0)
    orbits: 1.0                # run length in orbital periods when duration_s is 0 (> 0)
    bag: ""                    # MCAP file the node records its own run to; "" = none
    foxglove: ""               # serve the run live to the Foxglove app at [HOST:]PORT (loopback); "" = none
    marker_period_s: 10.0      # sim time between two /edt/tether/marker, s; 0 = no marker (>= 0)
    record_period_s: 0.0       # sim time between two states the bag keeps, s; 0 = every state (>= 0)
    summary_path: ""           # where to write the run's JSON summary; "" = none
    progress: false            # print progress (sim time, real-time factor) to stderr
