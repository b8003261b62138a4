"""Entry points: one console script per registered law, and ``python -m edt_controller_ros.cli``.

``on_off``, ``passive``, ``always_on``, ``libration_damper`` and ``energy_rate`` are installed by
colcon at ``install/edt_controller_ros/lib/edt_controller_ros/<name>``; each runs its law in the
shared wrapper. ``python -m edt_controller_ros.cli NAME [--ros-args ...]`` does the same by name.
"""

import argparse
import sys

from rclpy.utilities import remove_ros_args

from edt_controller_ros.laws import LAWS, make_law
from edt_controller_ros.node import run_controller


def run_named(name, argv=None):
    """Run the registered law ``name`` as node ``<name>_controller`` (argv: ROS arguments)."""
    run_controller(make_law(name), node_name=f"{name}_controller",
                   args=sys.argv if argv is None else argv)


def main(argv=None):
    """``python -m edt_controller_ros.cli NAME``: run a registered law by name."""
    argv = sys.argv if argv is None else argv
    parser = argparse.ArgumentParser(prog="python -m edt_controller_ros.cli",
                                     description="Run a registered EDT controller node.")
    parser.add_argument("name", choices=sorted(LAWS), help="the control law")
    options = parser.parse_args(remove_ros_args(argv)[1:])
    run_named(options.name, argv)


def on_off():
    """Console script ``on_off``: the paper's law (closed when F_l . v_G <= 0)."""
    run_named("on_off")


def passive():
    """Console script ``passive``: always open."""
    run_named("passive")


def always_on():
    """Console script ``always_on``: always closed."""
    run_named("always_on")


def libration_damper():
    """Console script ``libration_damper``: closed when the torque damps the libration."""
    run_named("libration_damper")


def energy_rate():
    """Console script ``energy_rate``: closed while the moment takes energy out of the libration."""
    run_named("energy_rate")


if __name__ == "__main__":
    main()
