"""Run the reproduction's sweeps and write ``reproduction/REPORT.md`` with figures and tables.

The runs' series stay under the run folder (``runs/reproduce/<sweep>/series/``, not committed);
the report, its figures (PNG) and the sweeps' tables (CSV) go to the report folder, which is
committed so that a reader sees the results without running anything.
"""

import datetime
import json
import math
import os
import platform
import shutil
import time
from pathlib import Path

from edt_sim_ros.analysis import plot_current, plot_libration, plot_shape, plot_sweep_bars
from edt_sim_ros.reproduce.claims import (TUMBLE_DEG, Results, bounded_readings,
                                          equilibrium_tilt, judge, readings_summary)
from edt_sim_ros.reproduce.batch import run_batch
from edt_sim_ros.reproduce.price import plot_price, price_markdown, read_price
from edt_sim_ros.reproduce.studies import (CAPTURE_READING, CASES, READINGS, SECTIONS, laws,
                                           sweeps)
from edt_sim_ros.scenarios import load
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.sweep.table import read_table

DEFAULT_RUN_ROOT = Path("runs") / "reproduce"
DEFAULT_REPORT_DIR = Path("reproduction")


def read_studies(sections, run_root, quick):
    """The sweeps of ``sections`` as an earlier reproduction left them in ``run_root`` (their
    tables); ``{name: (rows, out_dir)}``.

    Raises
    ------
    InputError
        If a sweep's table is missing.
    """
    done = {}
    for section in sections:
        for name, _ in sweeps(section, quick):
            out_dir = Path(run_root) / name
            if not (out_dir / "table.csv").is_file():
                raise InputError(f"{out_dir / 'table.csv'} is missing: run the reproduction "
                                 "without --report-only first")
            done[name] = (read_table(out_dir / "table.csv"), out_dir.resolve())
    return done


# --- figures ----------------------------------------------------------------------------------
def _figures(results, figure_dir):
    """Write the figures the data allows; ``{key: relative path}``."""
    figure_dir.mkdir(parents=True, exist_ok=True)
    made = {}

    def keep(key, path):
        made[key] = f"figures/{Path(path).name}"

    if results.has("s41_models"):
        rows = [r for r in results.rows("s41_models") if r["status"] == "ok"]
        series = [results.series("s41_models", r) for r in rows]
        labels = [r["label"] for r in rows]
        ancf = [s for s, r in zip(series, rows) if r["label"] == "ancf"]
        if ancf and ancf[0].nodes_eci_m is not None:
            keep("fig4", plot_shape(ancf[0], figure_dir / "fig4_shape_ancf.png"))
        keep("fig5", plot_current(series[:2], figure_dir / "fig5_current.png", labels[:2]))
        keep("fig7", plot_libration(series, figure_dir / "fig7_libration_in_plane.png", labels,
                                    component="in_plane"))
    if results.has("s42_length"):
        rows = [r for r in results.rows("s42_length") if r["status"] == "ok"]
        for metric in ("current_mean_a", "force_mean_n"):
            keep(f"fig9_{metric}", plot_sweep_bars(rows, metric,
                                                   figure_dir / f"fig9_{metric}.png",
                                                   label_key="tether.length_m",
                                                   title="tether length (m)"))
    if results.has("s42_diameter"):
        rows = [r for r in results.rows("s42_diameter") if r["status"] == "ok"]
        ancf = [r for r in rows if r["model"] == "ancf"]
        keep("fig11", plot_sweep_bars(ancf, "current_mean_a", figure_dir / "fig11_current.png",
                                      label_key="tether.diameter_m",
                                      title="ANCF, tether diameter (m)"))
        pair = [r for r in rows if r["tether.diameter_m"] == 0.0015]
        if len(pair) == 2:
            keep("fig11_series", plot_current(
                [results.series("s42_diameter", r) for r in pair],
                figure_dir / "fig11_current_1p5mm.png", [f"{r['model']}, d = 1.5 mm" for r in pair]))
    for case in CASES:
        name = f"s43_{case}_laws"
        if not results.has(name):
            continue
        rows = [r for r in results.rows(name) if r["status"] == "ok"
                and r["controller"] in ("passive", "on_off", "energy_rate")]
        if rows:
            keep(f"fig12_{case}", plot_libration(
                [results.series(name, r) for r in rows], figure_dir / f"fig12_{case}.png",
                [r["controller"] for r in rows]))
    return made


