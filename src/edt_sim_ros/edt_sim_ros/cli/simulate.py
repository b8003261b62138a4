"""Run the core in-process (no ROS) and print a summary.

  ./edt simulate SCENARIO [--set key=value ...] [--model ancf|dumbbell]
                 [--duration-s S | --orbits K] [--switch on|off] [--trace FILE.csv]
                 [--sample-s S] [--json] [--until-altitude-m M] [--orbit-trace FILE.csv]

SCENARIO is a file path or the name of a shipped scenario (reference, case1, case2, case3).
Without --duration-s or --orbits it runs one orbit.  --switch sets electro.switch (the
tether's circuit closed or open; it matters with electro.enabled=true).  On a terminal, stderr
shows the progress (simulated time, real-time factor); piped, nothing.  --until-altitude-m
stops at the end of the first orbit whose mean perigee altitude is below M (the duration is
then the horizon; the summary's ``stop_reason`` and ``deorbit_time_s`` say how it ended);
--orbit-trace writes one row per orbit (:mod:`edt_sim_ros.core.orbit_record`).

  ./edt simulate SCENARIO --controller SPEC [--controller-param NAME=VALUE ...]
                 [--control-period-s S] [--bag PATH] [--foxglove [HOST:]PORT] [...]

With --controller the law SPEC switches the current every control period, in this process and
in lockstep, exactly as ``./edt run`` does through the ROS graph
(:func:`edt_sim_ros.closed_loop.run_in_process`); the summary has the keys of ``./edt run``, and
--bag records the sim node's topics and metadata; --foxglove serves the same messages live to
the Foxglove app.  SPEC is a registered law's name (``./edt
controllers`` lists them with their parameters) or path/to/file.py:ClassName; each
--controller-param sets one keyword argument of the law's ``__init__`` (a YAML value).
"""

import contextlib
import csv
import dataclasses
import json
import sys
import time
from pathlib import Path

from edt_sim_ros.cli.options import (add_scenario_options, add_setting, positive_float,
                                     scenario_overrides)
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.orbit_record import ORBIT_FIELDS
from edt_sim_ros.core.run import TRACE_COLUMNS, run as run_simulation
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.foxglove_endpoint import add_foxglove_option, foxglove_endpoint
from edt_sim_ros.progress import StatusLine, sim_time_text
from edt_sim_ros.scenarios import load, resolve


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
    add_setting(parser, "until_altitude_m")  # with or without --controller
    parser.add_argument("--orbit-trace", metavar="FILE.csv",
                        help="write one row per orbit (mean elements, current, libration, work) "
                             "to this CSV file")
    loop = parser.add_argument_group("closed loop (in-process, no ROS graph)")
    loop.add_argument("--controller", metavar="SPEC",
                      help="run this law every control period: a name (./edt controllers lists "
                           "them) or path/to/file.py:ClassName")
    loop.add_argument("--controller-param", dest="controller_params", action="append",
                      default=[], metavar="NAME=VALUE",
                      help="with --controller: a parameter of the law, e.g. dwell_s=20")
    add_setting(loop, "control_period_s", given_only=True)  # only with --controller
    add_setting(loop, "record_period_s", given_only=True)  # only with --bag or --foxglove
    loop.add_argument("--bag", metavar="PATH",
                      help="with --controller: record the run to this MCAP file")
    add_foxglove_option(loop)  # with --controller: the loop's states, live


def run(args):
    if args.controller:
        return run_closed_loop(args)
    for option, value in (("--control-period-s", args.control_period_s), ("--bag", args.bag),
                          ("--record-period-s", args.record_period_s),
                          ("--controller-param", args.controller_params or None),
                          ("--foxglove", args.foxglove)):
        if value is not None:
            raise InputError(f"{option} needs --controller NAME (the law that switches the "
                             "current)")
    overrides = scenario_overrides(args)
    if args.switch:
        overrides.append(f"electro.switch={'true' if args.switch == 'on' else 'false'}")
    scenario = load(args.scenario, overrides)
    sim = Simulation(scenario)
    duration = args.duration_s if args.duration_s else (args.orbits or 1.0) * sim.orbital_period_s
    progress = StatusLine()
    start_wall = time.monotonic()

    def show_progress(row):
        progress.show(sim_time_text(row[0], duration, time.monotonic() - start_wall))

    try:
        with contextlib.ExitStack() as files:
            on_sample = show_progress if progress.enabled else None  # no text per sample unseen
            if args.trace:
                write_row = csv_writer(files, args.trace, TRACE_COLUMNS)

                def on_sample(row):
                    write_row(row)
                    show_progress(row)

            on_orbit = csv_writer(files, args.orbit_trace, ORBIT_FIELDS) if args.orbit_trace else None
            summary = run_simulation(sim, duration, args.sample_s, on_sample,
                                     args.until_altitude_m, on_orbit)
    finally:
        progress.close()
    print_summary(dataclasses.asdict(summary), args.json)
    return 0


def csv_writer(files, path, columns):
    """Open ``path`` in the ExitStack ``files``, write the ``columns`` header; a function that
    writes one row of numbers (exact: 17 significant digits)."""
    writer = csv.writer(files.enter_context(open(path, "w", newline="")))
    writer.writerow(columns)
    return lambda row: writer.writerow(f"{v:.17g}" for v in row)


def run_closed_loop(args):
    """``--controller``: the law in lockstep in this process (the sample options do not apply)."""
    from edt_sim_ros.closed_loop import run_in_process  # the laws: only when needed
    from edt_sim_ros.loop.in_process import law_from_spec

    for option, value in (("--switch", args.switch), ("--trace", args.trace),
                          ("--orbit-trace", args.orbit_trace)):
        if value:
            raise InputError(f"{option} does not apply with --controller (the law sets the "
                             "switch; record the run with --bag)")
    endpoint = foxglove_endpoint(args.foxglove)  # a bad one: exit 2 before anything runs
    overrides = scenario_overrides(args)
    scenario = load(args.scenario, overrides)
    law = law_from_spec(args.controller, args.controller_params)
    if args.bag:
        Path(args.bag).resolve().parent.mkdir(parents=True, exist_ok=True)
    period = {} if args.control_period_s is None else {"control_period_s": args.control_period_s}
    summary = run_in_process(scenario, law, args.duration_s, bag=args.bag, **period,
                             orbits=args.orbits or 1.0, source=resolve(args.scenario),
                             progress=sys.stderr.isatty(), foxglove=endpoint,
                             until_altitude_m=args.until_altitude_m,
                             record_period_s=args.record_period_s or 0.0)
    summary["controller"] = args.controller  # the spec as given, not the law's class name
    print_summary(summary, args.json)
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
