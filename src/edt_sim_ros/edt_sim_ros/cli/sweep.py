"""Run a sweep: a grid (or list) of scenario overrides x controllers, one bag per run, one table.

  ./edt sweep SWEEP.yaml [--workers N] [--scheduler ADDRESS] [--graph]
              [--ros-domain-id-base B] [--out DIR]

Writes DIR (default runs/NAME, NAME from the sweep file): bags/ (one MCAP bag per run),
table.csv (one row per run: the overrides, controller, status, error, wall time and the
analysis metrics; a list-valued metric is a JSON array in its cell) and plots/METRIC.png.
Runs go to a local Dask cluster of N worker processes (default 2; 0: one by one in this
process), or to a running cluster with --scheduler tcp://HOST:8786 (start it with
`dask scheduler` and `dask worker tcp://HOST:8786 --nthreads 1` after `. tools/env.sh` in a
built checkout on each machine; scenario paths and DIR must be shared paths).  --graph runs each
as `./edt run` (sim and controller processes), run i with ROS_DOMAIN_ID B + i (default B = 1)
and discovery limited to the host.  A failed run is a row with status "failed" and its error;
the exit status is then 1.  On a terminal a progress line shows runs done / running / failed.
"""

from edt_sim_ros.cli.options import whole_number
from edt_sim_ros.sweep.api import DEFAULT_ROS_DOMAIN_ID_BASE, output_folder, run_sweep
from edt_sim_ros.sweep.runner import MAX_ROS_DOMAIN_ID, Status
from edt_sim_ros.sweep.spec import load_sweep


def add_arguments(parser):
    parser.add_argument("sweep", metavar="SWEEP.yaml", help="the sweep file")
    parser.add_argument("--workers", type=whole_number(0, 1024), default=2, metavar="N",
                        help="worker processes of the local Dask cluster, 1 thread each "
                             "(default 2; 0: serially in this process)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="use the running Dask scheduler at ADDRESS (tcp://host:8786)")
    parser.add_argument("--graph", action="store_true",
                        help="run each run through the ROS graph (./edt run) instead of "
                             "in-process")
    parser.add_argument("--ros-domain-id-base", type=whole_number(0, MAX_ROS_DOMAIN_ID),
                        default=DEFAULT_ROS_DOMAIN_ID_BASE, metavar="B",
                        help="with --graph, run i uses ROS_DOMAIN_ID B + i (default "
                             f"{DEFAULT_ROS_DOMAIN_ID_BASE})")
    parser.add_argument("--out", metavar="DIR", help="output folder (default runs/NAME)")


def run(args):
    spec = load_sweep(args.sweep)
    out = output_folder(spec, args.out)
    rows = run_sweep(spec, out, workers=args.workers, scheduler=args.scheduler,
                     graph=args.graph, ros_domain_id_base=args.ros_domain_id_base)
    failed = [row for row in rows if row["status"] != Status.OK.value]
    for row in failed:
        print(f"run {row['run']} ({row['label']}, {row['controller']}) failed: {row['error']}")
    print(f"{len(rows) - len(failed)} of {len(rows)} runs ok; table: {out / 'table.csv'}")
    return 1 if failed else 0
