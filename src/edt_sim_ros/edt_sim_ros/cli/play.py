"""Republish a bag (ours or rosbag2's) with /clock, in log-time order, then exit.

BAG is what ros2 bag reads: a rosbag2 directory (metadata.yaml with .mcap or .db3 files, split
or not) or one .mcap or .db3 file.

Each topic keeps the QoS its recorded publishers offered. /clock carries the log times (a bag
with its own /clock has that republished). --rate 1 is real time, 0 as fast as possible.
"""

import sys

from edt_sim_ros.cli.options import non_negative_float
from edt_sim_ros.foxglove_endpoint import add_foxglove_option, foxglove_endpoint


def add_arguments(parser):
    """Add the options of ``edt play`` to ``parser``."""
    parser.add_argument("bag", metavar="BAG",
                        help="a rosbag2 directory, or an .mcap or .db3 file")
    parser.add_argument("--rate", type=non_negative_float, default=1.0, metavar="R",
                        help="playback speed: 1 real time (default), 0 as fast as possible")
    parser.add_argument("--wait-for-subscribers-s", type=non_negative_float, default=0.0,
                        metavar="S", help="first wait up to S s for a subscriber on every topic")
    parser.add_argument("--ack-timeout-s", type=non_negative_float, default=0.5, metavar="S",
                        help="at the end, wait up to S s (default %(default)g) until reliable "
                             "subscribers acknowledged everything")
    add_foxglove_option(parser)


def run(args):
    """Play the bag; return the exit status (0).

    Raises
    ------
    InputError
        If the bag cannot be read or holds a type that is not installed.
    """
    endpoint = foxglove_endpoint(args.foxglove)  # a bad one: exit 2 before anything runs
    from edt_sim_ros.nodes.play import play
    return play(args.bag, rate=args.rate, wait_for_subscribers_s=args.wait_for_subscribers_s,
                ack_timeout_s=args.ack_timeout_s,
                ros_args=getattr(args, "ros_args", None), foxglove=endpoint)


def main(argv=None):
    """Console script ``play`` (``install/edt_sim_ros/lib/edt_sim_ros/play``)."""
    from edt_sim_ros.cli.main import console_script

    return console_script("play", sys.modules[__name__], argv)


if __name__ == "__main__":
    sys.exit(main())
