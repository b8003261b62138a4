"""The graph in the standard tools (issue 11): namespaces, /diagnostics, the latched scenario,
described parameters, the summary in the log, the params file, and ./edt record --namespace.

Oracles: the in-process closed loop (no DDS: what a namespaced graph must record bit for bit),
the run's own summary (what /diagnostics must agree with at the end), the SimSettings schema
(what the described parameters and params/sim.yaml must hold), DDS durability (a late
subscriber gets only a TRANSIENT_LOCAL sample), and rosbags' reader.  ROS_DOMAIN_ID 221-224.
"""

import json
import signal
import subprocess
import sys
from dataclasses import fields
from pathlib import Path

import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticStatus
from rcl_interfaces.msg import ParameterType
from rcl_interfaces.srv import DescribeParameters
from rclpy.qos import DurabilityPolicy
from rosbags.highlevel import AnyReader

from bag_processes import killed_at_exit, ros_env, ros_node, wait_until
from conftest import SWITCHING_LAW_FILE, switching_law
from test_closed_loop import commands_of, states_by_topic
from edt_msgs_py.topics import (CLOCK, DIAGNOSTICS, SCENARIO, SIM_PUBLISHES, TETHER_MARKER,
                                TETHER_NODES, resolved)
from edt_sim_ros import launcher
from edt_sim_ros.bag import BagReader
from edt_sim_ros.closed_loop import run_in_process
from edt_sim_ros.loop.status import STATUS_KEYS
from edt_sim_ros.nodes.recording import scenario_yaml
from edt_sim_ros.nodes.sim_settings import SimSettings
from edt_sim_ros.scenarios import load, resolve

REPO = Path(__file__).resolve().parent.parent
PARAMS_FILE = REPO / "src" / "edt_sim_ros" / "params" / "sim.yaml"
FAST = ["tether.elements=4"]
TIMEOUT_S = 180


def edt_process(args, domain_id, tmp_path, name):
    """``edt ARGS`` of this checkout as a process, its stderr to ``tmp_path/name.log``."""
    log = open(tmp_path / f"{name}.log", "w")
    process = subprocess.Popen([sys.executable, "-m", "edt_sim_ros.cli.main", *map(str, args)],
                               env=ros_env(domain_id, tmp_path), stdout=subprocess.PIPE,
                               stderr=log, text=True)
    log.close()
    return process


# --- two namespaced graphs in one domain --------------------------------------------------------

#: --namespace -> (scenario, law name, the law's switch period s, duration s): different
#: scenarios, laws and lengths (a relative namespace is taken from the root).  Both laws are
#: tests/data/switching_law.py's, switching every 2 and every 3 states: each graph's commands
#: are known in advance and differ from the other's, so a command of one graph answered in the
#: other shows (the shipped on_off never opens on these scenarios: always closed next to
#: passive's always open told nothing).
GRAPHS = {"run_a": ("case1", "every_2", 2.0, 14), "/fleet/run_b": ("reference", "every_3", 3.0, 9)}
SHARED_DOMAIN = 221


