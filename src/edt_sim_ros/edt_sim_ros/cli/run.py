"""Run the ROS 2 graph: the sim node and a controller node, as separate processes.

  ./edt run SCENARIO --controller SPEC [--controller-param NAME=VALUE ...] [--bag PATH]
            [--set key=value ...] [--duration-s S | --orbits K] [--control-period-s S]
            [--free-run] [--command-timeout-s S] [--connect-timeout-s S] [--marker-period-s S]
            [--namespace NS] [--foxglove [HOST:]PORT] [--json]

SPEC is a law, a registered name (``./edt controllers``) or ``path/to/file.py:ClassName``, run in
edt_controller_ros's generic ``controller`` executable with its parameters as ROS parameters;
or another executable of edt_controller_ros.  Both executables are resolved through the ament index exactly as ``ros2 run`` does.  The command
waits for the sim to finish, stops the controller cleanly and prints the run's summary (the
keys of ``./edt simulate`` plus controller, commands, late_commands, missed_commands,
controller_lost, error, switch_on_fraction and real_time_factor).  On a terminal it shows the
progress.  A run the sim stopped on an error (a lost or second controller, a state that turned
non-finite) prints its summary too and exits 1.

``--namespace NS`` runs both nodes under the ROS namespace NS (``--ros-args -r __ns:=NS``): their
topics become ``NS/edt/...`` and ``NS/clock``, so several graphs share one ROS domain; the bag
keeps the contract's names (those of the default namespace) and records NS in its ``graph``
metadata.

Stopping: SIGINT (Ctrl-C), SIGTERM and SIGHUP stop the sim (which closes its bag: it reads
whole) and then the controller, and exit with status 128 + signal (130, 143, 129).  Even a
SIGKILL leaves no node behind: each child gets SIGTERM when its parent dies
(:mod:`edt_sim_ros.launcher`) and stops as on Ctrl-C.
"""

import json
import subprocess
import sys
import tempfile
from pathlib import Path

from edt_controller_ros.plugins import is_law_spec, registered_laws
from edt_sim_ros import launcher
from edt_sim_ros.cli.controllers import controller_ros_args
from edt_sim_ros.cli.options import add_scenario_options, add_setting, namespace, scenario_overrides
from edt_sim_ros.cli.simulate import print_summary
from edt_sim_ros.core.errors import InputError, SimulationError
from edt_sim_ros.foxglove_endpoint import add_foxglove_option, endpoint_text, foxglove_endpoint
from edt_sim_ros.scenarios import resolve

CONTROLLER_PACKAGE = "edt_controller_ros"
GENERIC_CONTROLLER = "controller"  # runs the law its `law` parameter names


def add_arguments(parser):
    add_scenario_options(parser)
    parser.add_argument("--controller", required=True, metavar="SPEC",
                        help="a law: a registered name (./edt controllers lists them) or "
                             "path/to/file.py:ClassName, run in the generic controller node; or "
                             "another executable of edt_controller_ros")
    parser.add_argument("--controller-param", dest="controller_params", action="append",
                        default=[], metavar="NAME=VALUE",
                        help="a parameter of the law (repeatable; ./edt controllers SPEC lists "
                             "them)")
    parser.add_argument("--bag", metavar="PATH", help="record the run to this MCAP file")
    add_foxglove_option(parser)
    add_setting(parser, "control_period_s")
    parser.add_argument("--free-run", action="store_true",
                        help="do not wait for each command (the default is lockstep)")
    add_setting(parser, "command_timeout_s")
    add_setting(parser, "connect_timeout_s")
    add_setting(parser, "marker_period_s")
    add_setting(parser, "until_altitude_m")
    add_setting(parser, "record_period_s")
    parser.add_argument("--namespace", type=namespace, metavar="NS",
                        help="run both nodes under this ROS namespace (-r __ns:=NS), e.g. run7: "
                             "several graphs can then share one ROS domain")
    parser.add_argument("--json", action="store_true", help="print the summary as one JSON line")


