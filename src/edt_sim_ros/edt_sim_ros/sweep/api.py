"""``run_sweep``: a sweep file (or spec) to bags, a table and bar charts in one output folder.

The output folder (``runs/NAME`` by default) holds::

    bags/NNN-LABEL-CONTROLLER.mcap   one bag per run (``keep: bag``, the default)
    series/NNN-LABEL-CONTROLLER.npz  or one series file per run (``keep: series``)
    table.csv                        one row per run (encoding: edt_sim_ros.sweep.table)
    plots/METRIC.png                 a bar chart per metric of the sweep's ``plots``
"""

from pathlib import Path

from edt_controller_ros.plugins import is_law_spec
from edt_sim_ros.analysis.plots import plot_sweep_bars
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.launcher import resolve as resolve_executable
from edt_sim_ros.loop.in_process import law_from_spec
from edt_sim_ros.sweep.execute import Progress, run_on_dask, run_serially
from edt_sim_ros.sweep.runner import Status, ros_domain_id
from edt_sim_ros.sweep.spec import KEEP_SERIES, SweepSpec, expand, load_sweep
from edt_sim_ros.sweep.table import write_table

#: the package whose executables are the controllers of graph runs (as ``edt run``)
CONTROLLER_PACKAGE = "edt_controller_ros"
#: where a sweep's folder goes when no output folder is given (relative to the working folder)
DEFAULT_ROOT = Path("runs")
#: ROS_DOMAIN_ID of the first graph run (run i gets base + i)
DEFAULT_ROS_DOMAIN_ID_BASE = 1


def check_runnable(spec, runs, graph, ros_domain_id_base):
    """Fail before starting anything if a controller or a graph run's domain is not possible.

    Raises
    ------
    InputError
        A controller is not a law (a registered name or ``path/to/file.py:ClassName``, loaded
        by the plug-in loader), nor, with ``graph``, an executable of edt_controller_ros; the
        graph runs' ROS_DOMAIN_IDs leave 0 to 232; ``keep: series`` with ``graph``.
    """
    if graph and spec.keep == KEEP_SERIES:
        raise InputError(f"{spec.source}: keep: series runs in process only (a graph run "
                         "records a bag): use keep: bag or leave out --graph")
    for name in spec.controllers:
        try:
            if graph and not is_law_spec(name):
                resolve_executable(CONTROLLER_PACKAGE, name)
            else:
                law_from_spec(name)
        except InputError as error:
            raise InputError(f"{spec.source}: controllers: {error}") from None
    if graph and runs:
        ros_domain_id(ros_domain_id_base, runs[-1].index)


def bar_label_key(spec):
    """The row key that names each bar: the grid point, the controller, or both."""
    if len(spec.controllers) == 1:
        return "label"
    if not spec.grid and not spec.runs:
        return "controller"
    return "run"


def write_plots(spec, rows, plots_dir):
    """A bar chart per metric of ``spec.plots`` with a value in some row; the paths written."""
    key = bar_label_key(spec)
    named = [{**row, "run": f"{row['label']} {row['controller']}"} for row in rows]
    paths = []
    for metric in spec.plots:
        if any(row.get(metric) is not None for row in rows):
            paths.append(plot_sweep_bars(named, metric, Path(plots_dir) / f"{metric}.png",
                                         label_key=key, title=f"sweep {spec.name}"))
    return paths


def output_folder(spec, out_dir=None):
    """The absolute output folder of a sweep: ``out_dir``, or ``runs/<name>`` by default."""
    return Path(out_dir if out_dir is not None else DEFAULT_ROOT / spec.name).resolve()


def run_sweep(sweep, out_dir=None, *, workers=2, scheduler=None, graph=False,
              ros_domain_id_base=DEFAULT_ROS_DOMAIN_ID_BASE, progress=None):
    """Run every run of a sweep, record and analyse each; write the table and the plots.

    Parameters
    ----------
    sweep : SweepSpec or str or Path
        The sweep, or its YAML file.
    out_dir : str or Path, optional
        Output folder; default ``runs/<sweep name>``.  Bags of the same names are replaced.
    workers : int
        Worker processes of the local Dask cluster (one thread each); 0 runs the sweep one run
        after the other in this process, without Dask.  Unused with ``scheduler``.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``) to use instead of a local
        cluster (see :mod:`edt_sim_ros.sweep.execute`).
    graph : bool
        Run each run as ``edt run`` (the ROS graph) instead of the in-process closed loop.
    ros_domain_id_base : int
        Graph run i gets ROS_DOMAIN_ID ``ros_domain_id_base + i``.
    progress : Progress, optional
        The progress line; default one on stderr (shown only if stderr is a terminal).

    Returns
    -------
    list of dict
        One row per run, in the sweep's order (columns:
        :func:`edt_sim_ros.sweep.runner.execute_run`).  A failed run is a row with ``status`` ``failed`` and its ``error``.

    Raises
    ------
    InputError
        A bad sweep file, an unknown controller, a negative ``workers``, ROS_DOMAIN_IDs out of
        range, an output folder that cannot be made.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise InputError(f"workers = {workers!r}: must be a whole number >= 0 (0: in this "
                         "process, without Dask)")
    spec, runs, out = prepare_sweep(sweep, out_dir, graph, ros_domain_id_base)
    progress = progress or Progress(spec.name, len(runs))
    try:
        if scheduler is None and workers == 0:
            rows = run_serially(runs, str(out), graph, ros_domain_id_base, progress)
        else:
            rows = run_on_dask(runs, str(out), graph, ros_domain_id_base, progress,
                               workers=workers, scheduler=scheduler)
    finally:
        progress.close()
    finish_sweep(spec, out, rows)
    return rows


def prepare_sweep(sweep, out_dir=None, graph=False,
                  ros_domain_id_base=DEFAULT_ROS_DOMAIN_ID_BASE):
    """A sweep's spec, its runs and its output folder (made), checked before anything runs
    (:func:`run_sweep`'s first half; parameters and errors as there)."""
    spec = sweep if isinstance(sweep, SweepSpec) else load_sweep(sweep)
    runs = expand(spec)
    check_runnable(spec, runs, graph, ros_domain_id_base)
    out = output_folder(spec, out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InputError(f"cannot create the output folder {out}: {error.strerror}") from None
    return spec, runs, out


def finish_sweep(spec, out, rows):
    """Write a sweep's table and plots into ``out`` from its rows (:func:`run_sweep`'s end)."""
    write_table(rows, out / "table.csv", [axis.key for axis in spec.grid])
    write_plots(spec, [row for row in rows if row["status"] == Status.OK.value], out / "plots")
