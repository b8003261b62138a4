"""Sweeps on Dask: expansion, a local cluster against runs one by one, failed runs, bad files.

Oracles: the sweep file format of issue 8 (written out by hand below); for the table, the same
runs made one by one in this process through the public APIs the sweep builds on
(``closed_loop.run_in_process`` and ``analysis``), since the runs are deterministic; for the
graph mode, the in-process sweep (the graph records the same bags).  The workers are checked
by the addresses the rows give.
"""

import io
import math
from pathlib import Path

import pytest
import yaml

from edt_sim_ros.analysis.metrics import metrics
from edt_sim_ros.analysis.series import load_run
from edt_sim_ros.cli.main import main
from edt_sim_ros.closed_loop import run_in_process
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.scenarios import load
from edt_sim_ros.sweep import expand, load_sweep, read_table, run_sweep
from edt_sim_ros.sweep.execute import Progress
from edt_sim_ros.sweep.runner import failure_line, graph_command, ros_domain_id

SHIPPED_SWEEPS = Path(__file__).resolve().parent.parent / "src" / "edt_sim_ros" / "sweeps"
#: columns that measure the machine, not the run
TIMING = {"wall_time_s", "real_time_factor"}
DUMBBELL = ["model=dumbbell"]


def write(path, tree):
    path.write_text(yaml.safe_dump(tree, sort_keys=False))
    return path


def test_grid_expands_to_the_cartesian_product_times_the_controllers(tmp_path):
    spec = load_sweep(write(tmp_path / "grid.yaml", {
        "name": "g", "scenario": "reference", "orbits": 2, "set": ["tether.elements=4"],
        "grid": {"tether.length_m": [5000, 20000], "capture.node": ["main", "sub"]},
        "controllers": ["passive", "always_on"]}))
    runs = expand(spec)
    expected = [(length, node, law) for length in (5000, 20000) for node in ("main", "sub")
                for law in ("passive", "always_on")]
    assert [(dict(r.grid_values)["tether.length_m"], dict(r.grid_values)["capture.node"],
             r.controller) for r in runs] == expected
    assert [r.index for r in runs] == list(range(8))
    assert runs[2].label == "tether.length_m=5000,capture.node=sub"
    assert runs[2].overrides == ("tether.elements=4", "tether.length_m=5000", "capture.node=sub")
    assert runs[2].bag == "bags/002-tether.length_m_5000_capture.node_sub-passive.mcap"
    assert all(r.orbits == 2.0 and r.duration_s is None for r in runs)
    assert len({r.bag for r in runs}) == 8


def test_a_list_of_runs_and_a_scenario_path_relative_to_the_sweep_file(tmp_path):
    (tmp_path / "scenarios").mkdir()
    (tmp_path / "scenarios" / "mine.yaml").write_text("model: dumbbell\n")
    spec = load_sweep(write(tmp_path / "list.yaml", {
        "name": "l", "scenario": "scenarios/mine.yaml", "duration_s": 50,
        "runs": [{"label": "short", "set": ["tether.length_m=5000"]}, {"label": "as is"}],
        "controllers": ["on_off"]}))
    runs = expand(spec)
    assert spec.scenario == str(tmp_path / "scenarios" / "mine.yaml")
    assert [(r.label, r.overrides, r.duration_s) for r in runs] == [
        ("short", ("tether.length_m=5000",), 50.0), ("as is", (), 50.0)]


def test_graph_runs_get_base_plus_index_as_domain_and_the_run_command(tmp_path):
    spec = load_sweep(write(tmp_path / "s.yaml", {
        "name": "s", "scenario": "reference", "duration_s": 20, "control_period_s": 2,
        "set": DUMBBELL, "controllers": ["passive", "on_off"]}))
    runs = expand(spec)
    assert [ros_domain_id(111, r.index) for r in runs] == [111, 112]
    with pytest.raises(InputError, match="232"):
        ros_domain_id(232, 1)
    assert graph_command(runs[1], "/b.mcap", edt="edt") == [
        "edt", "run", "reference", "--controller", "on_off", "--bag", "/b.mcap", "--json",
        "--control-period-s", "2.0", "--until-altitude-m", "0.0", "--record-period-s", "0.0",
        "--duration-s", "20.0", "--set", "model=dumbbell"]
    deorbit = expand(load_sweep(write(tmp_path / "d.yaml", {
        "name": "d", "scenario": "reference", "orbits": 500, "until_altitude_m": 250e3,
        "record_period_s": 600, "controllers": ["always_on"]})))[0]
    command = graph_command(deorbit, "/d.mcap", edt="edt")
    assert command[command.index("--until-altitude-m") + 1] == "250000.0"
    assert command[command.index("--record-period-s") + 1] == "600.0"
    with pytest.raises(InputError, match="until_altitude_m"):
        load_sweep(write(tmp_path / "bad.yaml", {
            "name": "d", "scenario": "reference", "orbits": 1, "until_altitude_m": -1,
            "controllers": ["always_on"]}))


