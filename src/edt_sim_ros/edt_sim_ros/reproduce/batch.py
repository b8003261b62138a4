"""The reproduction's runs as one batch of tasks on one Dask cluster, the longest first.

Every run of every sweep of the sections (:mod:`~edt_sim_ros.reproduce.studies`) and every run
of the price section (:func:`~edt_sim_ros.reproduce.price.study_row`) is one task, and all are
submitted at once: the workers stay busy until the last task, instead of waiting at the end of
each sweep for its slowest run while the other worker idles, and the price section's runs share
the workers instead of running one after the other in the main process afterwards.  The tasks go
longest first (Dask priority: :func:`cost`), the longest-processing-time order, whose makespan on
m workers is within 4/3 - 1/(3m) of the best.  With ``workers`` 0 and no scheduler the same tasks
run one after the other in this process.  Each sweep's table and plots are written when all its
rows are in (:func:`~edt_sim_ros.sweep.api.finish_sweep`), the price rows in the study's order.
"""

import time
from pathlib import Path
from typing import NamedTuple

from edt_sim_ros.reproduce.price import study_row, study_runs, study_scenario, write_price
from edt_sim_ros.reproduce.studies import sweeps
from edt_sim_ros.scenarios import load
from edt_sim_ros.sweep.api import DEFAULT_ROS_DOMAIN_ID_BASE, finish_sweep, prepare_sweep
from edt_sim_ros.sweep.execute import Progress, dask_client, task_row, wait_all
from edt_sim_ros.sweep.runner import Status, execute_run
from edt_sim_ros.sweep.spec import sweep_from_dict

#: the reference orbit's period, s (MODEL.md "Reference figures"): a run given in orbits
#: costs about this much simulated time per orbit
_PERIOD_S = 5612.0
#: cost of a simulated second of the ANCF with RK4 against the generalized-alpha ANCF or the
#: dumbbell, measured on one of each (six orbits of Case 1, energy_rate: 1.3 against 0.5-0.6
#: s of CPU per orbit)
_ANCF_RK4_FACTOR = 2.0


def cost(scenario, duration_s):
    """The estimated cost of a run, for ordering only: simulated seconds, doubled for the ANCF
    integrated by RK4."""
    rk4_ancf = scenario.model == "ancf" and scenario.integrator.method == "rk4"
    return duration_s * (_ANCF_RK4_FACTOR if rk4_ancf else 1.0)


class _Task(NamedTuple):
    function: object  # run in a worker: execute_run or study_row
    args: tuple
    cost: float
    kind: str  # "sweep" or "price"
    where: object  # (sweep name, index in its runs) or the index in the price rows


class Timing(NamedTuple):
    """What the batch cost: wall clock, s, and CPU time of the processes that ran the tasks, s
    (the workers' from the first task submitted to the last done, or this process's)."""

    wall_s: float
    cpu_s: object
    tasks: int


def _sweep_tasks(sections, run_root, quick):
    """The sweeps (name -> (spec, runs, out)) and their tasks."""
    prepared, tasks = {}, []
    for section in sections:
        for name, tree in sweeps(section, quick):
            spec = sweep_from_dict(tree, source=f"reproduce {section} {name}")
            spec, runs, out = prepare_sweep(spec, Path(run_root) / name)
            prepared[name] = (spec, runs, out)
            for position, run in enumerate(runs):
                duration_s = run.duration_s or run.orbits * _PERIOD_S
                tasks.append(_Task(execute_run, (run, str(out), False, DEFAULT_ROS_DOMAIN_ID_BASE),
                                   cost(load(run.scenario, run.overrides), duration_s), "sweep",
                                   (name, position)))
    return prepared, tasks


def _price_tasks(quick):
    tasks = []
    for index, (case, model, law, params, duration_s, overrides) in enumerate(study_runs(quick)):
        tasks.append(_Task(study_row, (case, model, law, params, duration_s, overrides),
                           cost(study_scenario(case, model, overrides), duration_s), "price",
                           index))
    return tasks


def _cpu_s(client):
    """CPU time the cluster's worker processes have used so far, s."""
    return float(sum(client.run(time.process_time).values()))


def run_batch(sections, run_root, workers=2, scheduler=None, quick=False, stream=None):
    """Run every task of ``sections``; (``{sweep name: (rows, out_dir)}``, price rows or None,
    :class:`Timing`).

    Parameters
    ----------
    sections : sequence of str
    run_root : str or Path
        The sweeps' folders and ``price/rows.jsonl`` go here.
    workers : int
        Local Dask workers; 0 (and no ``scheduler``): in this process, one task after another.
    scheduler : str, optional
        A running Dask scheduler's address instead of a local cluster.
    quick : bool
        The smoke-test runs.
    stream : file, optional
        Where the progress line goes (only if a terminal; default stderr).
    """
    start = time.perf_counter()
    prepared, tasks = _sweep_tasks(sections, run_root, quick)
    if "price" in sections:
        tasks += _price_tasks(quick)
    rows = {name: [None] * len(runs) for name, (_, runs, _) in prepared.items()}
    price = [None] * sum(t.kind == "price" for t in tasks)
    progress = Progress("reproduce", len(tasks), stream)

    def keep(task, row):
        if task.kind == "sweep":
            name, position = task.where
            rows[name][position] = row
            progress.record(row)
        else:
            price[task.where] = row
            progress.record({"status": Status.FAILED.value if row["error"] else
                             Status.OK.value})

    order = sorted(tasks, key=lambda t: -t.cost)  # stable: equal costs in submission order
    cpu_s = None
    try:
        if scheduler is None and workers == 0:
            cpu_start = time.process_time()
            for task in order:
                progress.show(1)
                keep(task, task.function(*task.args))
            cpu_s = time.process_time() - cpu_start
        else:
            with dask_client(workers, scheduler) as client:
                cpu_start = _cpu_s(client)
                futures = [client.submit(task.function, *task.args, pure=False,
                                         priority=len(order) - rank)
                           for rank, task in enumerate(order)]

                def done(index, future):
                    task = order[index]
                    if task.kind == "sweep":  # a task that died is a failed row
                        keep(task, task_row(future, task.args[0]))
                    else:
                        keep(task, future.result())

                wait_all(client, futures, done, progress.show)
                cpu_s = _cpu_s(client) - cpu_start
    finally:
        progress.close()
    done_sweeps = {}
    for name, (spec, _, out) in prepared.items():
        finish_sweep(spec, out, rows[name])
        done_sweeps[name] = (rows[name], out.resolve())
    if "price" in sections:
        write_price(run_root, price)
    return done_sweeps, (price if "price" in sections else None), Timing(
        time.perf_counter() - start, cpu_s, len(tasks))
