"""Rebuild a complete, indexed bag from an MCAP file whose recording was killed.

Every record up to the first one that is cut or damaged is kept: the metadata (the scenario),
and each chunk that was written out whole with its messages. The output is a closed bag that
rosbags, mcap_ros2 and ros2 bag read; the source is left as it is.
"""

from pathlib import Path


def add_arguments(parser):
    """Add the options of ``edt recover`` to ``parser``."""
    parser.add_argument("bag", metavar="BAG", help="the .mcap file to recover")
    parser.add_argument("-o", "--output", metavar="OUT",
                        help="the bag to write (default: BAG with .recovered.mcap)")
    parser.add_argument("--overwrite", action="store_true", help="replace OUT if it exists")


def default_output(bag):
    """``run.mcap`` -> ``run.recovered.mcap`` (beside it)."""
    path = Path(bag)
    return path.with_name(f"{path.stem}.recovered.mcap")


def run(args):
    """Recover the bag and print what was kept; return the exit status (0).

    Raises
    ------
    InputError
        If BAG is not an MCAP file, or OUT exists without --overwrite.
    """
    from edt_sim_ros.bag.recover import recover
    report = recover(args.bag, args.output or default_output(args.bag), overwrite=args.overwrite)
    counts = ", ".join(f"{t} {n}" for t, n in sorted(report.message_counts.items()))
    state = ("complete: nothing was lost" if report.complete else
             f"cut after {report.bytes_read} of {report.bytes_total} bytes "
             f"({report.stopped_by or 'end of file'})")
    print(f"recover: {report.messages} messages" + (f" ({counts})" if counts else "")
          + (f", metadata {', '.join(report.metadata)}" if report.metadata else "")
          + f" from {report.source} -> {report.output}; {state}")
    return 0
