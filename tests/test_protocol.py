"""Issue 10's lockstep protocol: stamped commands, one controller, new runs, a lost controller,
whole states, answered parameter services, a blow-up that keeps its bag.

The first tests drive the shared loop (:class:`edt_sim_ros.closed_loop.ClosedLoop`, which the sim
node runs) with a scripted transport: no DDS, every case exact.  The graph tests start the sim
node and controllers as processes the way ``./edt run`` does (``launcher.start``), or ``./edt run``
itself, each in its own ROS_DOMAIN_ID (160-168).  They wait on events (the states a watching node
sees, a line in a log, a process's state), never on the wall clock; a time bound is only there so
that a broken run fails instead of hanging, and where a bound is the point (a dead controller
noticed within the command timeout and one liveliness lease) it is generous and says why.

Oracles: the bag read back by two independent readers (rosbags' AnyReader and mcap_ros2), whose
messages carry the stamps to compare with the states'; the law applied to the recorded states;
the in-process run of the same law (for a controller answering its second sim); rclpy's own
parameter clients.
"""

import json
import os
import signal
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from mcap_ros2.reader import read_ros2_messages
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import DescribeParameters, ListParameters, SetParameters
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.serialization import serialize_message
from rclpy.signals import SignalHandlerOptions
from rosbags.highlevel import AnyReader

from bag_processes import StateWatch
from conftest import EDT, SWITCHING_LAW_FILE, switching_law, wait_until
from edt_controller_ros.assembler import Offer, Part, StateAssembler
from edt_controller_ros.node import ControllerNode
from edt_msgs_py import convert
from edt_msgs_py.qos import COMMAND_LIVELINESS_LEASE_S
from edt_msgs_py.topics import (CURRENT, CURRENT_CMD, ROSOUT, SWITCH_STATE, TETHER_CURRENT,
                                TETHER_NODES)
from edt_sim_ros import launcher
from edt_sim_ros.bag import BagReader
from edt_sim_ros.closed_loop import run_in_process
from edt_sim_ros.loop.protocol import DROP_WARNING_PERIOD_S, ClosedLoop
from edt_sim_ros.loop.settings import LoopSettings
from edt_sim_ros.nodes.messages import answer_of, state_messages
from edt_sim_ros.nodes.recording import run_recorded
from edt_sim_ros.core.errors import SimulationError
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

FAST = ["tether.elements=4"]
#: an ANCF step far beyond RK4's stability limit: the state blows up within a few steps
BLOW_UP = FAST + ["integrator.allow_unstable_step=true", "integrator.step_s=1.0"]
TIMEOUT_S = 60
#: a command timeout no answer of a working controller comes near, even on a loaded machine (an
#: answer takes milliseconds): where a test counts misses, only the misses it causes happen
GENEROUS_COMMAND_TIMEOUT_S = 10.0
MCAP_MAGIC = b"\x89MCAP0\r\n"  # a closed MCAP file ends with it (MCAP spec)


# --- helpers ----------------------------------------------------------------------------------

def ns(t_s):
    return convert.seconds_to_ns(t_s)


def read_bag(bag):
    """{topic: [(log_time_ns, message), ...]} by rosbags; mcap_ros2 must read the same counts.

    The bag must have been closed (it ends with the MCAP magic)."""
    assert Path(bag).read_bytes()[-len(MCAP_MAGIC):] == MCAP_MAGIC
    out = {}
    with AnyReader([Path(bag)]) as reader:
        for connection, timestamp, raw in reader.messages():
            out.setdefault(connection.topic, []).append(
                (timestamp, reader.deserialize(raw, connection.msgtype)))
    counts = {}
    for message in read_ros2_messages(str(bag)):
        counts[message.channel.topic] = counts.get(message.channel.topic, 0) + 1
    assert counts == {topic: len(messages) for topic, messages in out.items()}
    return out


def stamp_of(msg):
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


