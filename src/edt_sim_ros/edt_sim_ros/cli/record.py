"""Record topics of a running ROS 2 graph to an MCAP bag in rosbag2's layout.

Each topic is recorded raw once a publisher of it appears, with its type from the graph (or
TOPIC:pkg/msg/Type) and its publishers' QoS. Log times are receive times on the node's clock:
wall time, or sim time with --use-sim-time. Ctrl-C (SIGINT) or SIGTERM stops and closes the bag.
--namespace NS records a graph started with ``./edt run --namespace NS`` under the contract's
names, so ``./edt analyze`` reads the bag as it reads the sim's own.
"""

import sys

from edt_sim_ros.cli.options import namespace, positive_float


def add_arguments(parser):
    """Add the options of ``edt record`` to ``parser``."""
    parser.add_argument("output", metavar="OUT.mcap", help="the bag file to write")
    parser.add_argument("--topics", nargs="+", required=True, metavar="TOPIC[:TYPE]",
                        help="topics to record, e.g. /edt/current or /x:std_msgs/msg/Float64")
    parser.add_argument("--duration-s", type=positive_float, metavar="S",
                        help="stop after S seconds of wall time (default: until Ctrl-C)")
    parser.add_argument("--use-sim-time", action="store_true",
                        help="run on /clock, so that log times are sim times")
    parser.add_argument("--overwrite", action="store_true", help="replace OUT.mcap if it exists")
    parser.add_argument("--namespace", type=namespace, metavar="NS",
                        help="record a graph run with ./edt run --namespace NS: its topics "
                             "(/NS/edt/...) go into the bag under the contract's names")


def run(args):
    """Record until stopped; return the exit status (0).

    Raises
    ------
    InputError
        If a topic or type is not valid, or OUT.mcap exists without --overwrite.
    """
    from edt_sim_ros.nodes.record import record
    return record(args.output, args.topics, duration_s=args.duration_s,
                  use_sim_time=args.use_sim_time, overwrite=args.overwrite,
                  namespace=args.namespace or "",
                  ros_args=getattr(args, "ros_args", None))


def main(argv=None):
    """Console script ``record`` (``install/edt_sim_ros/lib/edt_sim_ros/record``)."""
    from edt_sim_ros.cli.main import console_script

    return console_script("record", sys.modules[__name__], argv)


if __name__ == "__main__":
    sys.exit(main())