def test_a_failed_graph_run_reports_the_sim_node_s_own_error_line():
    stderr = ("[INFO] [1.5] [on_off_controller]: controller OnOffLaw waiting for states\n"
              "sim: error: --set tether.length_m=-5: tether.length_m = -5.0: must be > 0\n"
              "edt run: error: the sim node rejected its input (see its message above)\n")
    assert failure_line(stderr) == ("sim: error: --set tether.length_m=-5: tether.length_m = "
                                    "-5.0: must be > 0")
    assert failure_line("Segmentation fault\n") == "Segmentation fault"
    assert failure_line("") == ""


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_line_counts_done_running_failed_on_a_terminal_only():
    terminal, pipe = Terminal(), io.StringIO()
    for stream in (terminal, pipe):
        progress = Progress("length", 3, stream)
        progress.show(2)
        progress.record({"status": "ok"})
        progress.record({"status": "failed"})
        progress.show(1)
        progress.show(1)  # unchanged: not redrawn
        progress.close()
    assert terminal.getvalue() == ("\rsweep length: 0/3 done, 2 running, 0 failed "
                                   "\rsweep length: 2/3 done, 1 running, 1 failed \n")
    assert pipe.getvalue() == ""


def one_by_one(length_m, bag):
    """Oracle row: the run made directly with the closed loop and analysed from its bag."""
    run_in_process(load("reference", DUMBBELL + [f"tether.length_m={length_m}"]), "always_on",
                   duration_s=100.0, control_period_s=1.0, bag=bag)
    return metrics(load_run(bag))


@pytest.mark.slow
def test_local_cluster_of_two_workers_gives_the_table_of_runs_one_by_one(tmp_path):
    lengths = [5000, 10000, 20000]
    sweep = write(tmp_path / "length.yaml", {
        "name": "length", "scenario": "reference", "duration_s": 100, "set": DUMBBELL,
        "grid": {"tether.length_m": lengths + [-1]}, "controllers": ["always_on"]})
    out = tmp_path / "out"
    rows = run_sweep(sweep, out, workers=2)

    assert [row["tether.length_m"] for row in rows] == lengths + [-1]
    for row, length in zip(rows[:3], lengths):
        expected = one_by_one(length, tmp_path / f"oracle-{length}.mcap")
        assert row["status"] == "ok" and row["error"] is None
        assert (row["stop_reason"], row["deorbit_time_s"]) == ("duration", None)
        assert row["controller"] == "always_on"
        assert row["overrides"] == ["model=dumbbell", f"tether.length_m={length}"]
        assert (out / row["bag"]).is_file()
        got = {k: v for k, v in row.items() if k in expected and k not in TIMING}
        assert got == {k: v for k, v in expected.items() if k not in TIMING}
        assert row["sim_time_s"] == 100.0
    # both workers of the local cluster ran runs (each row names the worker that made it)
    workers = {row["worker"] for row in rows}
    assert len(workers) == 2 and all(worker.startswith("tcp://") for worker in workers), workers
    # an override out of range is that run's failed row; the others completed
    failed = rows[3]
    assert failed["status"] == "failed"
    assert "tether.length_m" in failed["error"] and "must be > 0" in failed["error"]
    assert "current_mean_a" not in failed and failed["bag"] is None
    # the CSV reads back to the same rows (floats to the last digit, lists as lists)
    table = read_table(out / "table.csv")
    for written, row in zip(table, rows):
        assert {k: v for k, v in written.items() if v is not None} == \
               {k: v for k, v in row.items() if v is not None}
    assert (out / "plots" / "current_mean_a.png").stat().st_size > 0


def test_a_failed_run_through_the_command_line_is_a_row_and_exit_status_1(tmp_path, capsys):
    sweep = write(tmp_path / "fail.yaml", {
        "name": "fail", "scenario": "reference", "duration_s": 20, "set": DUMBBELL,
        "runs": [{"label": "below ground", "set": ["tether.length_m=500000"]},
                 {"label": "reference"}],
        "controllers": ["passive"]})
    status = main(["sweep", str(sweep), "--workers", "0", "--out", str(tmp_path / "out")])
    assert status == 1
    rows = read_table(tmp_path / "out" / "table.csv")
    assert [(r["label"], r["status"]) for r in rows] == [("below ground", "failed"),
                                                         ("reference", "ok")]
    assert "orbit.altitude_m" in rows[0]["error"] and rows[0]["bag"] is None
    assert [r["worker"] for r in rows] == [None, None]  # --workers 0: in this process
    assert rows[1]["switch_on_fraction"] == 0.0  # passive: the switch stays open
    assert math.isclose(rows[1]["sim_time_s"], 20.0)
    assert "below ground" in capsys.readouterr().out


GRAPH_DOMAIN_BASE = 196  # this file's ROS_DOMAIN_IDs: 196 and 197


