"""Figures of runs and sweeps as PNG files (matplotlib's Agg canvas, no pyplot state).

Each function draws one figure, writes it to ``path`` and returns the path. They build a bare
``Figure`` on an Agg canvas, so they are safe in worker processes and threads (no display, no
global pyplot figure list).

* :func:`plot_libration`: libration angle against time, several runs overlaid (paper Figure 12,
  Figure 7).
* :func:`plot_current`: current against time, several runs overlaid (Figure 5).
* :func:`plot_shape`: the tether's shape over an orbit in the centre-of-mass LVLH frame
  (Figures 4, 8, 10).
* :func:`plot_sweep_bars`: one metric of a sweep's runs as bars (Figures 9, 11).
* :func:`plot_orbits`: a long run's orbit records (``/edt/orbit``) against days: the mean
  perigee altitude, the mean current, the largest angle from the vertical.
"""

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from edt_controller_ros.laws.libration import lvlh_axes
from edt_sim_ros.analysis.orbits import orbit_windows
from edt_sim_ros.core.errors import InputError

#: The libration components :func:`plot_libration` can draw: RunSeries attribute, axis label.
LIBRATION_COMPONENTS = {
    "paper": ("paper_rad", "libration angle (deg)"),
    "in_plane": ("in_plane_rad", "in-plane libration, pitch (deg)"),
    "out_of_plane": ("out_of_plane_rad", "out-of-plane libration, roll (deg)"),
}
#: Units of a metric from the suffix of its name: (suffix, what stays of it in words, unit).
_UNIT_SUFFIXES = (("_deg_per_orbit", " per orbit", "deg"), ("_deg", "", "deg"),
                  ("_a", "", "A"), ("_n", "", "N"), ("_s", "", "s"), ("_m", "", "m"),
                  ("_fraction", " fraction", "1"))
DPI = 120


def metric_label(metric):
    """An axis label with units for a metric key: ``current_mean_a`` -> ``current mean (A)``."""
    for suffix, words, unit in _UNIT_SUFFIXES:
        if metric.endswith(suffix):
            return f"{metric[: -len(suffix)].replace('_', ' ')}{words} ({unit})"
    return metric.replace("_", " ")


