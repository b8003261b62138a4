"""A run recorded to an MCAP bag: what the sim node does with ``bag`` set, and ``--bag``.

:func:`run_recorded` runs a :class:`~edt_sim_ros.loop.protocol.ClosedLoop` with a
:class:`BagRecorder` (log_time = sim time): every state's messages and every command received.
The states' bytes come from the same :class:`~edt_sim_ros.nodes.messages.StateEncoder` as the
graph's publications, so a state is serialized once for both.  A bag holds the same topics and
metadata (``scenario``, ``graph``, ``summary``) whichever way it was made: by the sim node
through the graph, or by an in-process run (which builds messages for the bag only).

With a live view (``--foxglove``: :class:`~edt_sim_ros.nodes.foxglove_view.FoxgloveView`) a
:class:`ViewRecorder` hands the view the same bytes, beside the bag or alone; the view only
observes, so the bag is the same with or without it.
"""

import contextlib
import json

import yaml
from rclpy.serialization import serialize_message

from edt_msgs_py.convert import error_log, seconds_to_ns, stamp_from_ns, text
from edt_msgs_py.topics import CURRENT_CMD, ORBIT, ROSOUT, SCENARIO, SIM_PER_ORBIT
from edt_sim_ros.bag.writer import BagWriter
from edt_sim_ros.core.scenario_loader import scenario_to_dict
from edt_sim_ros.loop.protocol import ClosedLoop
from edt_sim_ros.nodes.messages import (StateEncoder, command_bytes, orbit_bytes,
                                        published_topics)

#: the sim's node name, and the logger name of the error it records in a bag
SIM_NODE_NAME = "edt_sim"


def scenario_yaml(scenario):
    """The scenario as loaded, every key, as YAML (the bag's ``scenario`` record and
    ``/edt/scenario``)."""
    return yaml.safe_dump(scenario_to_dict(scenario))


class BagRecorder:
    """The loop's :class:`~edt_sim_ros.loop.protocol.Recorder` into an open :class:`BagWriter`.

    Parameters
    ----------
    bag : BagWriter
    encoder : StateEncoder
        Shared with the graph transport, if any.
    with_marker : bool
        The run publishes the tether marker (its topic is added).
    """

    def __init__(self, bag, encoder, with_marker):
        self.bag, self.encoder = bag, encoder
        for topic in published_topics(with_marker) + SIM_PER_ORBIT + (CURRENT_CMD,):
            bag.add_topic(topic.name, topic.type_string, [topic.qos])

    def state(self, sample, with_marker):
        """Write the state's serialized messages at its stamp."""
        for topic, data in self.encoder.encode(sample, with_marker):
            self.bag.write(topic.name, data, log_time_ns=sample.stamp_ns)

    def orbit(self, record, stamp_ns):
        """Write an orbit's record at the stamp of the state it was learnt at."""
        self.bag.write(ORBIT.name, orbit_bytes(record), log_time_ns=stamp_ns)

    def command(self, item, stamp_ns):
        """Write a command received (as it came; an in-process answer as a controller node
        would have sent it) at the present state's stamp."""
        self.bag.write(CURRENT_CMD.name, command_bytes(item), log_time_ns=stamp_ns)

    def error(self, text, stamp_ns):
        """Write ``text`` as an ERROR on ``/rosout`` at the sim time ``stamp_ns``."""
        self.bag.add_topic(ROSOUT.name, ROSOUT.type_string, [ROSOUT.qos])
        self.bag.write(ROSOUT.name, error_log(text, SIM_NODE_NAME, stamp_from_ns(stamp_ns)),
                       log_time_ns=stamp_ns)


