"""Stopping ``./edt run``: a signal stops the sim and the controller, and the bag reads whole.

Each test starts ``./edt run ... --bag`` (the front door) in its own ROS_DOMAIN_ID, with a marker
variable in its environment that the sim and the controller inherit, so the run's children are
found by scanning ``/proc/*/environ`` (no psutil).  Oracles: the processes left (none), the
exit status (128 + signal, as documented in ``edt_sim_ros.cli.run``), and two independent
readers of the bag, ``rosbags.highlevel.AnyReader`` and ``mcap_ros2.reader.read_ros2_messages``,
which must both read it to the end and agree on what it holds.
"""

import os
import signal
import subprocess
import uuid
from pathlib import Path

import pytest
from mcap_ros2.reader import read_ros2_messages
from rosbags.highlevel import AnyReader

from bag_processes import StateWatch
from conftest import EDT, wait_until
from edt_msgs_py.topics import COM, CURRENT_CMD

pytestmark = pytest.mark.graph

MARK = "EDT_TEST_STOPPING_RUN"
# 600 s of sim time take about 1.5 s of wall clock at 4 elements: this run outlasts every test
COMMAND = ["run", "reference", "--controller", "on_off", "--set", "tether.elements=4",
           "--duration-s", "1000000"]
#: bound on a stop: a stop takes well under a second on a quiet machine (the sim closes its
#: bag, the controller shuts down); the bound only turns a stop that hangs into a failure, so it
#: is generous for a loaded machine, where a process may wait seconds for a core
STOP_BOUND_S = 60.0


def processes_marked(mark):
    """Pids of the processes whose environment holds ``MARK=mark``."""
    needle = f"{MARK}={mark}".encode()
    pids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            environ = (entry / "environ").read_bytes()
        except OSError:  # gone, or not ours
            continue
        if needle in environ.split(b"\0"):
            pids.append(int(entry.name))
    return pids


def restore_sigint():
    """Undo an inherited SIG_IGN (``cmd &``) so the test's SIGINT is a real Ctrl-C."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.fixture
def edt_run(tmp_path):
    """Start ``./edt run`` recording to a bag; yield (process, bag, mark, log); clean up."""
    started = []

    def start(domain_id):
        mark = uuid.uuid4().hex
        bag = tmp_path / f"run-{domain_id}.mcap"
        log = tmp_path / f"run-{domain_id}.log"
        env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id), **{MARK: mark})
        with open(log, "w") as stream:
            process = subprocess.Popen([EDT, *COMMAND, "--bag", str(bag)], env=env,
                                       stdout=stream, stderr=subprocess.STDOUT,
                                       preexec_fn=restore_sigint)
        started.append((process, mark))
        # running: a watching node has seen the sim's states in lockstep (so the bag holds
        # states and commands), and the sim, the controller and ./edt run itself exist
        with StateWatch(domain_id) as watch:
            watch.wait_for(20 * 10**9, timeout_s=STOP_BOUND_S)
        assert process.poll() is None and len(processes_marked(mark)) >= 3, log.read_text()
        return process, bag, mark, log

    yield start
    for process, mark in started:  # never leave a node running, whatever failed
        if process.poll() is None:
            process.kill()
            process.wait()
        for pid in processes_marked(mark):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


MCAP_MAGIC = b"\x89MCAP0\r\n"  # the file ends with it once the writer closed it (MCAP spec)


def cmdline(pid):
    return (Path("/proc") / str(pid) / "cmdline").read_bytes().replace(b"\0", b" ").decode()


def read_whole(bag):
    """Messages per topic, by both readers; they must agree.  The bag must have been closed."""
    assert bag.read_bytes()[-len(MCAP_MAGIC):] == MCAP_MAGIC
    with AnyReader([bag]) as reader:
        by_rosbags = {}
        for connection, _, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)
            by_rosbags[connection.topic] = by_rosbags.get(connection.topic, 0) + 1
    by_mcap = {}
    for message in read_ros2_messages(str(bag)):
        by_mcap[message.channel.topic] = by_mcap.get(message.channel.topic, 0) + 1
    assert by_rosbags == by_mcap
    return by_mcap


@pytest.mark.parametrize("sig, domain_id", [(signal.SIGINT, 140), (signal.SIGTERM, 141),
                                            (signal.SIGHUP, 142)])
def test_a_signal_stops_the_run_and_the_bag_reads_whole(edt_run, sig, domain_id):
    process, bag, mark, log = edt_run(domain_id)
    process.send_signal(sig)
    assert process.wait(timeout=STOP_BOUND_S) == 128 + sig, log.read_text()
    assert processes_marked(mark) == [], log.read_text()  # it waits for its children
    counts = read_whole(bag)
    assert counts.get(CURRENT_CMD.name, 0) > 0 and counts.get(COM.name, 0) > 0, counts
    assert f"stopped by {signal.Signals(sig).name}" in log.read_text()
    assert "Traceback" not in log.read_text()


def test_sigkill_of_the_run_leaves_no_node_and_a_readable_bag(edt_run):
    process, bag, mark, log = edt_run(143)
    process.kill()
    process.wait(timeout=STOP_BOUND_S)
    # the children get SIGTERM from Linux (PR_SET_PDEATHSIG) and stop as on Ctrl-C
    assert wait_until(lambda: processes_marked(mark) == [], STOP_BOUND_S), log.read_text()
    counts = read_whole(bag)  # the sim closed its bag on that SIGTERM
    assert counts.get(CURRENT_CMD.name, 0) > 0, counts
    assert "Traceback" not in log.read_text()


def test_sigterm_of_the_sim_alone_closes_its_bag(edt_run):
    process, bag, mark, log = edt_run(144)
    sim, = [pid for pid in processes_marked(mark) if "lib/edt_sim_ros/sim " in cmdline(pid)]
    os.kill(sim, signal.SIGTERM)
    assert process.wait(timeout=STOP_BOUND_S) == 1, log.read_text()  # the run did not finish
    assert "exited with status 130 before finishing" in log.read_text()
    assert processes_marked(mark) == []
    assert read_whole(bag).get(CURRENT_CMD.name, 0) > 0
    assert "Traceback" not in log.read_text()