def _new_figure(width_in=8.0, height_in=4.5):
    figure = Figure(figsize=(width_in, height_in), dpi=DPI, layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def _save(figure, path):
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        figure.savefig(path, format="png")
    except OSError as error:
        raise InputError(f"cannot write the plot {path}: {error.strerror}") from None
    return path


def _labels(runs, labels):
    labels = [Path(r.source).stem for r in runs] if labels is None else list(labels)
    if len(labels) != len(runs):
        raise ValueError(f"{len(labels)} labels for {len(runs)} runs")
    return labels


def plot_libration(runs, path, labels=None, component="paper"):
    """Libration angle against time, one line per run (Figure 12: two runs overlaid).

    Parameters
    ----------
    runs : sequence of RunSeries
    path : str or os.PathLike
        The PNG file to write.
    labels : sequence of str, optional
        Legend entries, one per run (default: the bags' file names).
    component : {"paper", "in_plane", "out_of_plane"}
        Which angle of ``/edt/libration`` (default the paper's).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    InputError
        If ``component`` is unknown or the file cannot be written.
    """
    if component not in LIBRATION_COMPONENTS:
        raise InputError(f"libration component {component!r} is not one of "
                         f"{', '.join(LIBRATION_COMPONENTS)}")
    attribute, ylabel = LIBRATION_COMPONENTS[component]
    figure = _new_figure()
    axes = figure.add_subplot()
    for run, label in zip(runs, _labels(runs, labels)):
        axes.plot(run.t_s - run.t_s[0], np.degrees(getattr(run, attribute)), lw=0.8, label=label)
    axes.set_xlabel("time since the record's start (s)")
    axes.set_ylabel(ylabel)
    axes.grid(True, alpha=0.3)
    axes.legend()
    return _save(figure, path)


def plot_current(runs, path, labels=None):
    """The tether current (``/edt/current``) against time, one line per run (Figure 5).

    Parameters and returns as :func:`plot_libration`.
    """
    figure = _new_figure()
    axes = figure.add_subplot()
    for run, label in zip(runs, _labels(runs, labels)):
        axes.plot(run.t_s - run.t_s[0], run.current_a, lw=0.8, label=label)
    axes.set_xlabel("time since the record's start (s)")
    axes.set_ylabel("tether current (A)")
    axes.grid(True, alpha=0.3)
    axes.legend()
    return _save(figure, path)


def plot_orbits(runs, path, labels=None):
    """The orbit records of each run against days since its first orbit's start: the mean
    perigee altitude (km), the mean current (A) and the largest angle from the vertical (deg)
    of each orbit, one line per run with records (a deorbit's story in three panels).

    Parameters and returns as :func:`plot_libration`.
    """
    figure = _new_figure(8.0, 8.0)
    panels = figure.subplots(3, 1, sharex=True)
    for run, label in zip(runs, _labels(runs, labels)):
        if not run.orbit_records:
            continue
        records = run.orbit_records
        days = np.array([(r.mid_time_s - records[0].t_start_s) / 86400.0 for r in records])
        panels[0].plot(days, [r.perigee_altitude_m / 1e3 for r in records], lw=1.0, label=label)
        panels[1].plot(days, [r.current_mean_a for r in records], lw=1.0, label=label)
        panels[2].plot(days, [r.angle_from_vertical_max_deg for r in records], lw=1.0,
                       label=label)
    for axes, ylabel in zip(panels, ("mean perigee altitude (km)", "mean current (A)",
                                     "angle from the vertical, max (deg)")):
        axes.set_ylabel(ylabel)
        axes.grid(True, alpha=0.3)
    panels[0].legend()
    panels[-1].set_xlabel("time (days)")
    return _save(figure, path)


def lvlh_offsets_m(nodes_eci_m, r_com_eci_m, v_com_eci_mps):
    """Node positions relative to the centre of mass in its LVLH frame, m.

    Parameters
    ----------
    nodes_eci_m : ndarray (n, 3)
        Node positions, m, ECI.
    r_com_eci_m, v_com_eci_mps : ndarray (3,)
        Centre of mass position, m, and velocity, m/s, ECI.

    Returns
    -------
    ndarray (n, 3)
        Columns: radial (along r_hat, up), along-track (a_hat = h_hat x r_hat), orbit normal
        (h_hat) components, m (MODEL.md "Frames and time").
    """
    return (nodes_eci_m - r_com_eci_m) @ np.column_stack(lvlh_axes(r_com_eci_m, v_com_eci_mps))


def plot_shape(run, path, snapshots=8, span_s=None):
    """The tether's shape in the centre-of-mass LVLH frame at several times (Figures 4, 8, 10).

    Left: the nodes' along-track against radial position relative to the centre of mass (the
    axes are scaled independently, so a tilt or a bow of metres shows on a 10 km tether).
    Right: each node's in-plane deflection from the straight line main -> sub-satellite
    (positive toward along-track) against its distance from the main satellite along that line
    (zero for a rigid tether).

    Parameters
    ----------
    run : RunSeries
        With ``nodes_eci_m`` (a bag holding ``/edt/tether/nodes``).
    path : str or os.PathLike
        The PNG file to write.
    snapshots : int
        Number of shapes drawn, evenly spaced in time over ``span_s`` (>= 1).
    span_s : float, optional
        Time span from the record's start the snapshots cover, s (default one orbital period
        from ``/edt/com``, or the whole record if shorter).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    InputError
        If the run has no tether nodes, ``snapshots`` < 1, or the file cannot be written.
    """
    if run.nodes_eci_m is None:
        raise InputError(f"{run.source} has no tether nodes (/edt/tether/nodes): "
                         "no shape to plot")
    if snapshots < 1:
        raise InputError(f"snapshots must be >= 1, got {snapshots}")
    t = run.t_s - run.t_s[0]
    if span_s is None:
        span_s = orbit_windows(run.t_s, run.r_com_eci_m, run.v_com_eci_mps).period_s
    span_s = min(float(span_s), float(t[-1]))
    picks = np.unique(np.searchsorted(t, np.linspace(0.0, span_s, snapshots), side="left"))
    picks = np.minimum(picks, t.size - 1)
    figure = _new_figure(11.0, 4.8)
    shape_axes, bow_axes = figure.subplots(1, 2)
    for i, k in enumerate(picks):
        offsets = lvlh_offsets_m(run.nodes_eci_m[k], run.r_com_eci_m[k], run.v_com_eci_mps[k])
        radial, along = offsets[:, 0], offsets[:, 1]
        label = f"t = {t[k]:.0f} s"
        line, = shape_axes.plot(along, radial, "-", lw=1.0, label=label)
        shape_axes.plot(along[0], radial[0], "o", color="tab:green", ms=4)
        shape_axes.plot(along[-1], radial[-1], "o", color="tab:red", ms=4)
        chord = offsets[-1, :2] - offsets[0, :2]
        length = np.linalg.norm(chord)
        if length > 0.0:
            unit = chord / length
            rel = offsets[:, :2] - offsets[0, :2]
            distance = rel @ unit
            # along the chord's in-plane normal (unit[1], -unit[0]): + toward along-track for a
            # tether hanging below the main satellite
            deflection = rel[:, 0] * unit[1] - rel[:, 1] * unit[0]
            bow_axes.plot(distance / 1e3, deflection, "-", lw=1.0, color=line.get_color(),
                          label=label)
    shape_axes.set_xlabel("along-track offset from the centre of mass (m)")
    shape_axes.set_ylabel("radial offset from the centre of mass (m)")
    shape_axes.set_title("main satellite green, sub-satellite red", fontsize="small")
    shape_axes.grid(True, alpha=0.3)
    bow_axes.set_xlabel("distance from the main satellite along the chord (km)")
    bow_axes.set_ylabel("in-plane deflection from the chord, + along-track (m)")
    bow_axes.grid(True, alpha=0.3)
    bow_axes.legend(fontsize="small")
    return _save(figure, path)


def _rows_list(rows):
    """A list of mappings from a list of dicts or a table with ``to_dict("records")``."""
    if hasattr(rows, "to_dict"):
        return list(rows.to_dict("records"))
    return [dict(row) for row in rows]


def plot_sweep_bars(rows, metric, path, label_key="label", title=None):
    """One metric of a sweep's runs as bars (Figures 9, 11).

    Parameters
    ----------
    rows : sequence of mapping, or a table with ``to_dict("records")`` (e.g. pandas)
        One row per run, holding ``label_key`` and ``metric``. A scalar metric gives one bar per
        row; a per-orbit list (e.g. ``libration_amplitude_deg_per_orbit``) a group of bars per
        row, one per orbit. A row whose value is missing or None (a failed run) gets no bar.
    metric : str
        The key to draw, e.g. ``current_mean_a``; its unit comes from its suffix.
    path : str or os.PathLike
        The PNG file to write.
    label_key : str
        The key holding each bar's label (e.g. "label", "tether.length_m").
    title : str, optional
        The figure's title.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    InputError
        If no row holds ``metric``, or the file cannot be written.
    """
    rows = _rows_list(rows)
    labels = [str(row.get(label_key, i)) for i, row in enumerate(rows)]
    values = [row.get(metric) for row in rows]
    if all(v is None for v in values):
        raise InputError(f"no row of the sweep holds a value of {metric!r}")
    figure = _new_figure()
    axes = figure.add_subplot()
    x = np.arange(len(rows))
    if any(isinstance(v, (list, tuple, np.ndarray)) for v in values):
        lists = [list(v) if isinstance(v, (list, tuple, np.ndarray)) else [] for v in values]
        groups = max(len(v) for v in lists)
        width = 0.8 / max(groups, 1)
        for j in range(groups):
            heights = [v[j] if j < len(v) and v[j] is not None else np.nan for v in lists]
            axes.bar(x - 0.4 + width * (j + 0.5), heights, width, label=f"orbit {j + 1}")
        axes.legend(fontsize="small")
    else:
        heights = [np.nan if v is None else float(v) for v in values]
        bars = axes.bar(x, heights, 0.6)
        axes.bar_label(bars, fmt="%.3g", fontsize="small")
    axes.set_xticks(x, labels, rotation=20 if max(map(len, labels)) > 8 else 0)
    axes.set_xlabel(label_key)
    axes.set_ylabel(metric_label(metric))
    if title:
        axes.set_title(title)
    axes.grid(True, axis="y", alpha=0.3)
    return _save(figure, path)