def ros_arguments(args, summary_path):
    """The sim node's ``--ros-args`` for these options."""
    params = {
        "scenario": str(resolve(args.scenario)),
        "control_period_s": args.control_period_s,
        "lockstep": not args.free_run,
        "command_timeout_s": args.command_timeout_s,
        "connect_timeout_s": args.connect_timeout_s,
        "marker_period_s": args.marker_period_s,
        "until_altitude_m": args.until_altitude_m,
        "record_period_s": args.record_period_s,
        "summary_path": str(summary_path),
        "progress": sys.stderr.isatty(),
        "bag": str(Path(args.bag).resolve()) if args.bag else "",
        "foxglove": endpoint_text(foxglove_endpoint(args.foxglove)),
    }
    if args.duration_s:
        params["duration_s"] = args.duration_s
    if args.orbits:
        params["orbits"] = args.orbits
    overrides = scenario_overrides(args)
    ros_args = []
    for name, value in params.items():
        text = json.dumps(value) if isinstance(value, (bool, str)) else repr(value)
        ros_args += ["-p", f"{name}:={text}"]
    if overrides:
        ros_args += ["-p", "overrides:=" + json.dumps(list(overrides))]
    return ros_args + namespace_arguments(args)


def namespace_arguments(args):
    """``["-r", "__ns:=NS"]`` for ``--namespace NS``, else nothing (both nodes get it)."""
    return ["-r", f"__ns:={args.namespace}"] if args.namespace else []


def controller_command(spec, params):
    """``(executable, ros_args)`` of the controller process for ``--controller SPEC``.

    A law (a registered name or a law file) runs in the generic ``controller`` executable with
    ``-p law:=SPEC`` and its parameters as ROS parameters, checked here first; a registered
    name keeps its node name ``<name>_controller``.  Any other SPEC is an executable of
    edt_controller_ros, run as it is (it takes no ``--controller-param``).

    Raises
    ------
    InputError
        A bad law or parameter, or no such executable (the message lists them).
    """
    if is_law_spec(spec):
        ros_args = controller_ros_args(spec, params)
        if spec in registered_laws():
            ros_args += ["-r", f"__node:={spec}_controller"]
        return GENERIC_CONTROLLER, ros_args
    try:
        launcher.resolve(CONTROLLER_PACKAGE, spec)
    except InputError as error:
        raise InputError(f"controller {spec!r} is not a registered law ({', '.join(registered_laws())}"
                         f"), not path/to/file.py:ClassName, and not an executable: {error}") \
            from None
    if params:
        raise InputError(f"--controller-param: {spec!r} is an executable, not a law "
                         "(registered name or path/to/file.py:ClassName): it takes no parameters")
    return spec, []


def run(args):
    """Start the sim and the controller, wait for the sim, stop both; the exit status.

    0: the run finished.  On SIGINT, SIGTERM or SIGHUP the sim is stopped first (it closes its
    bag, which then reads whole), then the controller, and the status is ``128 + signal``
    (130, 143, 129), as a shell reports a process killed by that signal.
    """
    if args.bag:
        Path(args.bag).resolve().parent.mkdir(parents=True, exist_ok=True)
    executable, controller_args = controller_command(args.controller, args.controller_params)
    with tempfile.TemporaryDirectory(prefix="edt-run-") as scratch, \
            launcher.StopSignals() as stop:
        summary_path = Path(scratch) / "summary.json"
        sim = controller = None
        status = None
        try:
            sim = launcher.start("edt_sim_ros", "sim", ros_arguments(args, summary_path))
            controller = launcher.start(CONTROLLER_PACKAGE, executable,
                                        controller_args + namespace_arguments(args),
                                        stdout=subprocess.DEVNULL)
            stop.arm()  # a signal that came while starting is raised here
            status = sim.wait()
            stop.disarm()
        except launcher.Stopped:
            pass
        finally:
            stop.disarm()
            for process in (sim, controller):  # the sim first: it closes its bag
                if process is not None:
                    code = launcher.stop(process)
                    status = code if process is sim else status
        if stop.signum is not None:
            print(f"edt run: {launcher.Stopped(stop.signum)}; sim exited with status {status}"
                  + (f", bag {args.bag}" if args.bag else ""), file=sys.stderr)
            return 128 + stop.signum
        if status == 2:
            raise InputError("the sim node rejected its input (see its message above)")
        if not summary_path.exists():
            raise SimulationError(f"the sim node exited with status {status} before finishing")
        summary = json.loads(summary_path.read_text())
    summary["controller"] = args.controller
    print_summary(summary, args.json)
    return 0 if status == 0 else 1