@pytest.mark.graph
def test_a_graph_sweep_on_two_workers_gives_the_rows_of_the_in_process_sweep(tmp_path,
                                                                             monkeypatch):
    """Two short runs through ``edt run`` (sim and controller processes, one ROS_DOMAIN_ID per
    run) on two Dask workers.  Oracle: the in-process closed loop records the same bag as the
    graph bit for bit (tests/test_closed_loop.py), so every column but the machine's (timing,
    worker) must equal the in-process sweep's.  That the graph ran: each run's controller node
    logged its start to the ROS log folder (the in-process loop has no node)."""
    sweep = write(tmp_path / "graph.yaml", {
        "name": "graph", "scenario": "reference", "duration_s": 20, "set": DUMBBELL,
        "grid": {"tether.length_m": [5000, 10000]}, "controllers": ["energy_rate"]})
    ros_log = tmp_path / "ros_log"
    monkeypatch.setenv("ROS_LOG_DIR", str(ros_log))  # the workers and their children inherit it
    graph_rows = run_sweep(sweep, tmp_path / "graph", workers=2, graph=True,
                           ros_domain_id_base=GRAPH_DOMAIN_BASE)
    in_process_rows = run_sweep(sweep, tmp_path / "in-process", workers=0)
    assert [row["status"] for row in graph_rows] == ["ok", "ok"], graph_rows
    assert len({row["worker"] for row in graph_rows}) == 2
    assert [row["stop_reason"] for row in graph_rows] == ["duration", "duration"]
    controllers = [log for log in ros_log.glob("*.log")
                   if "waiting for states" in log.read_text()]
    assert len(controllers) == 2, sorted(ros_log.glob("*"))
    machine = TIMING | {"worker"}
    assert [{k: v for k, v in row.items() if k not in machine} for row in graph_rows] == \
           [{k: v for k, v in row.items() if k not in machine} for row in in_process_rows]
    assert all(row["sim_time_s"] == 20.0 for row in graph_rows)


@pytest.mark.parametrize("change, words", [
    ({"controlers": ["passive"]}, ["unknown key 'controlers'", "allowed:"]),
    ({"duration_s": "long"}, ["duration_s = 'long'", "finite number > 0"]),
    ({"orbits": 1}, ["exactly one of duration_s"]),
    ({"runs": [{"label": "a", "sett": []}]}, ["unknown key 'sett' in runs[0]"]),
    ({"grid": {"tether.length_m": 5000}}, ["grid.tether.length_m = 5000", "non-empty list"]),
    ({"controllers": ["passive", "nobody"]}, ["controllers", "'nobody'", "on_off"]),
    ({"plots": ["speed"]}, ["plots[0] = 'speed'", "current_mean_a"]),
    ({"set": ["tether.lenght_m=5"]}, ["set:", "unknown key 'tether.lenght_m'"]),
    ({"name": "../up"}, ["name = '../up'", "folder name"]),
])
def test_a_bad_sweep_file_is_one_line_naming_file_and_key_and_exit_2(tmp_path, capsys, change,
                                                                     words):
    tree = {"name": "bad", "scenario": "reference", "duration_s": 10, "controllers": ["passive"]}
    path = write(tmp_path / "bad.yaml", {**tree, **change})
    status = main(["sweep", str(path), "--workers", "0", "--out", str(tmp_path / "out")])
    captured = capsys.readouterr()
    assert status == 2
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("edt sweep: error: ")
    assert str(path) in lines[0]
    for word in words:
        assert word in lines[0]
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("path", sorted(SHIPPED_SWEEPS.glob("*.yaml")), ids=lambda p: p.stem)
def test_shipped_sweep_files_load_and_expand(path):
    runs = expand(load_sweep(path))
    assert runs and len({r.bag for r in runs}) == len(runs)


def test_an_in_process_sweep_takes_a_law_from_a_file_like_run_and_simulate(tmp_path):
    """One way to get a law (the plug-in loader): a controller given as path/to/file.py:Class
    runs in an in-process sweep, as it does in ./edt simulate and ./edt run.  Oracle: the law's
    own rule (open, closed, open, ...) in the table's switch_on_fraction."""
    law = tmp_path / "flip.py"
    law.write_text("class Flip:\n    def __init__(self):\n        self.u = True\n"
                   "    def command(self, state):\n        self.u = not self.u\n"
                   "        return self.u\n")
    sweep = write(tmp_path / "file_law.yaml", {
        "name": "file_law", "scenario": "reference", "duration_s": 4, "set": DUMBBELL,
        "controllers": [f"{law}:Flip"]})
    status = main(["sweep", str(sweep), "--workers", "0", "--out", str(tmp_path / "out")])
    assert status == 0
    row, = read_table(tmp_path / "out" / "table.csv")
    assert row["status"] == "ok" and row["switch_on_fraction"] == 0.5  # 0, 1, 0, 1
