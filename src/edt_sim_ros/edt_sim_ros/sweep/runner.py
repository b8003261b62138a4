"""One run of a sweep, start to row: run it (in this process or as ``./edt run``), record its bag,
analyse the bag; or (``keep: series``, in process) keep its series in memory, analyse it and
write it to a series file, without a bag.

:func:`execute_run` is the function Dask sends to the workers; it never raises: any failure
becomes a row with ``status`` ``failed`` and the error's message.
"""

import enum
import json
import os
import subprocess
import time
from pathlib import Path

from edt_sim_ros.analysis.metrics import metrics as run_metrics
from edt_sim_ros.analysis.series import load_run
from edt_sim_ros.analysis.series_file import write_series
from edt_sim_ros.analysis.series_recorder import SeriesRecorder
from edt_sim_ros.closed_loop import run_in_process
from edt_sim_ros.core.errors import InputError, SimulationError
from edt_sim_ros.launcher import resolve as resolve_executable
from edt_sim_ros.scenarios import load
from edt_sim_ros.sweep.spec import KEEP_SERIES

#: largest ROS_DOMAIN_ID a graph run may get (ROS 2 allows 0 to 232)
MAX_ROS_DOMAIN_ID = 232


class Status(str, enum.Enum):
    """How a run ended (the table's ``status`` column)."""

    OK = "ok"
    FAILED = "failed"


def ros_domain_id(base, index):
    """The ROS_DOMAIN_ID of graph run ``index``: ``base + index``.

    Parameters
    ----------
    base : int
        The sweep's first domain id.
    index : int
        The run's index in the sweep.

    Returns
    -------
    int

    Raises
    ------
    InputError
        If it falls outside 0 to :data:`MAX_ROS_DOMAIN_ID`.
    """
    domain = base + index
    if not 0 <= base <= domain <= MAX_ROS_DOMAIN_ID:
        raise InputError(f"ROS_DOMAIN_ID base {base} + run index {index} = {domain}: graph runs "
                         f"need 0 <= base and base + runs - 1 <= {MAX_ROS_DOMAIN_ID}")
    return domain


def run_in_this_process(run, bag_path=None, recorder=None):
    """Run ``run`` with the in-process closed loop, recording to ``bag_path`` or ``recorder``.

    Parameters
    ----------
    run : RunSpec
    bag_path : Path, optional
        The MCAP file to write.
    recorder : edt_sim_ros.loop.protocol.Recorder, optional
        Instead of a bag (:class:`~edt_sim_ros.analysis.series_recorder.SeriesRecorder`).

    Returns
    -------
    dict
        The run's summary (:func:`edt_sim_ros.closed_loop.run_in_process`).

    Raises
    ------
    InputError, SimulationError
        A bad override, controller or value; a state that turned non-finite.
    """
    scenario = load(run.scenario, run.overrides)
    return run_in_process(scenario, run.controller, duration_s=run.duration_s,
                          control_period_s=run.control_period_s, bag=bag_path,
                          orbits=run.orbits or 1.0, source=run.scenario,
                          until_altitude_m=run.until_altitude_m,
                          record_period_s=run.record_period_s, recorder=recorder)


def graph_command(run, bag_path, edt=None):
    """The ``edt run`` command line of ``run``.

    Parameters
    ----------
    run : RunSpec
    bag_path : str or Path
        The MCAP file the run records.
    edt : str, optional
        The ``edt`` executable; default the installed one of edt_sim_ros (what ``./edt`` runs),
        found through the ament index.

    Returns
    -------
    list of str
    """
    command = [str(edt or resolve_executable("edt_sim_ros", "edt")), "run", run.scenario,
               "--controller", run.controller, "--bag", str(bag_path), "--json",
               "--control-period-s", repr(run.control_period_s),
               "--until-altitude-m", repr(run.until_altitude_m),
               "--record-period-s", repr(run.record_period_s)]
    if run.duration_s is not None:
        command += ["--duration-s", repr(run.duration_s)]
    else:
        command += ["--orbits", repr(run.orbits)]
    for item in run.overrides:
        command += ["--set", item]
    return command


def failure_line(stderr):
    """The line of a failed command's stderr that says why.

    Parameters
    ----------
    stderr : str

    Returns
    -------
    str
        The first ``...: error: ...`` or ``...: run stopped: ...`` line (the sim node's own,
        before ``edt run``'s summary of it), else the last line; "" if there is none.
    """
    lines = [line.strip() for line in stderr.splitlines() if line.strip()]
    causes = [line for line in lines if ": error: " in line or ": run stopped: " in line]
    return causes[0] if causes else (lines[-1] if lines else "")