class ViewRecorder:
    """The loop's :class:`~edt_sim_ros.loop.protocol.Recorder` into a live view: every state's
    bytes (the encoder's, as the bag and the graph get them) and every command received.

    Parameters
    ----------
    view : edt_sim_ros.nodes.foxglove_view.FoxgloveView
    encoder : StateEncoder
        Shared with the bag and the graph transport, if any.
    """

    def __init__(self, view, encoder):
        self.view, self.encoder = view, encoder

    def state(self, sample, with_marker):
        """Send one state's bytes (the encoder's: serialized once for every user)."""
        self.view.send_all(self.encoder.encode(sample, with_marker), sample.stamp_ns)

    def orbit(self, record, stamp_ns):
        """Send an orbit's record."""
        self.view.send(ORBIT.name, orbit_bytes(record), stamp_ns)

    def command(self, item, stamp_ns):
        """Send a command received while the state stamped ``stamp_ns`` was the present one."""
        self.view.send(CURRENT_CMD.name, command_bytes(item), stamp_ns)

    def error(self, text, stamp_ns):
        """Send the error that stopped the run as an ERROR on ``/rosout``."""
        self.view.send(ROSOUT.name, serialize_message(
            error_log(text, SIM_NODE_NAME, stamp_from_ns(stamp_ns))), stamp_ns)


class Recorders:
    """Several recorders as one (the bag and the live view), called in order."""

    def __init__(self, recorders):
        self.recorders = tuple(recorders)

    def state(self, sample, with_marker):
        for recorder in self.recorders:
            recorder.state(sample, with_marker)

    def orbit(self, record, stamp_ns):
        for recorder in self.recorders:
            recorder.orbit(record, stamp_ns)

    def command(self, item, stamp_ns):
        for recorder in self.recorders:
            recorder.command(item, stamp_ns)

    def error(self, text, stamp_ns):
        for recorder in self.recorders:
            recorder.error(text, stamp_ns)


def run_recorded(sim, transport, settings, bag_path=None, source="", *, namespace="/",
                 report=None, encoder=None, view=None):
    """Run a :class:`~edt_sim_ros.loop.protocol.ClosedLoop`, recorded to ``bag_path`` when
    given; the summary dict.

    The bag gets the metadata records ``scenario`` (``yaml``: the scenario as loaded, ``source``:
    where it came from), ``graph`` (``namespace``: the ROS namespace of the graph that ran it;
    the bag's topic names are the contract's, those of the default namespace, whatever it was)
    and, at the end, ``summary`` (each value as JSON), also when the run stopped on an error
    (``summary["error"]``; the bag then holds it on ``/rosout`` too).  Its first message is the
    scenario YAML on ``/edt/scenario`` (latched, at the start time), as the sim publishes it.

    Parameters
    ----------
    sim, transport, settings
        As :class:`~edt_sim_ros.loop.protocol.ClosedLoop`'s.
    bag_path : str or os.PathLike, optional
    source : str
        Where the scenario came from.
    namespace : str
        The graph's namespace, for the ``graph`` record.
    report : callable, optional
        The loop's status reports.
    encoder : StateEncoder, optional
        The graph transport's; default a new one.
    view : edt_sim_ros.nodes.foxglove_view.FoxgloveView, optional
        A live view that gets the same bytes (the latched scenario first).

    Raises
    ------
    InputError
        The bag cannot be created.
    SimulationError
        Lockstep and no controller connected (:meth:`ClosedLoop.run`).
    """
    if not bag_path and view is None:
        return ClosedLoop(sim, transport, settings, report=report).run()
    encoder = encoder or StateEncoder()
    scenario = scenario_yaml(sim.scenario)
    start_ns = seconds_to_ns(sim.time_s)
    recorders = []
    with contextlib.ExitStack() as closing:
        if view is not None:
            view.send(SCENARIO.name, serialize_message(text(scenario)), start_ns)
            recorders.append(ViewRecorder(view, encoder))
        bag = None
        if bag_path:
            bag = closing.enter_context(BagWriter(bag_path))
            bag.add_metadata("scenario", {"yaml": scenario, "source": str(source)})
            bag.add_metadata("graph", {"namespace": namespace})
            bag.add_topic(SCENARIO.name, SCENARIO.type_string, [SCENARIO.qos])
            bag.write(SCENARIO.name, text(scenario), log_time_ns=start_ns)
            recorders.append(BagRecorder(bag, encoder, settings.marker_period_s > 0))
        recorder = recorders[0] if len(recorders) == 1 else Recorders(recorders)
        summary = ClosedLoop(sim, transport, settings, recorder, report).run()
        if bag is not None:
            bag.add_metadata("summary", {k: json.dumps(v) for k, v in summary.items()})
    return summary
