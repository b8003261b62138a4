"""The in-process closed loop as a Python API: :func:`run_in_process` (sweeps and ``./edt
simulate --controller`` call it).

The loop is :mod:`edt_sim_ros.loop` (no ROS); this module only puts it together: a
simulation, the law in this process (:class:`~edt_sim_ros.loop.in_process.InProcessTransport`)
and, with ``bag`` or ``foxglove``, the sim node's recording
(:func:`edt_sim_ros.nodes.recording.run_recorded`: messages are built for the bag and the live
view only).  Without either it imports no ROS module.
"""

from edt_sim_ros.core.errors import InputError, SimulationError
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.loop.in_process import InProcessTransport, law_from_spec
from edt_sim_ros.loop.protocol import ClosedLoop
from edt_sim_ros.loop.settings import LoopSettings, check_bound, setting_field


def run_in_process(scenario, controller, duration_s=None,
                   control_period_s=setting_field("control_period_s").default, bag=None, *,
                   orbits=1.0, source="", progress=False, foxglove=None, until_altitude_m=0.0,
                   record_period_s=0.0, recorder=None):
    """Run ``scenario`` in lockstep with a control law in this process; the summary.

    The same loop, states and recording as ``./edt run`` (the sim node and a controller node),
    so the switch sequence and the final state agree with a graph run bit for bit.

    Parameters
    ----------
    scenario : Scenario
        A loaded scenario (``edt_sim_ros.scenarios.load(name_or_path, overrides)``).
    controller : str or object with ``command(state) -> bool``
        A controller spec (a registered name or ``path/to/file.py:ClassName``, built with its
        defaults by :func:`~edt_sim_ros.loop.in_process.law_from_spec`) or a law object.
    duration_s : float, optional
        Simulated time to run, s; None: ``orbits`` orbital periods.
    control_period_s : float
        Simulated time between two states / commands, s.
    bag : str or os.PathLike, optional
        Record the run to this MCAP file (the sim node's topics and metadata).
    orbits : float
        Run length in orbital periods when ``duration_s`` is None.
    source : str
        Where the scenario came from, for the bag's ``scenario`` metadata (e.g. its file path).
    progress : bool
        Print the sim time and real-time factor to stderr while running.
    foxglove : edt_sim_ros.foxglove_endpoint.Endpoint, optional
        Serve the run live to the Foxglove app there (the same bytes as the bag's; the bag is
        the same with or without it).
    until_altitude_m : float
        Stop at the end of the first orbit whose mean perigee altitude is below this, m (the
        duration is then the horizon); 0: run the whole duration.
    record_period_s : float
        With ``bag`` or ``foxglove``: keep one state every this much simulated time, s (and the
        commands answering them; orbit records always); 0: every state.  The same with
        ``recorder``.
    recorder : edt_sim_ros.loop.protocol.Recorder, optional
        Keep the run with this recorder of the loop's instead of a bag (e.g.
        :class:`~edt_sim_ros.analysis.series_recorder.SeriesRecorder`: the series in memory);
        not with ``bag`` or ``foxglove``.

    Returns
    -------
    dict
        The keys of :meth:`~edt_sim_ros.loop.protocol.ClosedLoop.run`, then ``controller`` (the
        spec, or the law's class name): those of ``./edt run``, in its order
        (``missed_commands`` is 0 here).

    Raises
    ------
    InputError
        A bad controller spec, a non-positive duration or period, a bag that cannot be created,
        a ``recorder`` with ``bag`` or ``foxglove``.
    SimulationError
        The run stopped on an error (the state turned non-finite); the bag, when given, is
        closed and holds the error and the summary.
    """
    if recorder is not None and (bag or foxglove is not None):
        raise InputError("run_in_process: give a recorder or a bag / foxglove view, not both")
    law = law_from_spec(controller) if isinstance(controller, str) else controller
    name = controller if isinstance(controller, str) else type(controller).__name__
    control_period_s = check_bound("control_period_s", control_period_s,
                                   setting_field("control_period_s").metadata["bound"])
    sim = Simulation(scenario)
    if duration_s is None:
        duration_s = check_bound("orbits", orbits, (">", 0.0)) * sim.orbital_period_s
    settings = LoopSettings(duration_s=duration_s, control_period_s=control_period_s,
                            progress=progress, until_altitude_m=until_altitude_m,
                            record_period_s=record_period_s)
    transport = InProcessTransport(law)
    if bag or foxglove is not None:
        from edt_sim_ros.nodes.foxglove_view import live_view  # messages: for these only
        from edt_sim_ros.nodes.recording import run_recorded

        with live_view(foxglove) as view:
            summary = run_recorded(sim, transport, settings, bag, source, view=view)
    else:
        summary = ClosedLoop(sim, transport, settings, recorder).run()
    if summary["error"] is not None:
        raise SimulationError(summary["error"])
    return {**summary, "controller": name}