def switch_by_time(messages):
    """{log_time_ns: the switch applied over the step that ended there}."""
    return {t: m.data for t, m in messages[SWITCH_STATE.name]}


class ScriptedTransport:
    """A transport whose controller answers each state by ``script(k, stamp_ns) -> [Joy, ...]``.

    ``publishers`` is the number of command publishers it reports; ``lose_at`` (a state index)
    makes the controller vanish when that state is sent (no answer, no publisher); it comes back
    when the loop waits for one if ``comes_back``.
    """

    def __init__(self, script, publishers=1, lose_at=None, comes_back=False):
        self.script, self.publishers = script, publishers
        self.lose_at, self.comes_back = lose_at, comes_back
        self.sent, self.queue, self.warnings, self.waits, self.orbits = [], [], [], [], []

    def wait_for_controller(self, timeout_s):
        self.waits.append(timeout_s)
        if self.publishers == 0 and self.comes_back:
            self.publishers = 1
        return self.publishers > 0

    def command_publishers(self):
        return self.publishers

    def surviving_command_publishers(self):
        return self.publishers

    def command_publisher_names(self):
        return [f"/controller_{i}" for i in range(self.publishers)]

    def send(self, sample, with_marker):
        messages = state_messages(sample, with_marker)  # what the graph transport publishes
        stamp_ns = next(stamp_of(m) for topic, m in messages if topic is TETHER_NODES)
        self.sent.append((stamp_ns, dict((topic.name, m) for topic, m in messages)))
        k = len(self.sent) - 1
        if k == self.lose_at:
            self.publishers = 0
            return
        if self.publishers:
            self.queue += self.script(k, stamp_ns)

    def send_orbit(self, record):
        self.orbits.append(record)

    def receive(self, wait_s):
        out, self.queue = self.queue, []
        return [answer_of(serialize_message(msg)) for msg in out]  # the graph takes bytes

    def warn(self, text):
        self.warnings.append(text)


def law(k):
    """The scripted controller's answer to state k (changes often, so a mix-up shows)."""
    return k % 3 == 0


def dumbbell():
    return Simulation(load("reference", ["model=dumbbell"]))


def settings(duration_s, **kwargs):
    return LoopSettings(duration_s=duration_s, command_timeout_s=0.01, connect_timeout_s=0.02,
                        **kwargs)


def applied_switches(transport):
    """The switch published with state k + 1 (applied over step k), k = 0, 1, ..."""
    return [msgs[SWITCH_STATE.name].data for _, msgs in transport.sent[1:]]


# --- stamped commands (the loop, no DDS) ------------------------------------------------------

def test_lockstep_applies_only_the_command_stamped_with_the_state():
    def script(k, stamp_ns):  # late, early, right, duplicate: only "right" may be applied
        wrong = not law(k)
        late = [convert.command(wrong, convert.stamp_from_ns(stamp_ns - ns(1)))] if k else []
        return late + [convert.command(wrong, convert.stamp_from_ns(stamp_ns + ns(1))),
                       convert.command(law(k), convert.stamp_from_ns(stamp_ns)),
                       convert.command(wrong, convert.stamp_from_ns(stamp_ns))]

    transport = ScriptedTransport(script)
    summary = ClosedLoop(dumbbell(), transport, settings(6.0)).run()
    assert applied_switches(transport) == [law(k) for k in range(6)]
    assert summary["commands"] == 6 and summary["missed_commands"] == 0
    assert summary["late_commands"] == 5 + 6 + 6  # late (not at k = 0), early, duplicate
    dropped = [w for w in transport.warnings if "dropped a command" in w]
    # throttled: one warning per DROP_WARNING_PERIOD_S of wall clock (numba may load meanwhile)
    assert 1 <= len(dropped) <= 1 + summary["wall_time_s"] / DROP_WARNING_PERIOD_S


