"""Sweeps: a grid (or list) of scenario overrides x controllers, run on Dask, into one table.

>>> from edt_sim_ros.sweep import run_sweep                      # doctest: +SKIP
>>> rows = run_sweep("length.yaml", "runs/length", workers=2)     # a local cluster of 2 workers
>>> rows = run_sweep("length.yaml", scheduler="tcp://host:8786")  # an existing cluster

Modules: :mod:`~edt_sim_ros.sweep.spec` (the sweep file's schema and its expansion into runs),
:mod:`~edt_sim_ros.sweep.runner` (one run: record, analyse, row), :mod:`~edt_sim_ros.sweep.execute`
(Dask or serial, the progress line), :mod:`~edt_sim_ros.sweep.table` (CSV), and
:mod:`~edt_sim_ros.sweep.api` (:func:`run_sweep`).
"""

from edt_sim_ros.sweep.api import run_sweep
from edt_sim_ros.sweep.runner import Status, execute_run
from edt_sim_ros.sweep.spec import RunSpec, SweepSpec, expand, load_sweep, sweep_from_dict
from edt_sim_ros.sweep.table import read_table, write_table

__all__ = ["RunSpec", "Status", "SweepSpec", "execute_run", "expand", "load_sweep", "read_table",
           "run_sweep", "sweep_from_dict", "write_table"]
