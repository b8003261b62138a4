"""Run the core in-process (no ROS) and print a summary.

  ./edt simulate SCENARIO [--set key=value ...] [--model ancf|dumbbell]
                 [--duration-s S | --orbits K] [--switch on|off] [--trace FILE.csv]
                 [--sample-s S] [--json]

SCENARIO is a file path or the name of a shipped scenario (reference, case1, case2, case3).
Without --duration-s or --orbits it runs one orbit.  --switch sets electro.switch (the
tether's circuit closed or open; it matters with electro.enabled=true).
"""

import csv
import dataclasses
import json

from edt_sim_ros.cli.options import add_scenario_options, positive_float, scenario_overrides
from edt_sim_ros.core.run import TRACE_COLUMNS, run as run_simulation
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load


def add_arguments(parser):
    add_scenario_options(parser)
    parser.add_argument("--switch", choices=("on", "off"),
                        help="close (on) or open (off) the tether's circuit: overrides "
                             "electro.switch")
    parser.add_argument("--trace", metavar="FILE.csv", help="write a time series to this CSV file")
    parser.add_argument("--sample-s", type=positive_float, default=1.0,
                        help="sampling period of the trace and of the extremes, s (default 1)")
    parser.add_argument("--json", action="store_true",
                        help="print the summary as one JSON object on one line")


def run(args):
    overrides = scenario_overrides(args)
    if args.switch:
        overrides.append(f"electro.switch={'true' if args.switch == 'on' else 'false'}")
    scenario = load(args.scenario, overrides)
    sim = Simulation(scenario)
    duration = args.duration_s if args.duration_s else (args.orbits or 1.0) * sim.orbital_period_s
    if args.trace:
        with open(args.trace, "w", newline="") as stream:
            writer = csv.writer(stream)
            writer.writerow(TRACE_COLUMNS)
            summary = run_simulation(sim, duration, args.sample_s,
                                     lambda row: writer.writerow(f"{v:.17g}" for v in row))
    else:
        summary = run_simulation(sim, duration, args.sample_s)
    print_summary(dataclasses.asdict(summary), args.json)
    return 0


def print_summary(summary, as_json):
    """Print a summary dict: one JSON line, or aligned ``key: value`` lines for people."""
    if as_json:
        print(json.dumps(summary))
        return
    width = max(len(key) for key in summary)
    for key, value in summary.items():
        text = f"{value:.6g}" if isinstance(value, float) else str(value)
        print(f"{key:<{width}}  {text}")
