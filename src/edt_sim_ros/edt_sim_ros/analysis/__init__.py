"""Answers from recorded runs: time series, metrics and figures from a bag's contract topics.

>>> from edt_sim_ros.analysis import load_run, metrics, plot_libration     # doctest: +SKIP
>>> run = load_run("run.mcap")
>>> metrics(run)["libration_amplitude_deg_per_orbit"]
>>> plot_libration([run, load_run("passive.mcap")], "libration.png", labels=["law", "passive"])

Layers: :mod:`~edt_sim_ros.analysis.series` reads a bag (through :class:`edt_sim_ros.bag.BagReader`,
topic names from ``edt_msgs_py.topics``) into plain arrays; :mod:`~edt_sim_ros.analysis.orbits`,
:mod:`~edt_sim_ros.analysis.metrics` and :mod:`~edt_sim_ros.analysis.plots` work on those arrays
only.
"""

from edt_sim_ros.analysis.metrics import METRIC_KEYS, SETTLE_THRESHOLD_DEG, metrics, settle_time_s
from edt_sim_ros.analysis.orbits import OrbitWindows, orbit_angle_rad, orbit_windows
from edt_sim_ros.analysis.plots import (lvlh_offsets_m, metric_label, plot_current, plot_libration,
                                        plot_orbits, plot_shape, plot_sweep_bars)
from edt_sim_ros.analysis.series import OPTIONAL_TOPICS, REQUIRED_TOPICS, RunSeries, load_run


def analyze_bag(path):
    """The metrics of one bag (:func:`metrics` of :func:`load_run`, tether nodes not read).

    Raises
    ------
    InputError
        As :func:`load_run` and :func:`metrics`.
    """
    return metrics(load_run(path, with_nodes=False))


__all__ = [
    "METRIC_KEYS", "OPTIONAL_TOPICS", "OrbitWindows", "REQUIRED_TOPICS", "RunSeries",
    "SETTLE_THRESHOLD_DEG", "analyze_bag", "load_run", "lvlh_offsets_m", "metric_label",
    "metrics", "orbit_angle_rad", "orbit_windows", "plot_current", "plot_libration", "plot_orbits",
    "plot_shape",
    "plot_sweep_bars", "settle_time_s",
]
