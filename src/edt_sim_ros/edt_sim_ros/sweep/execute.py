"""Running a sweep's runs: on a Dask cluster (local or existing), or one by one in this process.

Local cluster (the default): ``distributed.LocalCluster`` with ``workers`` worker processes of
one thread each and no dashboard, closed at the end.  Existing cluster: ``scheduler`` is its
address (``tcp://host:8786``); start it on the machines with, in a checkout of this repository::

    . tools/env.sh                     # on every machine: .venv, the ROS overlay, numba cache
    dask scheduler                     # on one machine; it prints tcp://HOST:8786
    dask worker tcp://HOST:8786 --nworkers 4 --nthreads 1    # on each worker machine

The workers import ``edt_sim_ros`` from their own environment, so each machine needs the same
checkout built (``make build``); a scenario given as a path and the output folder must be the
same path on every machine (a shared file system), since the workers read the scenario and write
the bags there.  Shipped scenarios are found through each worker's own ament index.
"""

import contextlib
import uuid

from edt_sim_ros.progress import StatusLine
from edt_sim_ros.sweep.runner import Status, execute_run, failed_row


class Progress:
    """The line ``sweep NAME: D/N done, R running, F failed`` on stderr, if it is a terminal.

    Parameters
    ----------
    name : str
        The sweep's name.
    total : int
        Number of runs.
    stream : file, optional
        Where the line goes (default stderr); nothing is written unless ``stream.isatty()``.
    """

    def __init__(self, name, total, stream=None):
        self._line = StatusLine(stream, min_interval_s=0.0)
        self._name = name
        self._total = total
        self.done = 0
        self.failed = 0

    def record(self, row):
        """Count one finished run."""
        self.done += 1
        self.failed += row["status"] != Status.OK.value

    def text(self, running):
        """The line's text with ``running`` runs in progress."""
        return (f"sweep {self._name}: {self.done}/{self._total} done, {running} running, "
                f"{self.failed} failed")

    def show(self, running):
        """Redraw the line with ``running`` runs in progress (if it changed)."""
        self._line.show(self.text(running))

    def close(self):
        """End the line."""
        self._line.close()


def run_serially(runs, out_dir, graph, ros_domain_id_base, progress):
    """The rows of ``runs``, one after the other in this process (parameters: :func:`run_on_dask`).
    """
    rows = []
    for run in runs:
        progress.show(1)
        rows.append(execute_run(run, out_dir, graph, ros_domain_id_base))
        progress.record(rows[-1])
    progress.show(0)
    return rows


@contextlib.contextmanager
def dask_client(workers=2, scheduler=None):
    """A Dask client: of a new local cluster of ``workers`` processes of one thread each (no
    dashboard), or of the running scheduler at ``scheduler``; closed (the cluster too) at the
    end."""
    from distributed import Client, LocalCluster

    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def submit_runs(client, runs, out_dir, graph, ros_domain_id_base, priority=0):
    """``runs`` as tasks of ``client`` (:func:`execute_run`); their futures, in order.

    ``priority``: Dask's (higher first; among equals, the first submitted first).
    """
    tag = uuid.uuid4().hex[:12]  # task keys unique on a shared scheduler
    return [client.submit(execute_run, run, out_dir, graph, ros_domain_id_base, pure=False,
                          key=f"edt-sweep-{tag}-run-{run.index}", priority=priority)
            for run in runs]


def wait_all(client, futures, done, show=None, poll_s=0.5):
    """Wait for every future; ``done(index, future)`` as each finishes, ``show(running)`` (how
    many are on a worker) every ``poll_s`` s."""
    from distributed import wait

    pending = set(range(len(futures)))
    while pending:
        try:
            wait([futures[i] for i in pending], timeout=poll_s, return_when="FIRST_COMPLETED")
        except TimeoutError:
            pass
        for index in sorted(i for i in pending if futures[i].done()):
            pending.discard(index)
            done(index, futures[index])
        if show is not None:
            show(_running(client, [futures[i] for i in pending]))


def run_on_dask(runs, out_dir, graph, ros_domain_id_base, progress, workers=2, scheduler=None,
                poll_s=0.5):
    """The rows of ``runs`` (in their order), run as tasks of a Dask cluster.

    Parameters
    ----------
    runs : list of RunSpec
    out_dir : str
        Absolute output folder (the workers write the bags there).
    graph : bool
    ros_domain_id_base : int
    progress : Progress
    workers : int
        Worker processes of the local cluster (one thread each); unused with ``scheduler``.
    scheduler : str, optional
        Address of an existing scheduler; None starts a local cluster.
    poll_s : float
        How often the progress line is refreshed, s.

    Returns
    -------
    list of dict
        A task that failed outside :func:`execute_run` (e.g. a worker that died) gives a failed
        row too.
    """
    with dask_client(workers, scheduler) as client:
        futures = submit_runs(client, runs, out_dir, graph, ros_domain_id_base)
        rows = [None] * len(runs)

        def done(index, future):
            rows[index] = task_row(future, runs[index])
            progress.record(rows[index])

        wait_all(client, futures, done, progress.show, poll_s)
        return rows


def task_row(future, run):
    """The row of a finished :func:`execute_run` task of ``run``."""
    try:
        return future.result()
    except Exception as error:  # the task itself failed (worker died, pickling): a failed row
        return failed_row(run, f"{type(error).__name__}: {error}")


def _running(client, futures):
    """How many of ``futures`` are on a worker now (capped by the cluster's threads)."""
    if not futures:
        return 0
    keys = {future.key for future in futures}
    processing = sum(1 for tasks in client.processing().values() for key in tasks if key in keys)
    return min(processing, sum(client.nthreads().values()))