@pytest.mark.graph
def test_two_namespaced_graphs_share_one_domain_and_record_their_own_runs(tmp_path):
    started = {}
    for ns, (scenario, law, period_s, duration_s) in GRAPHS.items():
        args = ["run", scenario, "--controller", f"{SWITCHING_LAW_FILE}:EveryFewPeriods",
                "--controller-param", f"period_s={period_s}", "--namespace", ns,
                "--duration-s", duration_s, "--bag",
                tmp_path / f"{law}.mcap", "--json", *[a for o in FAST for a in ("--set", o)]]
        started[ns] = edt_process(args, SHARED_DOMAIN, tmp_path, law)
    summaries = {}
    for ns, process in started.items():
        with killed_at_exit(process):
            stdout, _ = process.communicate(timeout=TIMEOUT_S)
        law = GRAPHS[ns][1]
        assert process.returncode == 0, (tmp_path / f"{law}.log").read_text()
        summaries[ns] = json.loads(stdout.strip().splitlines()[-1])
    for ns, (scenario, law, period_s, duration_s) in GRAPHS.items():
        graph_bag = tmp_path / f"{law}.mcap"
        local_bag = tmp_path / f"local_{law}.mcap"
        local = run_in_process(load(scenario, FAST), switching_law.EveryFewPeriods(period_s),
                               duration_s, 1.0, local_bag, source=resolve(scenario))
        summary = summaries[ns]
        assert summary["commands"] == local["commands"] == duration_s  # its own controller only
        assert summary["missed_commands"] == summary["late_commands"] == 0
        known = [(k * 10**9, c) for k, c in enumerate(
            switching_law.expected(range(duration_s), period_s))]
        assert commands_of(graph_bag) == known  # its own law's commands, each state once
        assert commands_of(local_bag) == known
        graph_states, local_states = states_by_topic(graph_bag), states_by_topic(local_bag)
        for topic in SIM_PUBLISHES:  # bit for bit what the same scenario and law give alone
            assert graph_states[topic.name] == local_states[topic.name], (ns, topic.name)
        assert graph_states[TETHER_MARKER.name] == local_states[TETHER_MARKER.name]
        with BagReader(graph_bag) as reader:
            assert reader.metadata["graph"]["namespace"] == "/" + ns.lstrip("/")
            graph_topics = set(reader.topics)
        with BagReader(local_bag) as reader:
            assert graph_topics == set(reader.topics)  # the contract's names, no prefix
    switched = {ns: [closed for _, closed in commands_of(tmp_path / f"{law}.mcap")]
                for ns, (_, law, _, _) in GRAPHS.items()}
    assert switched["run_a"][:9] != switched["/fleet/run_b"]  # each its own law's switching


@pytest.mark.graph
def test_record_of_a_namespaced_graph_keeps_the_contract_names_and_its_clock(tmp_path):
    """``./edt record --namespace run_c --use-sim-time``: a graph's topics from outside, under
    the contract's names, on the graph's own clock (ROS_DOMAIN_ID 224).  Oracle: the sim's own
    bag of the same run.

    The recorder subscribes to a topic when it finds its publisher, so the sim is started
    alone (it publishes nothing until a controller connects), and its controller only once the
    recorder's log says it records every topic: the recording then holds every state of the
    run (it could miss only states published before the sim matched the recorder's readers,
    and the controller is started after those readers exist: a process start later).  The run
    has fewer states (91, 1 s control period) than the topics' KEEP_LAST 100: a recorder that
    falls behind by the whole run (a loaded machine) still gets every state, where a longer run
    lost the oldest unacknowledged ones (1 run in 4 of 300 states at 3 busy processes on 2
    cores)."""
    domain_id, duration_s = 224, 90
    recorded = tmp_path / "recorded.mcap"
    topics = SIM_PUBLISHES + (SCENARIO,)
    recorder = edt_process(["record", recorded, "--namespace", "run_c", "--use-sim-time",
                            "--topics", *(t.name for t in topics)], domain_id, tmp_path, "recorder")
    env = ros_env(domain_id, tmp_path)
    with killed_at_exit(recorder), open(tmp_path / "sim.log", "w") as sim_log:
        sim = launcher.start("edt_sim_ros", "sim", [
            "-r", "__ns:=/run_c", "-p", f"duration_s:={duration_s}.0", "-p",
            f"bag:={tmp_path / 'own.mcap'}", "-p", "overrides:=" + json.dumps(FAST)],
            env=env, stderr=sim_log)
        with killed_at_exit(sim):
            wait_until(lambda: (tmp_path / "recorder.log").read_text().count("recording /run_c/")
                       == len(topics), "the recorder to subscribe to every topic",
                       timeout_s=TIMEOUT_S)
            controller = launcher.start("edt_controller_ros", "on_off", ["-r", "__ns:=/run_c"],
                                        env=env, stderr=subprocess.DEVNULL)
            with killed_at_exit(controller):
                assert sim.wait(timeout=TIMEOUT_S) == 0, (tmp_path / "sim.log").read_text()
                launcher.stop(controller)
        recorder.send_signal(signal.SIGINT)
        recorder.communicate(timeout=30)
    assert recorder.returncode == 0, (tmp_path / "recorder.log").read_text()
    own, got = states_by_topic(tmp_path / "own.mcap"), states_by_topic(recorded)
    assert set(got) == {t.name for t in topics}  # the contract's names, no /run_c prefix
    for topic in SIM_PUBLISHES:
        bits = [b for _, b in got[topic.name]]
        expected = [b for _, b in own[topic.name]]
        if topic is CLOCK:  # KEEP_LAST 1 (CLOCK_QOS): a slow reader may miss a tick, not reorder
            ticks = iter(expected)
            assert all(tick in ticks for tick in bits) and bits[-1] == expected[-1]
            continue
        assert bits == expected, topic.name  # every state of the run (KEEP_LAST 100)
    # on run_c's clock (/run_c/clock): log times are sim times, not wall times, nor 0 (no clock)
    assert all(0 < t <= duration_s * 10**9 for topic in SIM_PUBLISHES
               for t, _ in got[topic.name][1:])
    with BagReader(recorded) as reader:
        assert reader.metadata["graph"]["namespace"] == "/run_c"


