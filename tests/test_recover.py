"""A bag whose writer was killed (SIGKILL) keeps its complete chunks; ``edt recover`` closes it.

Oracles: the same messages written by the same BagWriter into a bag that is closed normally
(its chunk index, read by the ``mcap`` library, says which messages lay in chunks finished before
the last one: exactly those must survive the kill); two independent readers, ``rosbags``'
AnyReader and ``mcap_ros2``, which must read the recovered bag whole, with its summary and index
(the ``mcap`` library's summary), the message count that was recoverable and the values written;
and a real sim node (``edt run ... --bag``) killed with SIGKILL, whose scenario metadata must
survive (it is written at the start).
"""

import os
import signal
import struct
import subprocess
import sys
import textwrap
import time
import uuid
import warnings
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader
from std_msgs.msg import Float64

from bag_processes import TIMEOUT_S, ros_env
from edt_sim_ros.bag import BagReader, BagWriter
from edt_sim_ros.bag.recover import Recovery, complete_records, recover
from edt_sim_ros.cli.main import main as edt_main
from edt_sim_ros.core.errors import InputError

with warnings.catch_warnings():  # the module says it is deprecated; it is the named oracle
    warnings.simplefilter("ignore", DeprecationWarning)
    from mcap_ros2.reader import read_ros2_messages

TOPIC = "/recover_test/value"
N = 1000  # messages the killed writer writes
CHUNK_B = 4096  # its chunk size: about 95 messages of a Float64
SCENARIO = {"yaml": "model: dumbbell\n", "source": "test"}
WRITER = textwrap.dedent(f"""
    import sys, time
    from std_msgs.msg import Float64
    from edt_sim_ros.bag import BagWriter
    writer = BagWriter(sys.argv[1], chunk_size_b={CHUNK_B})
    writer.add_topic("{TOPIC}", "std_msgs/msg/Float64")
    writer.add_metadata("scenario", {SCENARIO!r})
    for i in range(int(sys.argv[2])):
        writer.write("{TOPIC}", Float64(data=float(i)), log_time_ns=(i + 1) * 10**6)
    print("written", flush=True)
    time.sleep(120)
""")
MARK = "EDT_TEST_RECOVER_RUN"


def log_time_ns(i):
    return (i + 1) * 10**6


def surviving_messages(path):
    """The messages a linear read finds in the complete records of ``path``."""
    report = Recovery(source=str(path), output="", bytes_total=path.stat().st_size)
    with open(path, "rb") as stream:
        count = sum(type(r).__name__ == "Message" for r in complete_records(stream, report))
    return count, report


def read_whole(path):
    """(rosbags' messages, mcap_ros2's messages, mcap summary, metadata records) of a bag."""
    with AnyReader([path]) as reader:
        by_rosbags = [(t, reader.deserialize(raw, c.msgtype)) for c, t, raw in reader.messages()]
    by_mcap_ros2 = list(read_ros2_messages(str(path)))
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    return by_rosbags, by_mcap_ros2, summary, metadata


def killed_writer(path, messages):
    """``path``: the bag of a process that got SIGKILL after writing ``messages`` messages."""
    process = subprocess.Popen([sys.executable, "-c", WRITER, str(path), str(messages)],
                               env=ros_env(0, path.parent), stdout=subprocess.PIPE, text=True)
    try:
        assert process.stdout.readline().strip() == "written"
    finally:
        process.send_signal(signal.SIGKILL)
        process.communicate(timeout=TIMEOUT_S)
    assert process.returncode == -signal.SIGKILL
    return path


@pytest.fixture(scope="module")
def killed_bag(tmp_path_factory):
    """A bag whose writing process got SIGKILL after writing N messages."""
    return killed_writer(tmp_path_factory.mktemp("killed") / "killed.mcap", N)


