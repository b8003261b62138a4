"""``edt``: the front door for people without ros2cli (``./edt <verb> ...``).

Each verb is a module of this package with ``add_arguments(parser)`` and ``run(args) -> int``;
``main`` only parses and dispatches.  Bad input (:class:`InputError`) becomes one line on stderr
and exit status 2; a run that cannot go on (:class:`SimulationError`) exit status 1.
"""

import argparse
import importlib
import os
import sys

from edt_sim_ros.core.errors import InputError, SimulationError

VERBS = {
    "simulate": "run the core in-process and print a summary",
    "field": "print the IGRF-13 magnetic field at a point",
    "oml": "print the OML current of a straight bare tether in a uniform field",
    "environment": "print B (IGRF-13, IGRF-14), N_e (constant, IRI) and MSIS density at a point",
    "run": "run the ROS 2 graph: the sim node and a controller node, optionally recorded",
    "controllers": "list the control laws --controller takes, with their parameters",
    "record": "record topics of a running graph to an MCAP bag (rosbag2 layout)",
    "play": "republish a bag (rosbag2 directory, .mcap or .db3) with /clock (--rate 0: flat out)",
    "recover": "rebuild a complete, indexed bag from an MCAP file whose recording was killed",
    "sweep": "run a grid of scenario overrides x controllers on Dask into one table and plots",
    "analyze": "metrics (libration per orbit, settle time, means) and plots of recorded bags",
    "reproduce": "run the paper's studies and write reproduction/REPORT.md with its claims",
}


def build_parser(only=None):
    """The parser; with ``only`` (a verb) only that verb's module is imported and its options
    added, so that ``./edt oml`` does not pay for importing Dask and matplotlib."""
    parser = argparse.ArgumentParser(prog="edt", description="Electrodynamic tether simulator.")
    verbs = parser.add_subparsers(dest="verb", metavar="VERB", required=True)
    for name, help_text in VERBS.items():
        if only is not None and name != only:
            verbs.add_parser(name, help=help_text)
            continue
        module = importlib.import_module(f"edt_sim_ros.cli.{name}")
        sub = verbs.add_parser(name, help=help_text, description=module.__doc__)
        module.add_arguments(sub)
        sub.set_defaults(handler=module.run)
    return parser


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv[0] if argv and argv[0] in VERBS else None)
    args = parser.parse_args(argv)
    try:
        return args.handler(args)
    except InputError as error:
        print(f"edt {args.verb}: error: {error}", file=sys.stderr)
        return 2
    except SimulationError as error:
        print(f"edt {args.verb}: run stopped: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # the reader (e.g. `| head`) went away: nothing left to say
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


def console_script(prog, command, argv=None):
    """Run one verb module as its own console script (``record``, ``play``), with ROS args.

    ``--ros-args ...`` are removed before parsing and handed to the verb as ``args.ros_args``.
    """
    from rclpy.utilities import remove_ros_args

    argv = list(sys.argv if argv is None else argv)
    parser = argparse.ArgumentParser(prog=prog, description=command.__doc__)
    command.add_arguments(parser)
    args = parser.parse_args(remove_ros_args(argv)[1:])
    args.ros_args = argv
    try:
        return command.run(args)
    except InputError as error:
        print(f"{prog}: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
