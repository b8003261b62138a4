"""The in-process closed loop against the ROS graph in lockstep (issue 8, section 1).

Oracle: the graph itself (``./edt run``: the sim node and the law's controller node as separate
processes, states and commands through DDS), read back from both bags by an independent reader
(rosbags' AnyReader with its own typestore).  Every built-in law (``LAWS``, so new laws are
included) runs Case 1 captured at t = 4 s (the libration it starts makes libration_damper
switch) for 12 s; the two runs must record the same commands and switch states and bit for bit
the same states.  Graph runs use ROS_DOMAIN_ID 106-110.
"""

import dataclasses
import json
import os
import subprocess

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from conftest import EDT
from edt_controller_ros.laws import LAWS
from edt_msgs_py.topics import CURRENT_CMD, SWITCH_STATE, TETHER_NODES
from edt_sim_ros.bag import BagReader
from edt_sim_ros.closed_loop import run_in_process
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.nodes.messages import published_topics
from edt_sim_ros.scenarios import load, resolve

SCENARIO = "case1"
OVERRIDES = ["tether.elements=4", "capture.time_s=4"]
DURATION_S = 12
DOMAIN_IDS = range(106, 111)
TIMEOUT_S = 120


def edt_env(domain_id):
    return dict(os.environ, ROS_DOMAIN_ID=str(domain_id))


def summary_of(returncode, stdout, stderr):
    assert returncode == 0, stderr
    return json.loads(stdout.strip().splitlines()[-1])


def edt(*args, domain_id=DOMAIN_IDS[0]):
    result = subprocess.run([EDT, *args], capture_output=True, text=True, timeout=TIMEOUT_S,
                            env=edt_env(domain_id))
    return summary_of(result.returncode, result.stdout, result.stderr)


def sets():
    return [arg for override in OVERRIDES for arg in ("--set", override)]


def bits(value):
    """A message as nested tuples, each float as its exact hex form (bit for bit, NaN too)."""
    if dataclasses.is_dataclass(value):
        return tuple((f.name, bits(getattr(value, f.name))) for f in dataclasses.fields(value))
    if isinstance(value, (list, tuple, np.ndarray)):
        return tuple(bits(v) for v in (value.tolist() if isinstance(value, np.ndarray) else value))
    return float(value).hex() if isinstance(value, float) else value


def states_by_topic(bag):
    """{topic: [(log_time_ns, bits(message)), ...]} as rosbags decodes them.

    Decoded, not raw: CDR's alignment padding is not initialised by the serializer, so equal
    messages may differ in those bytes.
    """
    with AnyReader([bag]) as reader:
        out = {}
        for connection, timestamp, raw in reader.messages():
            out.setdefault(connection.topic, []).append(
                (timestamp, bits(reader.deserialize(raw, connection.msgtype))))
        return out


def decoded(bag, topic):
    with AnyReader([bag]) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        return [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections)]


def commands_of(bag):
    """(stamp ns, closed) of every recorded command."""
    return [(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, bool(m.buttons[0]))
            for m in decoded(bag, CURRENT_CMD.name)]


def positions(pose_array):
    return np.array([[p.position.x, p.position.y, p.position.z] for p in pose_array.poses])


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """{law: (graph summary, graph bag, in-process summary, in-process bag)}.

    The graph runs go as many at a time as there are domain ids, each in its own domain.
    """
    folder = tmp_path_factory.mktemp("closed_loop")
    laws = list(LAWS)
    graphs = {}
    for first in range(0, len(laws), len(DOMAIN_IDS)):
        started = {}
        for law, domain_id in zip(laws[first:first + len(DOMAIN_IDS)], DOMAIN_IDS):
            started[law] = subprocess.Popen(
                [EDT, "run", SCENARIO, "--controller", law, "--duration-s", str(DURATION_S),
                 "--bag", str(folder / f"graph_{law}.mcap"), "--json", *sets()],
                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                env=edt_env(domain_id))
        for law, process in started.items():
            stdout, stderr = process.communicate(timeout=TIMEOUT_S)
            graphs[law] = summary_of(process.returncode, stdout, stderr)
    out = {}
    for law in laws:
        local_bag = folder / f"local_{law}.mcap"
        local = run_in_process(load(SCENARIO, OVERRIDES), law, DURATION_S, 1.0, local_bag,
                               source=resolve(SCENARIO))
        out[law] = graphs[law], folder / f"graph_{law}.mcap", local, local_bag
    return out


