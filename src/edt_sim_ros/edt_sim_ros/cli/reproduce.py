"""Reproduce the paper's studies and write the claims report.

  ./edt reproduce [--section 4.1|4.2|4.3|price|deorbit|all] [--workers N] [--scheduler ADDRESS]
                  [--report-dir DIR] [--run-dir DIR] [--quick] [--report-only]

Runs the sweeps of each section (edt_sim_ros.reproduce.studies) and the runs of section price
(beyond the paper, edt_sim_ros.reproduce.price) as one batch of tasks, the longest first
(edt_sim_ros.reproduce.batch), on a local Dask cluster of N workers (default 2; 0: one run after
the other in this process) or on a running cluster (--scheduler tcp://HOST:8786, see `./edt
sweep --help`); keeps the sweeps' tables and their runs' series (no bags) under --run-dir
(default runs/reproduce), the price rows in --run-dir/price/rows.jsonl, and writes
--report-dir/REPORT.md (default reproduction/) with the claims table, the figures and the
sweeps' tables.  --quick runs a few hundred seconds of a 4-element tether: a smoke test of the
pipeline whose report says so.  --report-only runs nothing and rewrites the report from the
tables and series of an earlier run.  Prints the claims, then the wall and CPU time of the runs
and of the report (also in --run-dir/run.json).

Section deorbit (issue 18, beyond the paper) is run only when named, not by "all": its deorbits
from 450 to 250 km run as Dask tasks (edt_sim_ros.reproduce.deorbit), keep their rows in
--run-dir/deorbit/rows.jsonl and write --report-dir/DEORBIT.md (REPORT.md is left alone); it
prints each run's check against the orbit-averaged model.
"""

import json
import sys
from pathlib import Path

from edt_sim_ros.cli.options import whole_number
from edt_sim_ros.reproduce import SECTIONS, reproduce
from edt_sim_ros.reproduce.studies import OWN_REPORT_SECTIONS
from edt_sim_ros.reproduce.report import DEFAULT_REPORT_DIR, DEFAULT_RUN_ROOT, RUN_FILE


def add_arguments(parser):
    parser.add_argument("--section", choices=SECTIONS + OWN_REPORT_SECTIONS + ("all",),
                        default="all",
                        help="which section (default all: the paper's and price; deorbit only "
                             "when named, to DEORBIT.md)")
    parser.add_argument("--workers", type=whole_number(0, 1024), default=2, metavar="N",
                        help="local Dask workers, one thread each (default 2; 0: serially)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="use the running Dask scheduler at ADDRESS (tcp://host:8786)")
    parser.add_argument("--report-dir", default=str(DEFAULT_REPORT_DIR), metavar="DIR",
                        help=f"where REPORT.md, figures/ and tables/ go (default "
                             f"{DEFAULT_REPORT_DIR})")
    parser.add_argument("--run-dir", default=str(DEFAULT_RUN_ROOT), metavar="DIR",
                        help=f"where the sweeps' tables and series go (default "
                             f"{DEFAULT_RUN_ROOT})")
    parser.add_argument("--quick", action="store_true",
                        help="very short runs of a coarse tether (a smoke test, not results)")
    parser.add_argument("--report-only", action="store_true",
                        help="run nothing: rewrite the report from the tables and series an "
                             "earlier run left in --run-dir")


def run(args):
    sections = SECTIONS if args.section == "all" else (args.section,)
    command = "./edt reproduce " + " ".join(sys.argv[2:]) if len(sys.argv) > 2 else \
        "./edt reproduce"
    if args.section == "deorbit":
        from edt_sim_ros.reproduce.deorbit import run_section

        path, rows, checks = run_section(args.run_dir, args.report_dir, workers=args.workers,
                                         scheduler=args.scheduler, quick=args.quick,
                                         report_only=args.report_only, command=command.strip())
        for row, check in zip(rows, checks):
            verdict = ("no complete orbits: " + str(row.get("error")) if check is None else
                       f"{100 * check.difference:+.1f} % ({check.judged_on}): "
                       f"{'holds' if check.holds else 'does not hold'}")
            print(f"{row['label']}: {verdict}")
        print(f"report: {path}")
        return 0
    path, claims = reproduce(sections, args.run_dir, args.report_dir, workers=args.workers,
                             scheduler=args.scheduler, quick=args.quick, command=command.strip(),
                             report_only=args.report_only)
    for claim in claims:
        print(f"{claim.number}. {claim.claim} ({claim.figure}): {claim.verdict.value}")
    if not args.report_only:
        print(timing_line(json.loads((Path(args.run_dir) / RUN_FILE).read_text())))
    print(f"report: {path}")
    return 0


def timing_line(run):
    """``runs: W s wall, C s CPU (T tasks); report: ...`` of a reproduction's run.json."""
    def part(name):
        cost = run[name]
        return f"{name}: {cost['wall_s']:.0f} s wall, {cost['cpu_s']:.0f} s CPU"
    return f"{part('runs')} ({run['runs']['tasks']} tasks); {part('report')}"