def test_a_malformed_command_is_dropped_and_the_miss_held():
    def script(k, stamp_ns):
        msg = convert.command(True, convert.stamp_from_ns(stamp_ns))
        if k == 2:
            msg.buttons = [1, 1]
        return [msg]

    transport = ScriptedTransport(script)
    summary = ClosedLoop(dumbbell(), transport, settings(4.0)).run()
    assert applied_switches(transport) == [True, True, True, True]  # state 2: held closed
    assert (summary["late_commands"], summary["missed_commands"]) == (1, 1)


def test_free_run_applies_the_latest_command_whatever_its_stamp():
    def script(k, stamp_ns):
        return [convert.command(False, convert.stamp_from_ns(stamp_ns)),
                convert.command(law(k), convert.stamp_from_ns(stamp_ns - ns(7)))]

    transport = ScriptedTransport(script)
    summary = ClosedLoop(dumbbell(), transport, settings(5.0, lockstep=False)).run()
    assert applied_switches(transport) == [law(k) for k in range(5)]
    assert summary["late_commands"] == 0 and transport.waits == []


# --- one controller, a lost one, and the summary and bag of a stopped run ----------------------

def right_answers(_, stamp_ns):
    return [convert.command(law(stamp_ns // ns(1)), convert.stamp_from_ns(stamp_ns))]


def test_a_second_command_publisher_stops_the_run_naming_both(tmp_path):
    transport = ScriptedTransport(right_answers, publishers=2)
    bag = tmp_path / "two.mcap"
    summary = run_recorded(dumbbell(), transport, settings(5.0), bag)
    assert "2 publishers of /edt/current_cmd" in summary["error"]
    assert "/controller_0, /controller_1" in summary["error"]
    assert summary["controller_lost"] is False and summary["sim_time_s"] == 0.0
    messages = read_bag(bag)
    (log_time, log), = messages[ROSOUT.name]
    assert (log.level, log.msg, log_time) == (40, summary["error"], 0)
    with BagReader(bag) as reader:
        assert json.loads(reader.metadata["summary"]["error"]) == summary["error"]


def test_a_lost_controller_stops_the_run_with_its_summary_and_a_whole_bag(tmp_path):
    transport = ScriptedTransport(right_answers, lose_at=3)
    bag = tmp_path / "lost.mcap"
    summary = run_recorded(dumbbell(), transport, settings(10.0), bag)
    assert summary["controller_lost"] is True and summary["missed_commands"] == 1
    assert summary["sim_time_s"] == 3.0 and summary["commands"] == 3
    assert summary["error"].startswith("controller lost at t = 3 s")
    assert transport.waits == [0.02, 0.02]  # the connect, then connect_timeout_s after the miss
    messages = read_bag(bag)
    assert [t for t, _ in messages[TETHER_NODES.name]] == [ns(k) for k in range(4)]
    (log_time, log), = messages[ROSOUT.name]
    assert log_time == ns(3) and stamp_of_log(log) == ns(3) and log.msg == summary["error"]
    with BagReader(bag) as reader:
        assert json.loads(reader.metadata["summary"]["controller_lost"]) is True


def stamp_of_log(log):
    return log.stamp.sec * 10**9 + log.stamp.nanosec


def test_a_controller_that_comes_back_gets_the_present_state_and_the_run_goes_on(tmp_path):
    transport = ScriptedTransport(right_answers, lose_at=3, comes_back=True)
    bag = tmp_path / "back.mcap"
    summary = run_recorded(dumbbell(), transport, settings(6.0), bag)
    assert summary["error"] is None and summary["controller_lost"] is False
    assert summary["missed_commands"] == 1 and summary["commands"] == 6
    assert [s for s, _ in transport.sent] == [ns(k) for k in (0, 1, 2, 3, 3, 4, 5, 6)]
    # state 3 was answered by the one that came back: nothing held
    assert [m[SWITCH_STATE.name].data for _, m in transport.sent[5:]] == [law(k) for k in (3, 4, 5)]
    assert [t for t, _ in read_bag(bag)[TETHER_NODES.name]] == [ns(k) for k in range(7)]


def test_a_blow_up_in_process_keeps_its_bag_with_the_error(tmp_path):
    bag = tmp_path / "blow_up.mcap"
    with pytest.raises(SimulationError) as caught:
        run_in_process(load("reference", BLOW_UP), "always_on", 60.0, 1.0, bag)
    messages = read_bag(bag)
    (log_time, log), = messages[ROSOUT.name]
    assert log.msg == str(caught.value) and log.level == 40
    stamps = [t for t, _ in messages[TETHER_NODES.name]]
    assert log_time == stamps[-1] < ns(60)
    for _, nodes in messages[TETHER_NODES.name]:
        assert np.isfinite([[p.position.x, p.position.y, p.position.z] for p in nodes.poses]).all()


# --- a new run is a new run (the assembler) -----------------------------------------------------

def state_parts(value):
    return {Part.NODES: np.array([[1.0, 0, 0], [2.0, 0, 0]]), Part.COM: (np.ones(3), np.ones(3)),
            Part.LORENTZ_FORCE: np.zeros(3), Part.LORENTZ_TORQUE: np.zeros(3),
            Part.CURRENT: value, Part.LIBRATION: (0.0, 0.0, 0.0)}


def test_stamps_that_jump_back_start_a_new_run_answered_from_its_first_state():
    asm = StateAssembler()
    for stamp in (0, 10, 20):
        outcomes = [asm.offer(part, stamp, v)[0] for part, v in state_parts(stamp).items()]
        assert outcomes[-1] is Offer.COMPLETED
    assert asm.offer(Part.NODES, 20, state_parts(0)[Part.NODES])[0] is Offer.STALE
    asm.offer(Part.COM, 30, state_parts(0)[Part.COM])  # an incomplete state of the old run
    first = [asm.offer(part, 0, v) for part, v in state_parts(-1.0).items()]
    assert first[0][0] is Offer.NEW_RUN and asm.runs == 2 and asm.incomplete_dropped == 1
    outcome, state = first[-1]
    assert outcome is Offer.COMPLETED and state.stamp_ns == 0 and state.current_a == -1.0


# --- the graph --------------------------------------------------------------------------------

def env_of(domain_id):
    return dict(os.environ, ROS_DOMAIN_ID=str(domain_id))


def sim_arguments(**params):
    args = []
    for name, value in params.items():
        text = json.dumps(value) if isinstance(value, (bool, str, list)) else repr(value)
        args += ["-p", f"{name}:={text}"]
    return args


@pytest.fixture
def processes():
    """Start processes with ``start(package, executable, domain_id, ros_args)``; all stopped at
    the end, whatever failed."""
    started = []

    def start(package, executable, domain_id, ros_args=(), log=None):
        stream = open(log, "w") if log else subprocess.DEVNULL
        process = launcher.start(package, executable, ros_args, env=env_of(domain_id),
                                 stdout=stream, stderr=stream)
        started.append(process)
        return process

    yield start
    for process in started:
        launcher.stop(process, timeout_s=5.0)


class LocalNode:
    """A node of this test process in its own rclpy context, spun in a thread."""

    def __init__(self, domain_id, make_node):
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = make_node(self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self):
        try:
            while self.context.ok():
                self.executor.spin_once(timeout_sec=0.05)
        except ExternalShutdownException:
            pass

    def close(self):
        self.context.try_shutdown()
        self.thread.join(timeout=5)
        self.node.destroy_node()


class StallingAlternator:
    """Closed at even seconds; on the state at ``stall_at_s`` it stalls until ``release()``
    returns; it notes the current of every state it sees."""

    def __init__(self, stall_at_s, release):
        self.stall_at_s, self.release = stall_at_s, release
        self.currents = {}

    def command(self, state):
        self.currents[state.stamp_ns] = state.current_a
        if state.time_s == self.stall_at_s:
            self.release()
        return round(state.time_s) % 2 == 0


@pytest.mark.graph
def test_a_stalled_controllers_late_answer_is_dropped_and_every_state_is_whole(tmp_path,
                                                                               processes):
    """Issue 10's case: a controller stalls on the state at t = 3 s and answers it late.

    The stall lasts until a watching node has seen the sim publish the state at t = 4 s, so its
    answer comes after the sim gave up on t = 3 s (one miss, held) however fast or slow the
    machine is; every other answer has GENEROUS_COMMAND_TIMEOUT_S.
    """
    watch = StateWatch(160)
    law_here = StallingAlternator(stall_at_s=3.0, release=lambda: watch.wait_for(ns(4)))
    controller = LocalNode(160, lambda context: ControllerNode(law_here, "stalling_controller",
                                                              context=context))
    bag, summary_path = tmp_path / "stall.mcap", tmp_path / "stall.json"
    try:
        sim = processes("edt_sim_ros", "sim", 160, sim_arguments(
            scenario="reference", overrides=FAST, duration_s=8.0,
            command_timeout_s=GENEROUS_COMMAND_TIMEOUT_S, bag=str(bag),
            summary_path=str(summary_path)), log=tmp_path / "sim.log")
        assert sim.wait(timeout=TIMEOUT_S) == 0, (tmp_path / "sim.log").read_text()
        # the sim waits for the final state's acknowledgement before it exits; the controller's
        # thread may still be handing it to the law (a hang guard, not a timing)
        deadline = time.monotonic() + TIMEOUT_S
        while ns(8) not in law_here.currents and time.monotonic() < deadline:
            time.sleep(0.01)
    finally:
        controller.close()
        watch.close()
    summary = json.loads(summary_path.read_text())
    assert (summary["missed_commands"], summary["late_commands"], summary["commands"]) == (1, 1, 7)
    messages = read_bag(bag)
    received = [(t, stamp_of(m), bool(m.buttons[0])) for t, m in messages[CURRENT_CMD.name]]
    assert (ns(4), ns(3), False) in received  # the answer to t = 3 s came while at t = 4 s
    applied = {stamp: closed for t, stamp, closed in received if t == stamp}
    assert sorted(applied) == [ns(k) for k in range(8) if k != 3]
    switch = switch_by_time(messages)
    for k in range(8):  # the switch over step k: the answer to state k, or held at the miss
        assert switch[ns(k + 1)] == (applied[ns(k)] if k != 3 else switch[ns(3)]), k
    # a whole state: the current the law saw is the one published with its stamp
    published = {t: m.data for t, m in messages[CURRENT.name]}
    stamped = {t: convert.current_from_tether_current(m) for t, m in messages[TETHER_CURRENT.name]}
    assert stamped == published
    assert law_here.currents == {t: published[t] for t in law_here.currents}
    assert len(law_here.currents) == 9 and len(set(law_here.currents.values())) > 1


@pytest.mark.graph
def test_a_second_controller_stops_the_run_naming_the_nodes(tmp_path, processes):
    bag, summary_path = tmp_path / "two.mcap", tmp_path / "two.json"
    processes("edt_controller_ros", "on_off", 161)
    with StateWatch(161) as watch:
        sim = processes("edt_sim_ros", "sim", 161, sim_arguments(
            scenario="reference", overrides=FAST, duration_s=1e6, bag=str(bag),
            summary_path=str(summary_path)), log=tmp_path / "sim.log")
        watch.wait_for(ns(20))  # running in lockstep with the first controller
    processes("edt_controller_ros", "passive", 161)
    assert sim.wait(timeout=TIMEOUT_S) == 1
    log = (tmp_path / "sim.log").read_text()
    assert "/on_off_controller, /passive_controller" in log and "Traceback" not in log
    summary = json.loads(summary_path.read_text())
    assert "lockstep takes exactly one controller" in summary["error"]
    assert summary["controller_lost"] is False
    (_, entry), = read_bag(bag)[ROSOUT.name]
    assert entry.msg == summary["error"]


def children(pid):
    """Pids whose parent is ``pid`` (from /proc/*/stat)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                found.append(int(entry.name))
    return found


@pytest.mark.graph
def test_edt_run_stops_when_its_controller_is_lost(tmp_path):
    """``./edt run --command-timeout-s --connect-timeout-s``: the controller killed, none back."""
    bag = tmp_path / "lost.mcap"
    run = subprocess.Popen([EDT, "run", "reference", "--controller", "on_off", "--set", FAST[0],
                            "--duration-s", "1e6", "--command-timeout-s", "0.5",
                            "--connect-timeout-s", "5", "--bag", str(bag), "--json"],
                           env=env_of(162), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
    try:
        with StateWatch(162) as watch:
            watch.wait_for(ns(20))  # running in lockstep
        controller, = [pid for pid in children(run.pid)
                       if "lib/edt_controller_ros/" in Path(f"/proc/{pid}/cmdline").read_text()]
        os.kill(controller, signal.SIGTERM)
        stdout, stderr = run.communicate(timeout=TIMEOUT_S)
    finally:
        if run.poll() is None:
            run.send_signal(signal.SIGINT)
            run.communicate(timeout=15)
    assert run.returncode == 1, stderr
    assert "Traceback" not in stderr
    assert "sim: run stopped: controller lost" in stderr
    assert "came back within 5 s" in stderr
    summary = json.loads(stdout.strip().splitlines()[-1])
    assert summary["controller_lost"] is True and summary["missed_commands"] >= 1
    messages = read_bag(bag)
    (log_time, entry), = messages[ROSOUT.name]
    assert entry.msg == summary["error"] and log_time == messages[TETHER_NODES.name][-1][0]


@pytest.mark.graph
def controller_law(spec, **params):
    """``ros_args`` of the generic controller running the law ``spec`` with ``params``."""
    return ["-p", f"law:={spec}"] + [arg for name, value in params.items()
                                     for arg in ("-p", f"{name}:={value!r}")]


def process_state(pid):
    """The state letter of ``/proc/PID/stat`` (R, S, T = stopped, ...)."""
    return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]


@pytest.mark.graph
def test_a_controller_started_after_the_first_is_gone_is_picked_up(tmp_path, processes):
    """The first controller freezes (SIGSTOP) on the state at t = 100 s and is then killed, so
    DDS still lists its publisher (for about 20 s); the sim must notice it from its liveliness,
    wait for a controller, and send the state to the one started next: every state answered
    once, as if one controller had been there (the issue's 1999 of 2000 came from taking the
    listed publisher for a live one and holding the command for one state)."""
    duration_s, frozen_at_s = 2000, 100
    bag, summary_path, log = tmp_path / "back.mcap", tmp_path / "back.json", tmp_path / "sim.log"
    first = processes("edt_controller_ros", "controller", 163, controller_law(
        f"{SWITCHING_LAW_FILE}:FreezesAt", freeze_at_s=float(frozen_at_s)))
    sim = processes("edt_sim_ros", "sim", 163, sim_arguments(
        scenario="reference", overrides=FAST, duration_s=float(duration_s),
        command_timeout_s=0.5, connect_timeout_s=TIMEOUT_S, bag=str(bag),
        summary_path=str(summary_path)), log=log)
    assert wait_until(lambda: process_state(first.pid) == "T", TIMEOUT_S), log.read_text()
    first.kill()  # SIGKILL: nothing tells DDS it is gone
    first.wait()
    # the sim stops waiting for the first when its liveliness lease has run out
    assert wait_until(lambda: "no live controller publishes" in log.read_text(), TIMEOUT_S), \
        log.read_text()
    processes("edt_controller_ros", "controller", 163,
              controller_law(f"{SWITCHING_LAW_FILE}:EveryFewPeriods"))
    assert sim.wait(timeout=TIMEOUT_S) == 0, log.read_text()
    summary = json.loads(summary_path.read_text())
    assert (summary["missed_commands"], summary["controller_lost"]) == (1, False)
    assert summary["commands"] == duration_s  # every state answered: as if it had been there
    assert "holding" not in log.read_text()  # the dead one was never taken for a stalled one
    messages = read_bag(bag)
    applied = [(stamp_of(m), bool(m.buttons[0])) for t, m in messages[CURRENT_CMD.name]
               if stamp_of(m) == t]
    assert applied == [(ns(k), switching_law.closed_at(k)) for k in range(duration_s)]
    assert [m.data for _, m in messages[SWITCH_STATE.name]][1:] == [c for _, c in applied]


@pytest.mark.graph
def test_a_sigkilled_controller_is_noticed_within_the_command_timeout_and_one_lease(
        tmp_path, processes):
    """Liveliness, measured: SIGKILL the controller of a running sim and time, from the kill,
    the sim's warning that no live controller is left.  Fast DDS keeps a killed participant's
    publisher for its participant lease (about 20 s); the command publisher's liveliness lease
    (COMMAND_LIVELINESS_LEASE_S, 1 s) ends within a lease of its last assertion.  Bound: the
    command timeout plus one lease plus DETECTION_SLACK_S, generous because the machine may be
    loaded (DDS's timers, the event's delivery, this test's polling of the log) and still far
    below the 20 s that the bound tells apart."""
    command_timeout_s = 0.5
    bag, summary_path, log = tmp_path / "kill.mcap", tmp_path / "kill.json", tmp_path / "sim.log"
    controller = processes("edt_controller_ros", "on_off", 167)
    with StateWatch(167) as watch:
        sim = processes("edt_sim_ros", "sim", 167, sim_arguments(
            scenario="reference", overrides=FAST, duration_s=1e6,
            command_timeout_s=command_timeout_s, connect_timeout_s=3.0, bag=str(bag),
            summary_path=str(summary_path)), log=log)
        watch.wait_for(ns(20))  # running in lockstep
    killed_at = time.monotonic()
    controller.kill()
    assert wait_until(lambda: "no live controller publishes" in log.read_text(), TIMEOUT_S,
                      period_s=0.01), log.read_text()
    detection_s = time.monotonic() - killed_at
    print(f"\ncontroller SIGKILLed: noticed after {detection_s:.3f} s (command timeout "
          f"{command_timeout_s} s, lease {COMMAND_LIVELINESS_LEASE_S} s)")
    assert detection_s <= command_timeout_s + COMMAND_LIVELINESS_LEASE_S + DETECTION_SLACK_S
    assert sim.wait(timeout=TIMEOUT_S) == 1, log.read_text()  # none came back: lost
    summary = json.loads(summary_path.read_text())
    assert (summary["missed_commands"], summary["controller_lost"]) == (1, True)
    assert "holding" not in log.read_text()  # noticed at the first miss, not taken for a stall


#: see the test above: what a loaded machine may add to the command timeout and one lease, s
DETECTION_SLACK_S = 3.0


class ClosedForItsFirstStates:
    """Closed for the first ``count`` states it answers, then open: its answers depend on what
    it has seen, so a law carried over from an earlier run answers differently."""

    def __init__(self, count=3):
        self.count, self.seen = count, 0

    def command(self, state):
        self.seen += 1
        return self.seen <= self.count


@pytest.mark.graph
def test_one_controller_answers_two_consecutive_sims_each_from_its_first_state(tmp_path,
                                                                              processes):
    law_here = ClosedForItsFirstStates()
    controller = LocalNode(164, lambda context: ControllerNode(law_here, "counting_controller",
                                                               context=context))
    try:
        for run in (1, 2):
            bag, summary_path = tmp_path / f"run{run}.mcap", tmp_path / f"run{run}.json"
            sim = processes("edt_sim_ros", "sim", 164, sim_arguments(
                scenario="reference", overrides=FAST, duration_s=8.0,
                command_timeout_s=GENEROUS_COMMAND_TIMEOUT_S, bag=str(bag),
                summary_path=str(summary_path)))
            assert sim.wait(timeout=TIMEOUT_S) == 0
            summary = json.loads(summary_path.read_text())
            assert (summary["commands"], summary["missed_commands"]) == (8, 0), run
            got = [(stamp_of(m), bool(m.buttons[0])) for _, m in read_bag(bag)[CURRENT_CMD.name]]
            assert got == [(ns(k), k < 3) for k in range(8)], run  # the law as given, afresh
    finally:
        controller.close()


def call(node, executor, client, request, timeout_s=5.0):
    assert client.wait_for_service(timeout_sec=timeout_s), client.srv_name
    future = client.call_async(request)
    executor.spin_until_future_complete(future, timeout_sec=timeout_s)
    assert future.done(), f"{client.srv_name} did not answer within {timeout_s} s"
    return future.result()


@pytest.mark.graph
def test_parameter_services_answer_during_a_run(tmp_path):
    bag = tmp_path / "params.mcap"
    run = subprocess.Popen([EDT, "run", "reference", "--controller", "on_off", "--set", FAST[0],
                            "--duration-s", "1e6", "--bag", str(bag)], env=env_of(165),
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           start_new_session=True)  # its own process group: see finally
    context = Context()
    rclpy.init(context=context, domain_id=165, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = rclpy.create_node("param_client", context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        with StateWatch(165) as watch:
            watch.wait_for(ns(20))  # running in lockstep
        names = {}
        for target in ("edt_sim", "on_off_controller"):
            client = node.create_client(ListParameters, f"/{target}/list_parameters")
            names[target] = set(call(node, executor, client, ListParameters.Request()).result.names)
        assert {"scenario", "command_timeout_s", "connect_timeout_s"} <= names["edt_sim"]
        assert "use_sim_time" in names["on_off_controller"]
        describe = node.create_client(DescribeParameters, "/edt_sim/describe_parameters")
        descriptor, = call(node, executor, describe,
                           DescribeParameters.Request(names=["scenario"])).descriptors
        assert descriptor.name == "scenario" and descriptor.read_only
        setter = node.create_client(SetParameters, "/edt_sim/set_parameters")
        value = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=9.0)
        result, = call(node, executor, setter, SetParameters.Request(
            parameters=[Parameter(name="command_timeout_s", value=value)])).results
        assert not result.successful and "read-only" in result.reason
        assert run.poll() is None  # answered while it ran
    finally:
        context.try_shutdown()
        run.send_signal(signal.SIGINT)
        try:
            run.wait(timeout=60)  # a hang guard: the stop itself is test_stopping's
        except subprocess.TimeoutExpired:  # never leave the run of 1e6 s (and its nodes) behind
            os.killpg(run.pid, signal.SIGKILL)
            run.wait()
            raise


@pytest.mark.graph
def test_a_blow_up_in_the_graph_stops_with_the_error_in_the_bag(tmp_path):
    bag = tmp_path / "blow_up.mcap"
    args = [arg for override in BLOW_UP for arg in ("--set", override)]
    done = subprocess.run([EDT, "run", "reference", "--controller", "always_on", *args,
                           "--duration-s", "60", "--bag", str(bag), "--json"], env=env_of(166),
                          capture_output=True, text=True, timeout=TIMEOUT_S)
    assert done.returncode == 1, done.stderr
    stopped = [line for line in done.stderr.splitlines() if line.startswith("sim: run stopped:")]
    assert len(stopped) == 1 and "Traceback" not in done.stderr
    summary = json.loads(done.stdout.strip().splitlines()[-1])
    assert stopped[0] == f"sim: run stopped: {summary['error']}"
    messages = read_bag(bag)
    (log_time, entry), = messages[ROSOUT.name]
    assert (entry.level, entry.name, entry.msg) == (40, "edt_sim", summary["error"])
    assert log_time == stamp_of_log(entry) == messages[TETHER_NODES.name][-1][0] < ns(60)
    assert summary["sim_time_s"] == log_time / 1e9
    with BagReader(bag) as reader:
        assert json.loads(reader.metadata["summary"]["error"]) == summary["error"]