# --- markdown ---------------------------------------------------------------------------------
def _cell(value, digits=3):
    """A table cell: ``digits`` decimals from 1 to 1e4, ``digits`` significant figures below 1
    (0.0015 stays 0.0015, not 0.002) and from 1e4; whole numbers without decimals."""
    if value is None:
        return "-"
    if isinstance(value, float):
        if value.is_integer() and abs(value) < 1e9:
            return str(int(value))
        return f"{value:.{digits}g}" if abs(value) >= 1e4 or abs(value) < 1 else \
            f"{value:.{digits}f}"
    if isinstance(value, list):
        return "[" + ", ".join(_cell(v, 2) for v in value) + "]"
    return str(value)


def _table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c).replace("|", "/") for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _sweep_table(results, name, columns):
    rows = results.rows(name)
    body = [[_cell(r.get(c)) if r.get("status") == "ok" or c in ("label", "controller", "status",
                                                                   "error") else "-"
             for c in columns] for r in rows]
    return _table(columns, body)


def _laws_section(results):
    out = []
    for case in CASES:
        name = f"s43_{case}_laws"
        if not results.has(name):
            continue
        out.append(f"\n**{case}** (capture at the main satellite, inertial speed):\n")
        out.append(_sweep_table(results, name, [
            "controller", "angle_from_vertical_max_deg_per_orbit", "libration_energy_per_orbit",
            "libration_oscillation_deg_per_orbit", "settle_time_s", "switch_on_fraction",
            "semi_major_axis_change_m", "deorbit_rate_m_per_orbit", "current_mean_a",
            "status"]))
    return "\n".join(out)


def _tilt_section(results):
    rows = []
    for case in CASES:
        name = f"s43_{case}_laws"
        if not results.has(name):
            continue
        row = results.row(name, controller="always_on")
        if row is None:
            continue
        tilt = equilibrium_tilt(results, name, row, load(case, list(row["overrides"])))
        if tilt is None:
            continue
        periods = ", ".join(f"{p:.0f}" for p in tilt.moment_periods_s)
        rows.append([case, _cell(tilt.predicted_deg), _cell(tilt.measured_deg),
                     _cell(2 * abs(tilt.predicted_deg)), _cell(row["libration_amplitude_max_deg"]),
                     _cell(100 * tilt.moment_variation, 2), periods])
    if not rows:
        return ""
    return ("\n**Why the current tilts and shakes the tether.** The Lorentz moment about the centre "
            "of mass is one-signed (drag), so while the current flows the pitch equilibrium moves "
            "to theta_eq, sin 2 theta_eq = 2 Q / (3 I n^2) (MODEL.md; Q the mean in-plane moment, "
            "I the inertia about the centre of mass). Closing the switch on a tether near the "
            "vertical is a step load: it oscillates about theta_eq with an amplitude about "
            "|theta_eq|, so its angle reaches about twice |theta_eq|; the moment also varies along the "
            "orbit (the field co-rotates with the Earth: the orbit meets it with the synodic "
            "period ~6000 s and its harmonics, one of them near the pitch period sqrt(3) n, "
            "2 pi / (sqrt(3) n) ~ 3240 s), which beats with the free oscillation. Always-on:\n\n"
            + _table(["case", "theta_eq (deg)", "mean in-plane angle (deg)",
                      "twice theta_eq, absolute (deg)", "largest angle (deg)",
                      "std Q / mean Q (%)", "strongest periods of Q (s)"], rows))


def _readings_section(results):
    summary = readings_summary(results)
    if not summary:
        return ""
    keys = [(n, f) for n in READINGS["capture.node"] for f in READINGS["capture.speed_frame"]]
    body = [[case] + [_cell(summary[case].get(k)) for k in keys] for case in summary]
    return _table(["case"] + [f"{n} / {f}" for n, f in keys], body)


