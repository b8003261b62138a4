"""Entry points: one console script per built-in law, the generic ``controller``, and
``python -m edt_controller_ros.cli``.

``on_off``, ``passive``, ``always_on``, ``libration_damper``, ``energy_rate`` and
``libration_modulator`` are installed by
colcon at ``install/edt_controller_ros/lib/edt_controller_ros/<name>``; each runs its law in the
shared wrapper. ``python -m edt_controller_ros.cli NAME [--ros-args ...]`` does the same by name.

``controller`` runs the law its ``law`` parameter names, a registered name or a law file, with
that law's parameters (:mod:`edt_controller_ros.ros_parameters`)::

    ros2 run edt_controller_ros controller --ros-args -p law:=energy_rate -p dwell_s:=20.0
    ros2 run edt_controller_ros controller --ros-args -p law:=examples/calm_on_off.py:CalmOnOff

A bad law or parameter is one line on stderr and exit status 2.
"""

import argparse
import sys

from rclpy.utilities import remove_ros_args

from edt_controller_ros.errors import LawError
from edt_controller_ros.laws import LAWS
from edt_controller_ros.node import run_controller


def run_law(law, node_name, argv=None):
    """``run_controller(law, ...)``; a :class:`LawError` is one line on stderr and exit status 2.

    ``law``: a law object, a law class, or None (the node's ``law`` parameter names it).
    """
    try:
        run_controller(law, node_name=node_name, args=sys.argv if argv is None else argv)
    except LawError as error:
        print(f"{node_name}: error: {error}", file=sys.stderr)
        sys.exit(2)


def run_named(name, argv=None):
    """Run the registered law ``name`` as node ``<name>_controller`` (argv: ROS arguments)."""
    run_law(LAWS[name], f"{name}_controller", argv)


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


def libration_modulator():
    """Console script ``libration_modulator``: a fraction of the current that damps libration."""
    run_named("libration_modulator")


def controller():
    """Console script ``controller``: the law named by ``-p law:=SPEC``, with its parameters."""
    run_law(None, "edt_controller")


if __name__ == "__main__":
    main()
