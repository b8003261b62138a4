"""The DDS floor of the lockstep graph: a state-and-answer ping-pong between two processes.

The sim's side (this module run with ``--ping N``) publishes the messages of one real state on
the contract's topics, as CDR bytes (the sim node publishes its bytes the same way), and waits
for one ``sensor_msgs/Joy`` on ``/edt/current_cmd``; the answering side (``--answer``, started
by the pinging one) takes the six stamped topics raw and publishes a ready-made Joy as soon as
it has all six.  Neither side builds or decodes a message, steps or decides anything: what is
left is what DDS and rclpy's take and publish cost per control period, the least a graph run
can spend on its round trips.  Both use the same wait-set waiting as the nodes
(:class:`~edt_msgs_py.waiting.SubscriptionWaiter`).

``python -m bench.dds_floor --ping N`` prints the mean round trip in seconds (after warm-up
rounds) and the CPU seconds per round of the pinging and the answering process;
:func:`round_trip_s` runs it in a child process.
"""

import argparse
import os
import subprocess
import sys
import time

WARM_UP_ROUNDS = 50


def process_cpu_s(pid):
    """User + system CPU seconds a live process has used so far (``/proc/<pid>/stat``)."""
    with open(f"/proc/{pid}/stat") as stream:
        fields = stream.read().rpartition(")")[2].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime, stime


def _state_bytes():
    """``[(topic, CDR bytes), ...]`` of one state of the reference system (ANCF N = 20)."""
    from edt_sim_ros.core.simulation import Simulation
    from edt_sim_ros.loop.sample import sample_of
    from edt_sim_ros.nodes.messages import StateEncoder
    from edt_sim_ros.scenarios import load

    sim = Simulation(load("case1"))
    return StateEncoder().encode(sample_of(sim, 1.0), False)


def answer():
    """Answer every complete state (six stamped topics) with one Joy, until stopped."""
    from edt_msgs_py import convert
    from edt_msgs_py.session import RosSession
    from edt_msgs_py.topics import CONTROLLER_STATE_TOPICS, CURRENT_CMD
    from edt_msgs_py.waiting import SubscriptionWaiter

    joy = convert.command_cdr(True, 0)  # the bytes a controller node sends
    with RosSession(None) as session:
        import rclpy

        node = session.node = rclpy.create_node("dds_floor_answer")
        pub = node.create_publisher(CURRENT_CMD.msg_type, CURRENT_CMD.ros_name, CURRENT_CMD.qos)
        subs = [node.create_subscription(t.msg_type, t.ros_name, lambda _m: None, t.qos,
                                         raw=True) for t in CONTROLLER_STATE_TOPICS]
        waiter = SubscriptionWaiter(node, subs)
        parts = 0
        while True:
            parts += len(waiter.wait())
            while parts >= len(subs):
                parts -= len(subs)
                pub.publish(joy)


def ping(rounds):
    """``(wall, ping CPU, answer CPU)`` seconds per state-and-answer round, the means over
    ``rounds`` (after warm-up rounds)."""
    import rclpy

    from edt_msgs_py.session import RosSession
    from edt_msgs_py.topics import CONTROLLER_STATE_TOPICS, CURRENT_CMD, SIM_PUBLISHES
    from edt_msgs_py.waiting import SubscriptionWaiter

    state = _state_bytes()
    child = subprocess.Popen([sys.executable, "-m", "bench.dds_floor", "--answer"],
                             env=os.environ)
    try:
        with RosSession(None) as session:
            node = session.node = rclpy.create_node("dds_floor_ping")
            pubs = {t.name: node.create_publisher(t.msg_type, t.ros_name, t.qos)
                    for t in SIM_PUBLISHES}
            sub = node.create_subscription(CURRENT_CMD.msg_type, CURRENT_CMD.ros_name,
                                           lambda _m: None, CURRENT_CMD.qos, raw=True)
            waiter = SubscriptionWaiter(node, [sub])
            while not (sub.get_publisher_count() and all(
                    pubs[t.name].get_subscription_count() for t in CONTROLLER_STATE_TOPICS)):
                time.sleep(0.05)
            for index in range(WARM_UP_ROUNDS + rounds):
                if index == WARM_UP_ROUNDS:
                    start = time.perf_counter()
                    start_cpu = time.process_time(), process_cpu_s(child.pid)
                for topic, data in state:
                    pubs[topic.name].publish(data)
                answered = 0
                while not answered:
                    answered = len(waiter.wait(5.0)) or sys.exit("dds_floor: no answer in 5 s")
            wall_s = time.perf_counter() - start
            cpu_s = (time.process_time() - start_cpu[0], process_cpu_s(child.pid) - start_cpu[1])
            return wall_s / rounds, cpu_s[0] / rounds, cpu_s[1] / rounds
    finally:
        child.terminate()
        child.wait(10)


def round_trip_s(rounds, env=None):
    """:func:`ping` in a child process (with ``env``): ``(wall, ping CPU, answer CPU)`` seconds
    per round."""
    done = subprocess.run([sys.executable, "-m", "bench.dds_floor", "--ping", str(rounds)],
                          env=env, stdout=subprocess.PIPE, text=True, check=True, timeout=600)
    wall_s, ping_cpu_s, answer_cpu_s = map(float, done.stdout.split()[-3:])
    return wall_s, ping_cpu_s, answer_cpu_s


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--ping", type=int, metavar="N")
    group.add_argument("--answer", action="store_true")
    options = parser.parse_args()
    if options.answer:
        answer()
    else:
        print(*ping(options.ping))