def test_a_killed_writer_loses_only_the_chunk_it_was_filling(killed_bag, tmp_path):
    with pytest.raises(InputError, match="edt recover"):  # no summary: the readers refuse it
        BagReader(killed_bag)
    closed = tmp_path / "closed.mcap"
    with BagWriter(closed, chunk_size_b=CHUNK_B) as writer:  # the same, closed normally
        writer.add_topic(TOPIC, "std_msgs/msg/Float64")
        for i in range(N):
            writer.write(TOPIC, Float64(data=float(i)), log_time_ns=log_time_ns(i))
    with open(closed, "rb") as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    finished_before_last = [i for i in range(N) if log_time_ns(i) < chunks[-1].message_start_time]
    count, report = surviving_messages(killed_bag)
    assert count == len(finished_before_last) > N - CHUNK_B // 40 and len(chunks) > 5
    assert not report.complete and report.stopped_by is not None
    assert 0 < report.bytes_read <= report.bytes_total  # each chunk reached the OS whole


def test_recover_writes_a_bag_every_reader_reads_whole(killed_bag, tmp_path, capsys):
    count, _ = surviving_messages(killed_bag)
    out = tmp_path / "recovered.mcap"
    assert edt_main(["recover", str(killed_bag), "-o", str(out)]) == 0
    line = capsys.readouterr().out
    assert f"recover: {count} messages ({TOPIC} {count}), metadata scenario" in line
    by_rosbags, by_mcap_ros2, summary, metadata = read_whole(out)
    assert [(t, m.data) for t, m in by_rosbags] == [(log_time_ns(i), float(i))
                                                    for i in range(count)]
    assert [(m.log_time_ns, m.ros_msg.data) for m in by_mcap_ros2] == [
        (log_time_ns(i), float(i)) for i in range(count)]
    assert summary.statistics.message_count == count and summary.chunk_indexes
    assert metadata["scenario"] == SCENARIO
    assert yaml.safe_load(metadata["rosbag2"]["serialized_metadata"])["message_count"] == count
    with BagReader(out) as bag:  # and our own reader, through rosbags
        assert bag.message_count == count and bag.metadata["scenario"] == SCENARIO
    assert edt_main(["recover", str(killed_bag), "-o", str(out)]) == 2  # exists: one line
    assert "exists" in capsys.readouterr().err


def test_a_writer_killed_before_its_first_message_keeps_the_scenario(tmp_path, capsys):
    bag = killed_writer(tmp_path / "early.mcap", 0)
    assert edt_main(["recover", str(bag), "-o", str(tmp_path / "early.recovered.mcap")]) == 0
    assert "recover: 0 messages, metadata scenario" in capsys.readouterr().out
    assert read_whole(tmp_path / "early.recovered.mcap")[3]["scenario"] == SCENARIO


def test_recovery_stops_before_a_damaged_chunk(tmp_path):
    """A byte of a message payload flipped inside the third (uncompressed) chunk: its CRC no
    longer matches, so the chunks before it are kept and nothing from it."""
    path = tmp_path / "damaged.mcap"
    with BagWriter(path, compression="none", chunk_size_b=CHUNK_B) as writer:
        writer.add_topic(TOPIC, "std_msgs/msg/Float64")
        for i in range(N):
            writer.write(TOPIC, Float64(data=float(i)), log_time_ns=log_time_ns(i))
    with open(path, "rb") as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    first_of_third = round(chunks[2].message_start_time / 10**6) - 1
    data = bytearray(path.read_bytes())
    payload = data.index(struct.pack("<d", float(first_of_third + 3)),
                         chunks[2].chunk_start_offset)
    data[payload + 7] ^= 0x01  # another float64: the record structure stays intact
    path.write_bytes(bytes(data))
    out = tmp_path / "damaged.recovered.mcap"
    report = recover(path, out)
    assert report.messages == first_of_third and not report.complete
    assert "CRC" in report.stopped_by
    with AnyReader([out]) as reader:
        assert [reader.deserialize(raw, c.msgtype).data for c, _, raw in reader.messages()] == [
            float(i) for i in range(first_of_third)]