def _readings_verdict(results):
    summary = readings_summary(results)
    if not summary:
        return ""
    bounded = bounded_readings(summary)
    names = ", ".join(f"{n} / {f}" for n, f in bounded) or "none"
    return (f"Readings that stay below {TUMBLE_DEG:g} deg in every case: {names}.  A capture at "
            "the 50 kg sub-satellite gives it tens of m/s (half of the debris's ~170 m/s "
            "relative speed), against the ~19 m/s (sqrt(3) n L) a dumbbell survives; a speed "
            "relative to the node adds 7.8 km/s.  The law comparison runs under: "
            f"{', '.join(CAPTURE_READING)}.")


def _machine():
    return (f"{platform.node() or 'this machine'}: {platform.system()} {platform.machine()}, "
            f"{os.cpu_count()} CPUs, Python {platform.python_version()}")


def write_report(results, claims, report_dir, command, wall_s, sections, quick, price=None):
    """Write REPORT.md, figures/ and tables/ into ``report_dir``; returns the report's path.

    ``price``: the rows of the price section (:func:`~edt_sim_ros.reproduce.price.study_row`),
    or None when it was not run.
    """
    report_dir = Path(report_dir)
    for stale in ("figures", "tables"):  # the report shows this reproduction's sections only
        shutil.rmtree(report_dir / stale, ignore_errors=True)
    figures = _figures(results, report_dir / "figures")
    tables = report_dir / "tables"
    tables.mkdir(parents=True, exist_ok=True)
    for name, (_, out_dir) in results.sweeps.items():
        shutil.copyfile(Path(out_dir) / "table.csv", tables / f"{name}.csv")

    def figure(key, caption):
        return f"\n![{caption}]({figures[key]})\n" if key in figures else ""

    claim_rows = [[c.number, c.claim, c.figure, c.ours, f"**{c.verdict.value}**", c.why]
                  for c in claims]
    text = [
        "# The paper's studies, reproduced",
        "",
        "Jang et al., *Dynamic Behavior and Libration Control of an Electrodynamic Tether System "
        "for Space Debris Capture*, Appl. Sci. 2025, 15, 1844, Section 4.",
        "",
        f"- command: {command}" + (" (**quick smoke run: not results**)" if quick else ""),
        f"- sections: {', '.join(sections)}",
        f"- machine: {_machine()}",
        f"- wall time of the whole reproduction: {wall_s:.0f} s",
        f"- written: {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC",
        "- numerical settings: the scenario defaults (ANCF N = 20, automatic RK4 step, 40 OML "
        "steps, linearised field) except the Lorentz force's update period of 1 s (README "
        "'Convergence': 0.001 % in amplitude, 0.002 % in mean current); 1 s control period, "
        "the in-process closed loop (the same loop as the ROS graph, bit for bit).",
        "",
        "## Claims",
        "",
        _table(["#", "claim", "figure", "our numbers", "verdict", "why"], claim_rows),
    ]
    if results.has("s41_models"):
        text += ["", "## 4.1 ANCF against the dumbbell (reference system, one orbit, current on)",
                 "", _sweep_table(results, "s41_models", [
                     "label", "current_mean_a", "force_mean_n", "libration_amplitude_max_deg",
                     "semi_major_axis_change_m", "status"]),
                 figure("fig4", "Figure 4: the tether's shape over the orbit"),
                 figure("fig5", "Figure 5: current"),
                 figure("fig7", "Figure 7: in-plane libration")]
    if results.has("s42_length") or results.has("s42_diameter"):
        text += ["", "## 4.2 Tether length and diameter (one orbit, current on)", ""]
        if results.has("s42_length"):
            text += [_sweep_table(results, "s42_length", [
                "tether.length_m", "current_mean_a", "force_mean_n", "status"]),
                figure("fig9_current_mean_a", "Figure 9: current against length"),
                figure("fig9_force_mean_n", "Figure 9: force against length")]
        if results.has("s42_diameter"):
            text += ["", _sweep_table(results, "s42_diameter", [
                "model", "tether.diameter_m", "current_mean_a", "force_mean_n", "status"]),
                figure("fig11", "Figure 11: current against diameter"),
                figure("fig11_series", "Figure 11: current at 1.5 mm, ANCF and dumbbell")]
    if any(results.has(f"s43_{c}_readings") or results.has(f"s43_{c}_laws") for c in CASES):
        text += ["", "## 4.3 Debris capture and libration control", "",
                 "Which reading of the capture? Largest libration angle over three orbits, "
                 "uncontrolled, dumbbell (180 deg: the tether tumbles):", "",
                 _readings_section(results), "", _readings_verdict(results),
                 "", "### Laws side by side (ANCF, six orbits of the initial period)", "",
                 "Per-orbit lists hold complete orbits of the centre of mass after the capture "
                 "(the capture lengthens the orbit, so the sixth is partial). Judge a law by the "
                 "angle from the vertical and the libration energy H about the vertical "
                 "(1/s^2, MODEL.md); the oscillation (half the in-plane angle's peak-to-peak "
                 "in each orbit) also falls when a law only parks the tether at a tilt. The "
                 "semi-major axis change is osculating, from the first to the last complete "
                 "orbit.",
                 f"Laws: {', '.join(laws())}. libration_damper is energy_rate with its default "
                 "options: the two decide the same at every state (tests/test_energy_rate.py), "
                 "so it is not repeated; the price section below runs both.",
                 _laws_section(results), _tilt_section(results)]
        text += [figure(f"fig12_{c}", f"Figure 12: {c}") for c in CASES]
    if price is not None:
        (report_dir / "figures").mkdir(parents=True, exist_ok=True)
        plot_price(price, report_dir / "figures" / "price_of_a_quiet_tether.png")
        text += [price_markdown(price, "figures/price_of_a_quiet_tether.png")]
    path = report_dir / "REPORT.md"
    path.write_text("\n".join(text) + "\n")
    return path