@pytest.mark.graph
@pytest.mark.parametrize("law", list(LAWS))
def test_in_process_and_graph_give_the_same_switching_and_state(runs, law):
    graph, graph_bag, local, local_bag = runs[law]
    stamped = commands_of(graph_bag)
    assert [ns for ns, _ in stamped] == [k * 10**9 for k in range(DURATION_S)]  # lockstep
    assert commands_of(local_bag) == stamped  # the same commands, with the same stamps
    commands = [closed for _, closed in stamped]
    switch = [m.data for m in decoded(graph_bag, SWITCH_STATE.name)]
    assert [m.data for m in decoded(local_bag, SWITCH_STATE.name)] == switch
    assert switch == [False] + commands  # the command answering state k drives step k
    final_graph = positions(decoded(graph_bag, TETHER_NODES.name)[-1])
    final_local = positions(decoded(local_bag, TETHER_NODES.name)[-1])
    assert final_graph.shape == (5, 3)
    assert np.array_equal(final_local, final_graph)  # bit for bit
    graph_states, local_states = states_by_topic(graph_bag), states_by_topic(local_bag)
    for topic in published_topics():  # every state message, bit for bit, at the same time
        assert local_states[topic.name] == graph_states[topic.name], topic.name
    assert local["controller"] == graph["controller"] == law
    assert graph["missed_commands"] == local["missed_commands"] == 0  # else the graph diverged
    assert graph["late_commands"] == local["late_commands"] == 0
    assert local["commands"] == graph["commands"]
    assert local["switch_on_fraction"] == graph["switch_on_fraction"]
    assert local["sim_time_s"] == pytest.approx(DURATION_S)


@pytest.mark.graph
def test_at_least_one_law_switches_so_the_comparison_means_something(runs):
    changes = {law: sum(a != b for a, b in zip(c, c[1:])) for law, c in (
        (law, [closed for _, closed in commands_of(bag)])
        for law, (_, bag, _, _) in runs.items())}
    assert max(changes.values()) >= 1, changes


@pytest.mark.graph
def test_in_process_bag_has_the_sim_nodes_topics_and_metadata(runs):
    graph, graph_bag, _, local_bag = runs["libration_damper"]
    with BagReader(graph_bag) as g, BagReader(local_bag) as l:
        assert {n: i.type for n, i in l.topics.items()} == {n: i.type for n, i in g.topics.items()}
        assert l.metadata["scenario"] == g.metadata["scenario"]
        assert set(l.metadata["summary"]) == set(g.metadata["summary"])


@pytest.mark.graph
def test_simulate_with_a_controller_prints_the_summary_keys_of_edt_run(runs, tmp_path):
    graph = runs["libration_damper"][0]
    bag = tmp_path / "cli.mcap"
    local = edt("simulate", SCENARIO, "--controller", "libration_damper", "--duration-s",
                str(DURATION_S), "--control-period-s", "1", "--bag", str(bag), "--json",
                *sets())
    assert set(local) == set(graph)
    assert commands_of(bag) == commands_of(runs["libration_damper"][1])


@pytest.mark.parametrize("kwargs, words", [
    ({"controller": "nope"}, "controller 'nope' is not a built-in law; known: on_off"),
    ({"controller": "passive", "duration_s": 0.0}, "duration_s = 0.0: must be a finite number > 0"),
    ({"controller": "passive", "control_period_s": float("nan")}, "control_period_s = nan"),
])
def test_run_in_process_rejects_bad_input(kwargs, words):
    with pytest.raises(InputError, match=words):
        run_in_process(load("reference", ["model=dumbbell"]), **{"duration_s": 1.0, **kwargs})
