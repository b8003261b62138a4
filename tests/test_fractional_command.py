"""A law that answers a fraction of the current, end to end: the loop, the PWM of the switch,
the bag's ``Joy`` commands, and the graph (issue 16's modulated current through issue 15's seam).

Oracles: the fraction itself (a float32-exact 0.25: the summary's Int u dt / T must be it
exactly, and the current flowing the closed circuit's times it, within the pattern of whole 1 s
pulses), the commands as the bag holds them (rosbags' reader: ``axes = [0.25]``, ``buttons =
[1]``), and the graph's bag of the same run, state by state, bit for bit.  ROS_DOMAIN_ID 212.
"""

import json
import os
import subprocess

import pytest

from conftest import EDT, SWITCHING_LAW_FILE, switching_law
from test_closed_loop import decoded, states_by_topic
from edt_msgs_py.topics import CURRENT_CMD
from edt_sim_ros.closed_loop import run_in_process
from edt_sim_ros.nodes.messages import published_topics
from edt_sim_ros.scenarios import load, resolve

SCENARIO, OVERRIDES = "reference", ["model=dumbbell"]
FRACTION, DURATION_S, DOMAIN_ID, TIMEOUT_S = 0.25, 40, 212, 180


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    """(summary, bag) of the in-process run."""
    bag = tmp_path_factory.mktemp("fraction") / "local.mcap"
    summary = run_in_process(load(SCENARIO, OVERRIDES), switching_law.ConstantFraction(FRACTION),
                             DURATION_S, 1.0, bag, source=resolve(SCENARIO))
    return summary, bag


def test_the_fraction_is_the_time_share_and_the_current_share(local):
    summary, _ = local
    assert summary["switch_on_fraction"] == FRACTION  # Int u dt / T, exactly
    share = summary["current_mean_a"] / summary["current_available_mean_a"]
    assert share == pytest.approx(FRACTION, rel=0.02)  # 10 closed 1 s steps of 40


def test_the_bag_holds_the_fraction_in_the_axes_and_on_in_the_button(local):
    _, bag = local
    commands = decoded(bag, CURRENT_CMD.name)
    assert len(commands) == DURATION_S
    assert {(tuple(m.axes), tuple(m.buttons)) for m in commands} == {((FRACTION,), (1,))}


@pytest.mark.graph
def test_the_graph_applies_the_same_fraction_bit_for_bit(local, tmp_path):
    summary, local_bag = local
    graph_bag = tmp_path / "graph.mcap"
    done = subprocess.run(
        [EDT, "run", SCENARIO, "--controller", f"{SWITCHING_LAW_FILE}:ConstantFraction",
         "--controller-param", f"fraction={FRACTION}", "--duration-s", str(DURATION_S),
         "--bag", str(graph_bag), "--json",
         *[arg for override in OVERRIDES for arg in ("--set", override)]],
        capture_output=True, text=True, timeout=TIMEOUT_S,
        env=dict(os.environ, ROS_DOMAIN_ID=str(DOMAIN_ID)))
    assert done.returncode == 0, done.stderr
    graph = json.loads(done.stdout.strip().splitlines()[-1])
    assert graph["switch_on_fraction"] == summary["switch_on_fraction"]
    graph_states, local_states = states_by_topic(graph_bag), states_by_topic(local_bag)
    for topic in published_topics() + (CURRENT_CMD,):  # every state and command, bit for bit
        assert graph_states[topic.name] == local_states[topic.name], topic.name