def run_as_graph(run, bag_path, domain_id):
    """Run ``run`` as ``edt run`` (sim and controller nodes) in ``domain_id``; its summary dict.

    The nodes discover each other on this host only (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST,
    unless the environment sets it), so runs on several machines cannot meet.

    Raises
    ------
    SimulationError
        The command exited with a non-zero status (the message: :func:`failure_line`).
    """
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id))
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    result = subprocess.run(graph_command(run, bag_path), capture_output=True, text=True,
                            env=env, stdin=subprocess.DEVNULL, check=False)
    if result.returncode != 0:
        cause = failure_line(result.stderr)
        raise SimulationError(f"edt run exited with status {result.returncode}"
                              + (f": {cause}" if cause else ""))
    return json.loads(result.stdout.strip().splitlines()[-1])


def _message(error):
    first = str(error).strip().splitlines()
    text = first[0] if first else ""
    if isinstance(error, (InputError, SimulationError)):
        return text or type(error).__name__
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


#: the run's summary values a row carries (how it ended), beside the bag's metrics
SUMMARY_COLUMNS = ("stop_reason", "deorbit_time_s", "orbits_completed")


def base_row(run):
    """The identity columns of a run's row: run, label, controller, grid keys, overrides."""
    return {"run": run.index, "label": run.label, "controller": run.controller,
            **dict(run.grid_values), "overrides": list(run.overrides)}


def failed_row(run, message, wall_time_s=None, bag=None, worker=None):
    """The row of a run that failed with ``message`` (``bag``: what it kept, if anything)."""
    return {**base_row(run), "status": Status.FAILED.value, "error": message,
            "wall_time_s": wall_time_s, "bag": bag, "worker": worker}


def _fresh(path):
    """``path`` with its folder made and an earlier sweep's file of that name removed."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.exists():
        path.unlink()
    return path


def _kept_as_series(run, out_dir):
    """Run ``run`` in this process into a :class:`SeriesRecorder`, write its series file;
    (summary, series).

    Raises
    ------
    InputError, SimulationError
        As :func:`run_in_this_process`; a run that stopped on an error raises it after its
        series (up to the error) is written, as a bag keeps the states up to there.
    """
    recorder = SeriesRecorder()
    path = _fresh(Path(out_dir) / run.series)
    try:
        summary = run_in_this_process(run, recorder=recorder)
    except SimulationError:
        if len(recorder) >= 2:
            write_series(recorder.series({}, str(path)), path)
        raise
    series = recorder.series(summary, str(path))
    write_series(series, path)
    return summary, series


def worker_address():
    """The address of the Dask worker running this task (``tcp://host:port``), None outside one
    (a sweep run in this process)."""
    try:
        from distributed import get_worker
        return get_worker().address
    except (ImportError, ValueError):  # ValueError: not in a worker's task
        return None


def execute_run(run, out_dir, graph=False, ros_domain_id_base=1):
    """Run, record and analyse one run of a sweep; its table row (never raises).

    Parameters
    ----------
    run : RunSpec
        With ``keep`` "series" (in process only, not with ``graph``): no bag, the series file
        ``out_dir / run.series`` instead, and the row's ``bag`` is that file.
    out_dir : str
        The sweep's output folder; the bag goes to ``out_dir / run.bag``.
    graph : bool
        Run through ``edt run`` (separate sim and controller processes) instead of in-process.
    ros_domain_id_base : int
        Graph runs use ROS_DOMAIN_ID ``ros_domain_id_base + run.index``.

    Returns
    -------
    dict
        ``run``, ``label``, ``controller``, the grid's keys, ``overrides``, ``status``
        (:class:`Status` value), ``error`` (None if ok), ``wall_time_s`` (run and analysis, s),
        ``bag``, ``worker`` (:func:`worker_address`), :data:`SUMMARY_COLUMNS` from the run's
        summary, then the metrics of
        :func:`edt_sim_ros.analysis.metrics.metrics` (none if failed; a metric named like one of
        the columns before it is left out).
    """
    row = base_row(run)
    worker = worker_address()
    as_series = run.keep == KEEP_SERIES
    kept = run.series if as_series else run.bag
    start = time.perf_counter()
    try:
        if as_series:
            summary, series = _kept_as_series(run, out_dir)
        else:
            bag_path = _fresh(Path(out_dir) / run.bag)  # not an earlier sweep's bag
            if graph:
                summary = run_as_graph(run, bag_path,
                                       ros_domain_id(ros_domain_id_base, run.index))
            else:
                summary = run_in_this_process(run, bag_path)
            series = load_run(bag_path, with_nodes=False)
        metrics = run_metrics(series)
    except Exception as error:  # any failure is this run's row, not the sweep's end
        return failed_row(run, _message(error), time.perf_counter() - start,
                          kept if (Path(out_dir) / kept).exists() else None, worker)
    row.update(status=Status.OK.value, error=None, wall_time_s=time.perf_counter() - start,
               bag=kept, worker=worker,
               **{key: summary[key] for key in SUMMARY_COLUMNS})
    row.update((key, value) for key, value in metrics.items() if key not in row)
    return row
