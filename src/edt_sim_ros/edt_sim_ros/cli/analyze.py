"""Analyse recorded runs: libration per orbit, settle time, means; optional plots.

A BAG is a rosbag2 directory (metadata.yaml with .mcap or .db3 files, split bags too) or a
single .mcap or .db3 file.

  ./edt analyze BAG [BAG2 ...] [--json] [--plots DIR]

Only the graph contract's topics are needed (a bag from someone else's graph has no scenario);
the orbital period comes from /edt/com. The metrics and their timing are documented in
edt_sim_ros.analysis.metrics.

Output: for people, one block per bag ("bag: PATH", then one "key  value" line per metric, "-"
where unknown). With
--json, JSON Lines: one object per bag on its own line, in the order the bags were given, each
with the key "bag" (the path as given) and every metric (null where unknown, e.g. settle_time_s
of a run that never settles, real_time_factor of a bag without the sim's summary).

--plots DIR writes libration.png (the paper's libration angle of all bags overlaid, as the
paper's Figure 12), current.png (the current of all bags, Figure 5) and shape_<bag>.png for each
bag that holds /edt/tether/nodes (the tether over one orbit in the centre-of-mass LVLH frame,
Figures 4, 8, 10), and orbits.png when a bag holds the sim's per-orbit records (/edt/orbit: the
mean perigee altitude, current and angle from the vertical of each orbit against days); the
written paths go to stderr.

A missing bag, a file that is not a bag or is truncated, or a bag without the contract's topics
(they are named) is one line on stderr and exit status 2.
"""

import json
import sys
from pathlib import Path

from edt_msgs_py.topics import TETHER_NODES
from edt_sim_ros.analysis import (load_run, metrics, plot_current, plot_libration, plot_orbits,
                                  plot_shape)
from edt_sim_ros.cli.simulate import print_summary


def add_arguments(parser):
    parser.add_argument("bags", nargs="+", metavar="BAG", help="bags of recorded runs (rosbag2 directories, .mcap or .db3 files)")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object per bag, one per line")
    parser.add_argument("--plots", metavar="DIR", help="write PNG figures into this directory")


def run(args):
    # every bag is read (and checked) before any output; the nodes only for the shape plots
    runs = [load_run(path, with_nodes=bool(args.plots)) for path in args.bags]
    results = [metrics(series) for series in runs]
    for path, result in zip(args.bags, results):
        if args.json:
            print(json.dumps({"bag": path, **result}))
        else:
            print_block(path, result)
    if args.plots:
        for written in write_plots(runs, args.plots):
            print(f"wrote {written}", file=sys.stderr)
    return 0


def _text(value):
    """None as "-", a list as [a, b, ...] with 4 significant digits; the rest unchanged."""
    if value is None:
        return "-"
    if isinstance(value, list):
        return "[" + ", ".join(f"{v:.4g}" if isinstance(v, float) else str(v) for v in value) + "]"
    return value


def print_block(path, result):
    """One bag's metrics for people: ``bag: PATH``, aligned ``key  value`` lines, a blank line."""
    print(f"bag: {path}")
    print_summary({key: _text(value) for key, value in result.items()}, as_json=False)
    print()


def write_plots(runs, directory):
    """The figures of :func:`run`'s ``--plots``; returns the paths written."""
    directory = Path(directory)
    labels = [Path(series.source).stem for series in runs]
    written = [plot_libration(runs, directory / "libration.png", labels),
               plot_current(runs, directory / "current.png", labels)]
    if any(series.orbit_records for series in runs):
        written.append(plot_orbits(runs, directory / "orbits.png", labels))
    used = set()
    for series, label in zip(runs, labels):
        if series.nodes_eci_m is None:
            print(f"note: {series.source} has no {TETHER_NODES.name}; no shape plot",
                  file=sys.stderr)
            continue
        name, n = label, 1
        while name in used:
            n += 1
            name = f"{label}_{n}"
        used.add(name)
        written.append(plot_shape(series, directory / f"shape_{name}.png"))
    return written
