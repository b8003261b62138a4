"""Reproduce the paper's studies and write the claims report.

  ./edt reproduce [--section 4.1|4.2|4.3|price|all] [--workers N] [--scheduler ADDRESS]
                  [--report-dir DIR] [--run-dir DIR] [--quick] [--report-only]

Runs the sweeps of each section (edt_sim_ros.reproduce.studies) on a local Dask cluster of N
workers (default 2; 0: one run after the other in this process) or on a running cluster
(--scheduler tcp://HOST:8786, see `./edt sweep --help`), keeps their bags under --run-dir
(default runs/reproduce) and writes --report-dir/REPORT.md (default reproduction/) with the
claims table, the figures and the sweeps' tables.  Section price (beyond the paper) runs its
laws one after the other in this process (edt_sim_ros.reproduce.price) and keeps its rows in
--run-dir/price/rows.jsonl.  --quick runs a few hundred seconds of a
4-element tether: a smoke test of the pipeline whose report says so.  --report-only runs
nothing and rewrites the report from the tables and bags of an earlier run.  Prints the claims.
"""

import sys

from edt_sim_ros.cli.options import whole_number
from edt_sim_ros.reproduce import SECTIONS, reproduce
from edt_sim_ros.reproduce.report import DEFAULT_REPORT_DIR, DEFAULT_RUN_ROOT


def add_arguments(parser):
    parser.add_argument("--section", choices=SECTIONS + ("all",), default="all",
                        help="which section of the paper (default all)")
    parser.add_argument("--workers", type=whole_number(0, 1024), default=2, metavar="N",
                        help="local Dask workers, one thread each (default 2; 0: serially)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="use the running Dask scheduler at ADDRESS (tcp://host:8786)")
    parser.add_argument("--report-dir", default=str(DEFAULT_REPORT_DIR), metavar="DIR",
                        help=f"where REPORT.md, figures/ and tables/ go (default "
                             f"{DEFAULT_REPORT_DIR})")
    parser.add_argument("--run-dir", default=str(DEFAULT_RUN_ROOT), metavar="DIR",
                        help=f"where the sweeps' bags go (default {DEFAULT_RUN_ROOT})")
    parser.add_argument("--quick", action="store_true",
                        help="very short runs of a coarse tether (a smoke test, not results)")
    parser.add_argument("--report-only", action="store_true",
                        help="run nothing: rewrite the report from the tables and bags an "
                             "earlier run left in --run-dir")


def run(args):
    sections = SECTIONS if args.section == "all" else (args.section,)
    command = "./edt reproduce " + " ".join(sys.argv[2:]) if len(sys.argv) > 2 else \
        "./edt reproduce"
    path, claims = reproduce(sections, args.run_dir, args.report_dir, workers=args.workers,
                             scheduler=args.scheduler, quick=args.quick, command=command.strip(),
                             report_only=args.report_only)
    for claim in claims:
        print(f"{claim.number}. {claim.claim} ({claim.figure}): {claim.verdict.value}")
    print(f"report: {path}")
    return 0