#: in run_root: the command, the wall time shown in the report (for --report-only) and the wall
#: and CPU time of the runs and of the report
RUN_FILE = "run.json"


def reproduce(sections=SECTIONS, run_root=DEFAULT_RUN_ROOT, report_dir=DEFAULT_REPORT_DIR,
              workers=2, scheduler=None, quick=False, command="./edt reproduce", progress=None,
              report_only=False):
    """Run the studies of ``sections`` and write the report; returns (report path, claims).

    Parameters
    ----------
    sections : sequence of str
        Of :data:`~edt_sim_ros.reproduce.studies.SECTIONS`.
    run_root, report_dir : str or Path
        Where the sweeps' tables and series go, and where the report goes.
    workers : int
        Local Dask workers (0: one run after the other in this process).
    scheduler : str, optional
        Address of a running Dask scheduler instead of a local cluster.
    quick : bool
        Very short runs of a coarse tether: a smoke test of the pipeline, marked in the report.
    command : str
        The command line shown in the report.
    progress : file, optional
        Where the progress line goes (only if it is a terminal; default stderr).
    report_only : bool
        Do not run: judge and write the report from the tables and series an earlier run left in
        ``run_root`` (the wall time shown is that run's).
    """
    start = time.perf_counter()
    run_file = Path(run_root) / RUN_FILE
    if report_only:
        results = Results(read_studies(sections, run_root, quick))
        price = read_price(run_root) if "price" in sections else None
        run = json.loads(run_file.read_text()) if run_file.is_file() else {}
        run_command = run.get("command", "unknown")
        shown = f"`{run_command}` (this report rewritten from its runs by `{command}`)"
        wall_s = run.get("wall_time_s", math.nan)
    else:
        Path(run_root).mkdir(parents=True, exist_ok=True)
        studies, price, runs = run_batch(sections, run_root, workers, scheduler, quick, progress)
        results = Results(studies)
        shown = f"`{command}`"
    report_start = time.perf_counter(), time.process_time()
    claims = judge(results)
    if not report_only:
        wall_s = time.perf_counter() - start  # the runs, the claims (before the figures)
    path = write_report(results, claims, report_dir, shown, wall_s, sections, quick, price)
    if not report_only:
        timing = {"runs": {"wall_s": runs.wall_s, "cpu_s": runs.cpu_s, "tasks": runs.tasks},
                  "report": {"wall_s": time.perf_counter() - report_start[0],
                             "cpu_s": time.process_time() - report_start[1]}}
        run_file.write_text(json.dumps({"command": command, "wall_time_s": wall_s,
                                        "workers": workers, **timing}))
    return path, claims


__all__ = ["DEFAULT_REPORT_DIR", "DEFAULT_RUN_ROOT", "RUN_FILE", "reproduce", "write_report"]
