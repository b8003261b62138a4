"""The in-process closed loop against the graph with a law that switches every 2 states.

tests/test_closed_loop.py runs every built-in law both ways, but on its scenario the built-in
laws change their switch about once in 12 s, so a transport that answered one state late, or
held a command one step too long, could still agree.  Here the law
(tests/data/switching_law.py:EveryFewPeriods, period 2 s) changes the switch every 2 states and
its commands are known before the run, so both runs are checked against that sequence and
against each other, bit for bit.

Oracles: the law's known commands (from the stamp alone), and the graph itself (``./edt run``:
sim and controller processes, states and commands through DDS), both bags read by rosbags'
AnyReader with its own typestore.  ROS_DOMAIN_ID 231.
"""

import json
import os
import subprocess

import pytest

from conftest import EDT, SWITCHING_LAW_FILE, switching_law
from test_closed_loop import commands_of, decoded, states_by_topic
from edt_msgs_py.topics import CURRENT, SWITCH_STATE
from edt_sim_ros.closed_loop import run_in_process
from edt_sim_ros.nodes.messages import published_topics
from edt_sim_ros.scenarios import load, resolve

SCENARIO = "case1"
OVERRIDES = ["tether.elements=4", "capture.time_s=4"]
DURATION_S = 16
PERIOD_S = 2.0
DOMAIN_ID = 231
TIMEOUT_S = 180
#: (stamp ns, closed) of every state k = 0 .. DURATION_S - 1, known before the run
KNOWN = [(k * 10**9, closed) for k, closed in
         enumerate(switching_law.expected(range(DURATION_S), PERIOD_S))]


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    """(graph summary, graph bag, in-process summary, in-process bag)."""
    folder = tmp_path_factory.mktemp("switching")
    graph_bag, local_bag = folder / "graph.mcap", folder / "local.mcap"
    result = subprocess.run(
        [EDT, "run", SCENARIO, "--controller", f"{SWITCHING_LAW_FILE}:EveryFewPeriods",
         "--controller-param", f"period_s={PERIOD_S}", "--duration-s", str(DURATION_S),
         "--bag", str(graph_bag), "--json",
         *[arg for override in OVERRIDES for arg in ("--set", override)]],
        capture_output=True, text=True, timeout=TIMEOUT_S,
        env=dict(os.environ, ROS_DOMAIN_ID=str(DOMAIN_ID)))
    assert result.returncode == 0, result.stderr
    graph = json.loads(result.stdout.strip().splitlines()[-1])
    local = run_in_process(load(SCENARIO, OVERRIDES), switching_law.EveryFewPeriods(PERIOD_S),
                           DURATION_S, 1.0, local_bag, source=resolve(SCENARIO))
    return graph, graph_bag, local, local_bag


def test_the_law_switches_every_two_states():
    closed = [c for _, c in KNOWN]
    assert closed[:6] == [True, True, False, False, True, True]
    assert sum(a != b for a, b in zip(closed, closed[1:])) == DURATION_S // 2 - 1


@pytest.mark.graph
def test_both_runs_apply_the_known_commands_state_by_state(both):
    graph, graph_bag, local, local_bag = both
    assert commands_of(graph_bag) == KNOWN  # one command per state, the law's, in order
    assert commands_of(local_bag) == KNOWN
    for bag in (graph_bag, local_bag):  # the command answering state k drives step k
        switch = [m.data for m in decoded(bag, SWITCH_STATE.name)]
        assert switch == [False] + [closed for _, closed in KNOWN]
        # and the physics took it: current flows over step k exactly when it was closed
        current = [m.data for m in decoded(bag, CURRENT.name)]
        assert [c > 0.1 for c in current[1:]] == [closed for _, closed in KNOWN]
        assert all(c == 0.0 for c, (_, closed) in zip(current[1:], KNOWN) if not closed)
    for summary in (graph, local):
        assert (summary["commands"], summary["missed_commands"], summary["late_commands"]) == (
            DURATION_S, 0, 0)
        assert summary["switch_on_fraction"] == pytest.approx(
            sum(c for _, c in KNOWN) / DURATION_S, abs=1e-12)


@pytest.mark.graph
def test_in_process_and_graph_give_bit_for_bit_the_same_states(both):
    _, graph_bag, _, local_bag = both
    graph_states, local_states = states_by_topic(graph_bag), states_by_topic(local_bag)
    for topic in published_topics(with_marker=True):
        assert local_states[topic.name] == graph_states[topic.name], topic.name