def test_recover_of_a_complete_bag_keeps_everything_and_refuses_what_is_not_mcap(
        tmp_path, capsys):
    path = tmp_path / "whole.mcap"
    with BagWriter(path) as writer:
        writer.add_topic(TOPIC, "std_msgs/msg/Float64")
        writer.add_metadata("scenario", SCENARIO)
        for i in range(5):
            writer.write(TOPIC, Float64(data=float(i)), log_time_ns=log_time_ns(i),
                         publish_time_ns=7 + i, sequence=40 + i)
    assert edt_main(["recover", str(path)]) == 0
    assert "complete: nothing was lost" in capsys.readouterr().out
    out = tmp_path / "whole.recovered.mcap"
    with open(path, "rb") as a, open(out, "rb") as b:
        original, recovered = (list(make_reader(s).iter_messages()) for s in (a, b))
        assert [(m.log_time, m.publish_time, m.sequence, m.data) for _, _, m in recovered] == [
            (m.log_time, m.publish_time, m.sequence, m.data) for _, _, m in original]
        assert [(c.topic, c.metadata, s.data) for s, c, _ in recovered[:1]] == [
            (c.topic, c.metadata, s.data) for s, c, _ in original[:1]]
    (tmp_path / "text.mcap").write_text("not a bag\n")
    for args in (["recover", str(tmp_path / "text.mcap")],
                 ["recover", str(tmp_path / "missing.mcap")], ["recover", str(tmp_path)]):
        assert edt_main(args) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("edt recover: error: "), err


def _sims_of(mark):
    """Pids of sim nodes (``pgrep -f lib/edt_sim_ros/sim``) whose environment has ``mark``."""
    found = subprocess.run(["pgrep", "-f", "lib/edt_sim_ros/sim"], capture_output=True,
                           text=True).stdout.split()
    pids = []
    for pid in map(int, found):
        try:
            environ = Path(f"/proc/{pid}/environ").read_bytes().split(b"\0")
        except OSError:
            continue
        if f"{MARK}={mark}".encode() in environ:
            pids.append(pid)
    return pids


@pytest.mark.graph
def test_sigkill_of_a_real_sim_node_and_recover(tmp_path, capsys):
    """``edt run ... --bag``, the sim process alone killed once two chunks are out."""
    bag, mark = tmp_path / "sim.mcap", uuid.uuid4().hex
    env = dict(ros_env(185, tmp_path), **{MARK: mark})
    command = [sys.executable, "-m", "edt_sim_ros.cli.main", "run", "reference", "--controller",
               "always_on", "--set", "model=dumbbell", "--duration-s", "1000000",
               "--bag", str(bag)]
    run = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
    try:
        deadline = time.monotonic() + 90.0
        while not (bag.exists() and surviving_messages(bag)[0] > 200):
            assert run.poll() is None and time.monotonic() < deadline, run.communicate()
            time.sleep(0.2)
        seen_before_kill = surviving_messages(bag)[0]
        (sim,) = _sims_of(mark)
        os.kill(sim, signal.SIGKILL)
        run.communicate(timeout=TIMEOUT_S)
    finally:
        if run.poll() is None:
            run.kill()
            run.communicate()
        for pid in _sims_of(mark):
            os.kill(pid, signal.SIGKILL)
    count, report = surviving_messages(bag)
    assert not report.complete and count >= seen_before_kill
    out = tmp_path / "sim.recovered.mcap"
    assert edt_main(["recover", str(bag), "-o", str(out)]) == 0
    assert f"recover: {count} messages" in capsys.readouterr().out
    by_rosbags, by_mcap_ros2, summary, metadata = read_whole(out)
    assert len(by_rosbags) == len(by_mcap_ros2) == summary.statistics.message_count == count
    assert yaml.safe_load(metadata["scenario"]["yaml"])["model"] == "dumbbell"
    assert "summary" not in metadata  # the sim never reached its end