def test_namespace_option_is_checked_and_resolves_the_contract_names():
    result = subprocess.run([sys.executable, "-m", "edt_sim_ros.cli.main", "run", "reference",
                             "--controller", "on_off", "--namespace", "9lives"],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "'9lives' is not a ROS namespace" in result.stderr
    assert resolved(TETHER_NODES, "/run7") == "/run7/edt/tether/nodes"
    assert resolved(TETHER_NODES, "/") == TETHER_NODES.name
    assert resolved(DIAGNOSTICS, "/run7") == DIAGNOSTICS.name  # ROS-wide, like /rosout


# --- a running sim in the standard tools --------------------------------------------------------

SIM_DOMAIN = 222
#: free-run at (at most) 10x: about 20 s of wall clock, a window in which the observer must
#: discover the sim's parameter services and have them answer (the services go with the node
#: at the end of the run; at 40 s of sim time a loaded CI machine missed that window)
SIM_DURATION_S = 200
SIM_RTF = 10.0


@pytest.fixture(scope="module")
def observed_sim(tmp_path_factory):
    """A free-running sim in /obs, watched by a test node: its diagnostics, the scenario it
    latched (subscribed to after the sim published it), its parameter descriptions, its
    summary and its log."""
    tmp_path = tmp_path_factory.mktemp("observed")
    summary_path = tmp_path / "summary.json"
    args = ["-p", "lockstep:=false", "-p", f"duration_s:={SIM_DURATION_S}.0", "-p",
            f"real_time_factor:={SIM_RTF}", "-p", f"summary_path:={summary_path}", "-p",
            "overrides:=" + json.dumps(FAST), "-r", "__ns:=/obs"]
    log_path = tmp_path / "sim.log"
    seen = {"status": [], "scenario": []}
    with open(log_path, "w") as log, ros_node("observer", SIM_DOMAIN) as (node, executor):
        node.create_subscription(DIAGNOSTICS.msg_type, DIAGNOSTICS.ros_name,
                                 seen["status"].append, DIAGNOSTICS.qos)
        sim = launcher.start("edt_sim_ros", "sim", args, env=ros_env(SIM_DOMAIN, tmp_path),
                             stderr=log)
        try:
            wait_until(lambda: len(seen["status"]) >= 2, "two diagnostics", executor,
                       timeout_s=60)
            # the scenario was published before the first state: this subscriber is late
            node.create_subscription(SCENARIO.msg_type, resolved(SCENARIO, "/obs"),
                                     lambda m: seen["scenario"].append(m.data), SCENARIO.qos)
            client = node.create_client(DescribeParameters, "/obs/edt_sim/describe_parameters")
            wait_until(client.service_is_ready, "the parameter services", executor)
            names = [spec.name for spec in fields(SimSettings)]
            future = client.call_async(DescribeParameters.Request(names=names))
            wait_until(future.done, "describe_parameters", executor)
            wait_until(lambda: seen["scenario"], "the latched scenario", executor)
            wait_until(lambda: sim.poll() is not None, "the sim to finish", executor,
                       timeout_s=TIMEOUT_S)
            wait_until(lambda: seen["status"][-1].status[0].message != "running",
                       "the final diagnostics", executor, timeout_s=TIMEOUT_S)
        finally:
            launcher.stop(sim)
    return {"returncode": sim.returncode, "summary": json.loads(summary_path.read_text()),
            "log": log_path.read_text(), "descriptors": dict(zip(names, future.result().descriptors)),
            **seen}


def values_of(array):
    (status,) = array.status
    return {kv.key: kv.value for kv in status.values}


@pytest.mark.graph
def test_diagnostics_have_the_keys_and_end_with_the_summarys_values(observed_sim):
    summary = observed_sim["summary"]
    diagnostics = observed_sim["status"]
    assert observed_sim["returncode"] == 0
    # at least one running status (the fixture waited for two) and the final one; how many
    # more depends on the wall clock (about 1 Hz), so no more is counted on
    assert len(diagnostics) >= 2 and diagnostics[0].status[0].message == "running"
    for array in diagnostics:
        (status,) = array.status
        assert status.name == "/obs/edt_sim: run"
        assert list(values_of(array)) == ["controller_connected", *STATUS_KEYS]
    running = [values_of(a) for a in diagnostics[:-1]]
    times = [float(v["sim_time_s"]) for v in running]
    # a periodic status may fall after the last step (sim time = the end), before the final one
    assert times == sorted(times) and times[-1] <= SIM_DURATION_S
    final = diagnostics[-1].status[0]
    assert final.message == "finished" and final.level == DiagnosticStatus.OK
    values = values_of(diagnostics[-1])
    for key in ("sim_time_s", "real_time_factor", "energy_rel_drift", "max_step_s"):
        assert float(values[key]) == summary[key], key  # repr: exact
    for key in ("commands", "missed_commands", "late_commands", "steps"):
        assert int(values[key]) == summary[key], key
    assert values["integrator_method"] == summary["integrator_method"]
    assert values["controller_connected"] == "false"  # free-run, no controller
    assert values["controller_lost"] == "false"
    stamp = diagnostics[-1].header.stamp
    assert stamp.sec + stamp.nanosec * 1e-9 == pytest.approx(SIM_DURATION_S)


@pytest.mark.graph
def test_a_late_subscriber_gets_the_latched_scenario(observed_sim):
    assert observed_sim["scenario"] == [scenario_yaml(load("reference", FAST))]


@pytest.mark.graph
def test_the_summary_is_logged_at_the_end(observed_sim):
    lines = [line for line in observed_sim["log"].splitlines() if "run finished" in line]
    assert len(lines) == 1
    assert lines[0].startswith("[INFO]") and "[obs.edt_sim]" in lines[0]
    assert f"{SIM_DURATION_S} s simulated" in lines[0]
    assert f"{observed_sim['summary']['commands']} commands" in lines[0]


@pytest.mark.graph
def test_parameters_are_described_with_units_and_ranges(observed_sim):
    descriptors = observed_sim["descriptors"]
    assert set(descriptors) == {spec.name for spec in fields(SimSettings)}
    for name, described in descriptors.items():
        assert described.description, name
        assert described.read_only, name
    period = descriptors["control_period_s"]
    assert period.type == ParameterType.PARAMETER_DOUBLE
    assert "units: s" in period.additional_constraints and "> 0" in period.additional_constraints
    marker = descriptors["marker_period_s"]
    (span,) = marker.floating_point_range
    assert (span.from_value, span.to_value) == (0.0, float("inf"))
    assert descriptors["lockstep"].type == ParameterType.PARAMETER_BOOL
    assert descriptors["overrides"].type == ParameterType.PARAMETER_STRING_ARRAY


# --- the params file ------------------------------------------------------------------------------

def test_the_params_file_lists_every_parameter_with_its_default():
    (entry,) = yaml.safe_load(PARAMS_FILE.read_text()).values()
    shipped = entry["ros__parameters"]
    defaults = {spec.name: spec.default for spec in fields(SimSettings)}
    assert set(shipped) == set(defaults) - {"overrides"}  # rcl's YAML cannot hold an empty list
    assert shipped == {name: defaults[name] for name in shipped}
    assert "overrides" in PARAMS_FILE.read_text()  # shown, commented out


@pytest.mark.graph
def test_the_sim_takes_the_params_file_and_overrides_on_top(tmp_path):
    """The shipped file verbatim, then a user's file, then ``-p``: each later one wins."""
    bag = tmp_path / "params.mcap"
    summary_path = tmp_path / "summary.json"
    mine = tmp_path / "mine.yaml"
    mine.write_text(yaml.safe_dump({"/**/edt_sim": {"ros__parameters": {
        "lockstep": False, "control_period_s": 2.0, "duration_s": 4.0, "bag": str(bag),
        "summary_path": str(summary_path), "marker_period_s": 0.0,
        "overrides": FAST}}}))
    sim = launcher.start("edt_sim_ros", "sim", ["--params-file", str(PARAMS_FILE),
                                                "--params-file", str(mine), "-p",
                                                "duration_s:=6.0"],
                         env=ros_env(223, tmp_path), stderr=subprocess.PIPE, text=True)
    with killed_at_exit(sim):
        _, stderr = sim.communicate(timeout=TIMEOUT_S)
    assert sim.returncode == 0, stderr
    summary = json.loads(summary_path.read_text())
    assert summary["sim_time_s"] == 6.0  # -p over the files
    assert summary["elements"] == 4  # the user's file over the shipped one
    with AnyReader([bag]) as reader:
        stamps = [t for c, t, _ in reader.messages() if c.topic == TETHER_NODES.name]
        topics = {c.topic for c in reader.connections}
    assert stamps == [0, 2 * 10**9, 4 * 10**9, 6 * 10**9]  # control_period_s 2 from the file
    assert TETHER_MARKER.name not in topics  # marker_period_s 0: no marker


# --- the sim's own bag keeps the scenario -------------------------------------------------------

@pytest.mark.graph
def test_the_sims_bag_starts_with_the_latched_scenario_and_has_throttled_markers(tmp_path):
    bag = tmp_path / "local.mcap"
    scenario = load("reference", FAST)
    run_in_process(scenario, "on_off", 25.0, 1.0, bag)
    with AnyReader([bag]) as reader:
        first_connection, first_time, first_raw = next(iter(reader.messages()))
        markers = [t for c, t, _ in reader.messages() if c.topic == TETHER_MARKER.name]
        (connection,) = [c for c in reader.connections if c.topic == SCENARIO.name]
        durability = connection.ext.offered_qos_profiles[0].durability.name
        text = reader.deserialize(first_raw, first_connection.msgtype).data
    assert (first_connection.topic, first_time) == (SCENARIO.name, 0)
    assert yaml.safe_load(text) == yaml.safe_load(scenario_yaml(scenario))
    assert durability == "TRANSIENT_LOCAL"
    with BagReader(bag) as reader:
        assert reader.metadata["scenario"]["yaml"] == text
        assert reader.topics[SCENARIO.name].offered_qos_profiles[0].durability == \
            DurabilityPolicy.TRANSIENT_LOCAL
    assert markers == [0, 10 * 10**9, 20 * 10**9]  # MARKER_PERIOD_S of sim time
