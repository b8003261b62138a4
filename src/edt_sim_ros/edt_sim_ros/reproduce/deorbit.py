"""Deorbit from 450 to 250 km in a real environment, against the orbit-averaged model (issue 18).

A section of the reproduction beyond the paper, run on its own (``./edt reproduce --section
deorbit``; it writes ``reproduction/DEORBIT.md``, not REPORT.md). Case 1 captured at the main
satellite (the sub-satellite's capture tumbles the dumbbell), the shipped
``deorbit2027`` setting (IGRF-14, IRI-2020, NRLMSIS 2.1, J2, epoch 2027-03-01) at F10.7 = 70
and 180 sfu and inclinations 0 and 51.6 deg; always-on, the damping law libration_modulator
(gain 5, base fraction 0.1, roll weight 10: ``make demo``'s setting) and the current off; the
dumbbell (the ANCF's deorbit does not fit the time today). Each run is the in-process closed
loop (:class:`~edt_sim_ros.loop.protocol.ClosedLoop`, the same loop as the ROS graph) with its
per-orbit records (:mod:`edt_sim_ros.core.orbit_record`) and its stop at a mean perigee of
250 km; the runs are tasks of a Dask cluster (``workers`` local processes, or a scheduler).

Every run is checked against :mod:`edt_sim_ros.analysis.averaged_deorbit` (the Gauss equation of
a circular orbit under the orbit- and day-averaged force of a vertical rigid tether), started
from the run's first orbit (its mean semi-major axis, at its middle, with the run's RAAN) with
the run's mean switch fraction: a run that reaches 250 km by its deorbit time, one that does not
(the law and the current off: months to years) by the altitude it lost over its horizon.
"""

import json
import math
import time
from pathlib import Path
from typing import NamedTuple

import numpy as np

from edt_sim_ros.analysis import averaged_deorbit as ad
from edt_sim_ros.core.errors import InputError, SimulationError
from edt_sim_ros.core.orbit_record import ORBIT_FIELDS

DAY_S = 86400.0
SCENARIO = "deorbit2027"
#: the study's reading of Case 1 and its model
SETTINGS = ("capture.node=main", "model=dumbbell")
STOP_ALTITUDE_M = 250e3
F107_SFU = (70.0, 180.0)
INCLINATIONS_DEG = (0.0, 51.6)
#: the law of the damping runs and its setting (``make demo``)
DAMPING_LAW = ("libration_modulator", {"gain": 5.0, "base_fraction": 0.1, "roll_weight": 10.0})
#: how far the averaged model's time or altitude drop may be from the run's
TOLERANCE = 0.10
#: the averaged model's altitude grid, m (a - R_E; 10 km steps)
TABLE_ALTITUDES_M = np.arange(240e3, 461e3, 10e3)
ROWS_FILE = "rows.jsonl"  #: in ``run_root/deorbit/``, one run a line
REPORT_FILE = "DEORBIT.md"
FIGURE_DIR = "deorbit"  #: the section's figures, in the report folder


class Switching(NamedTuple):
    """How the current is switched in a run."""

    name: str  #: the report's name
    law: str  #: a registered law
    params: dict  #: its parameters
    control_period_s: float  #: time between two commands, s
    horizon_s: float  #: longest simulated time, s (the stop at 250 km may come first)


#: Horizons: what fits the time on this machine, shared with other sessions (load 12-23 on
#: 2 cores on 2026-12-18, the workers getting ~10 % of a core each). Always-on over 25 days:
#: the equatorial runs reach 250 km (the averaged model: 12 and 18 days), the inclined ones do
#: not (34 and 74 days) and are judged by their altitude drop; the damping law and the current
#: off over 2 days, 30 orbits (the averaged model: months to years at the law's duty, years
#: without current). A constant law is asked every 60 s (its answer does not change; ~0.25 s
#: of CPU per orbit against ~0.75 s at 10 s); the damping law every 10 s (issue 18's control
#: period; the pitch period is ~3,240 s).
ALWAYS_ON_HORIZON_S = 25 * DAY_S
HORIZON_S = 2 * DAY_S
SWITCHINGS = (
    Switching("always-on", "always_on", {}, 60.0, ALWAYS_ON_HORIZON_S),
    Switching("damping law", DAMPING_LAW[0], DAMPING_LAW[1], 10.0, HORIZON_S),
    Switching("current off", "passive", {}, 60.0, HORIZON_S),
)
#: the horizon of a quick run, s (a little over two orbits: two records)
QUICK_HORIZON_S = 12500.0


class DeorbitRun(NamedTuple):
    """One run of the study."""

    label: str
    switching: Switching
    f107_sfu: float
    inclination_deg: float
    overrides: tuple  #: the scenario's overrides


def study_runs(quick=False):
    """The runs: every switching at every F10.7 and inclination (``quick``: always-on and the
    damping law at F10.7 = 70, equatorial, over :data:`QUICK_HORIZON_S`: a smoke test)."""
    runs = []
    for switching in SWITCHINGS:
        for f107 in F107_SFU:
            for inclination in INCLINATIONS_DEG:
                overrides = (*SETTINGS, f"environment.f107_sfu={f107!r}",
                             f"environment.f107a_sfu={f107!r}",
                             f"orbit.inclination_rad={math.radians(inclination)!r}")
                label = f"{switching.name}, F10.7 {f107:g}, i {inclination:g} deg"
                runs.append(DeorbitRun(label, switching, f107, inclination, overrides))
    if quick:
        return [run._replace(switching=run.switching._replace(horizon_s=QUICK_HORIZON_S))
                for run in runs[:1] + runs[4:5]]
    return runs


def run_one(run):
    """Run one deorbit in this process; a JSON-ready row (never raises: a failure is the row's
    ``error``).

    Returns
    -------
    dict
        ``label``, ``switching``, ``f107_sfu``, ``inclination_deg``, ``overrides``,
        ``error`` (None if it ran), ``wall_time_s``, ``summary`` (the loop's), ``records``
        (one list of :data:`ORBIT_FIELDS` values per orbit).
    """
    from edt_controller_ros.laws import LAWS
    from edt_sim_ros.core.simulation import Simulation
    from edt_sim_ros.loop.in_process import InProcessTransport
    from edt_sim_ros.loop.protocol import ClosedLoop
    from edt_sim_ros.loop.settings import LoopSettings
    from edt_sim_ros.scenarios import load

    start = time.perf_counter()
    row = {"label": run.label, "switching": run.switching.name, "f107_sfu": run.f107_sfu,
           "inclination_deg": run.inclination_deg, "overrides": list(run.overrides),
           "error": None, "summary": None, "records": []}
    try:
        sim = Simulation(load(SCENARIO, run.overrides))
        settings = LoopSettings(duration_s=run.switching.horizon_s,
                                control_period_s=run.switching.control_period_s,
                                until_altitude_m=STOP_ALTITUDE_M)
        loop = ClosedLoop(sim, InProcessTransport(LAWS[run.switching.law](
            **run.switching.params)), settings)
        summary = loop.run()
        row["summary"] = _json_ready(summary)
        row["records"] = [[float(v) for v in record] for record in loop.orbits.records]
        row["error"] = summary.get("error")
    except (InputError, SimulationError) as error:
        row["error"] = str(error).splitlines()[0]
    row["wall_time_s"] = time.perf_counter() - start
    return row


def _json_ready(value):
    if isinstance(value, dict):
        return {k: _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def run_study(runs, out_path, workers=2, scheduler=None):
    """Run ``runs`` (Dask tasks of :func:`run_one`; ``workers`` 0: one after the other here),
    writing each row to ``out_path`` (JSON lines) as it ends; the rows in the runs' order."""
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    rows = [None] * len(runs)
    with open(out_path, "w") as out:
        def keep(index, row):
            rows[index] = row
            out.write(json.dumps(row) + "\n")
            out.flush()

        if scheduler is None and workers == 0:
            for index, run in enumerate(runs):
                keep(index, run_one(run))
            return rows
        from distributed import Client, LocalCluster, as_completed

        cluster = None
        if scheduler is None:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            scheduler = cluster.scheduler_address
        client = Client(scheduler)
        try:
            futures = {client.submit(run_one, run, pure=False): i for i, run in enumerate(runs)}
            for future in as_completed(futures):
                index = futures[future]
                try:
                    keep(index, future.result())
                except Exception as error:  # the task died (a worker lost): its row says so
                    keep(index, {"label": runs[index].label, "error": f"{type(error).__name__}: "
                                 f"{error}", "summary": None, "records": []})
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    return rows


def read_rows(run_root):
    """The rows an earlier run of the section left in ``run_root`` (in the order they ended).

    Raises
    ------
    InputError
        The rows file is missing.
    """
    path = Path(run_root) / "deorbit" / ROWS_FILE
    if not path.is_file():
        raise InputError(f"{path} is missing: run the deorbit section without --report-only "
                         "first")
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def records_array(row):
    """The row's records as a dict of arrays keyed by :data:`ORBIT_FIELDS`."""
    a = np.array(row["records"], float).reshape(-1, len(ORBIT_FIELDS))
    return {name: a[:, i] for i, name in enumerate(ORBIT_FIELDS)}


class Check(NamedTuple):
    """A run against the averaged model."""

    mean_switch_fraction: float  #: u of the run (time mean over its orbits)
    run_deorbit_days: float  #: the run's deorbit_time_s (mean perigee at 250 km), days (nan)
    model_deorbit_days: float  #: the averaged model's time to a - R_E = 250 km + (a e of the
    #                            run's last orbit): its perigee at 250 km, days
    run_drop_km: float  #: a - R_E lost from the first orbit's middle to the last's (the
    #                     least-squares slope of the orbit-mean a times the time), km
    model_drop_km: float  #: the averaged model's drop over the same time, km
    run_rate_m_day: float  #: the run's mean decay rate over its orbits, m/day
    model_rate_m_day: float  #: the model's over the same time, m/day
    angle_max_deg: float  #: the run's largest angle from the vertical, deg (the
    #                        tilt loss takes it at most 90 deg)
    tilt_loss: float  #: 1 - time mean over orbits of cos^2(largest angle): the along-track
    #                   force a tilt costs at most, against the model's vertical tether
    perigee_below_a_km: float  #: a - perigee (a e) of the run's last orbit, km
    difference: float  #: (model - run) / run of the deorbit time, or of the drop (horizon)
    judged_on: str  #: "deorbit time" or "altitude drop over the horizon"
    holds: bool  #: |difference| <= TOLERANCE


def check_run(row, table, scenario):
    """Compare one run with the averaged model (module docstring); None without two orbits."""
    rec = records_array(row)
    if rec["orbit"].size < 2:
        return None
    radius = scenario.earth.equatorial_radius_m
    mid = 0.5 * (rec["t_start_s"] + rec["t_end_s"])
    height = rec["semi_major_axis_m"] - radius
    span = rec["t_end_s"] - rec["t_start_s"]
    u = float(np.clip(np.dot(rec["switch_on_fraction"], span) / span.sum(), 0.0, 1.0))
    psi0 = ad.psi_of(scenario, float(rec["raan_rad"][0]), float(mid[0]))
    # the run stops on its mean perigee a (1 - e): the circular model on the a at which the run's
    # last orbit has its perigee at the stop (e is J2's and the initial state's, not the force's)
    below_km = float(rec["semi_major_axis_m"][-1] * rec["eccentricity"][-1] / 1e3)
    curve = ad.deorbit_curve(table, u, float(height[0]), STOP_ALTITUDE_M + 1e3 * below_km, psi0)
    model_days = (mid[0] + curve.deorbit_time_s) / DAY_S
    elapsed = mid[-1] - mid[0]
    model_height = float(np.interp(elapsed, curve.t_s, curve.altitude_m))
    # the run's rate: the least-squares slope of its orbit-mean a (scatter ~1.3 m about a line:
    # the first and last orbits alone would move a 2-day drag drop of ~10 m by ~20 %)
    run_drop = -float(np.polyfit(mid - mid[0], height, 1)[0]) * elapsed
    model_drop = height[0] - model_height
    summary = row.get("summary") or {}
    deorbit_s = summary.get("deorbit_time_s")
    run_days = deorbit_s / DAY_S if deorbit_s is not None else math.nan
    if math.isfinite(run_days):
        difference, judged_on = (model_days - run_days) / run_days, "deorbit time"
    else:
        difference, judged_on = (model_drop - run_drop) / run_drop, "altitude drop over the horizon"
    # beyond 90 deg the emitter is above the anode: no current (E_m <= 0), so cos^2 of the angle
    # clipped at 90 deg bounds what the tilt costs
    angle = np.radians(np.minimum(rec["angle_from_vertical_max_deg"], 90.0))
    return Check(u, run_days, model_days,
                 run_drop / 1e3, model_drop / 1e3, run_drop / elapsed * DAY_S,
                 model_drop / elapsed * DAY_S, float(np.degrees(angle.max())),
                 float(1.0 - np.dot(np.cos(angle) ** 2, span) / span.sum()), below_km,
                 difference, judged_on, abs(difference) <= TOLERANCE)


def model_tables(runs):
    """The averaged model's rate table of each (F10.7, inclination) of ``runs`` and its
    scenario: ``{(f107, inclination): (table, scenario)}``; and the wall time, s."""
    from edt_sim_ros.scenarios import load

    start = time.perf_counter()
    tables = {}
    for run in runs:
        key = (run.f107_sfu, run.inclination_deg)
        if key not in tables:
            scenario = load(SCENARIO, run.overrides)
            tables[key] = (ad.rate_table(scenario, TABLE_ALTITUDES_M), scenario)
    return tables, time.perf_counter() - start


# --- the report -------------------------------------------------------------------------------

def _num(value, digits=1):
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:.{digits}f}"


def _table(header, body):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(str(c) for c in row) + " |" for row in body])


#: the altitude bands of the along-the-way table, m (a - R_E), top down (the first is open
#: above: the first orbit's mean a sits ~1 km above the start's radius with J2)
BANDS_M = (math.inf, 425e3, 400e3, 375e3, 350e3, 325e3, 300e3, 275e3, 250e3, -math.inf)


def along_the_way(row, radius_m):
    """Per altitude band of a - R_E: orbits, mean current (A), mean u, largest angle from the
    vertical (deg) and mean libration energy H (1/s^2); the rows of the report's table."""
    rec = records_array(row)
    height = rec["semi_major_axis_m"] - radius_m
    out = []
    for top, bottom in zip(BANDS_M, BANDS_M[1:]):
        band = (height <= top) & (height > bottom)
        if band.any():
            name = (f"above {bottom / 1e3:g}" if math.isinf(top) else
                    f"below {top / 1e3:g}" if math.isinf(bottom) else
                    f"{top / 1e3:g}-{bottom / 1e3:g}")
            out.append([name, int(band.sum()),
                        _num(float(rec["current_mean_a"][band].mean()), 3),
                        _num(float(rec["switch_on_fraction"][band].mean()), 3),
                        _num(float(rec["angle_from_vertical_max_deg"][band].max()), 1),
                        f"{float(rec['libration_energy_s2'][band].mean()):.3g}"])
    return out


def libration_growth(row, radius_m):
    """Where the libration grows: the orbit and altitude of the largest angle from the vertical,
    the first orbit whose largest angle exceeds twice the first orbit's and the first beyond
    90 deg (None if none)."""
    rec = records_array(row)
    if rec["orbit"].size == 0:
        return None
    angle = rec["angle_from_vertical_max_deg"]
    height = (rec["semi_major_axis_m"] - radius_m) / 1e3
    peak = int(np.argmax(angle))
    grows = np.flatnonzero(angle > 2 * angle[0])
    first = int(grows[0]) if grows.size else None
    over = np.flatnonzero(angle > 90.0)
    tumble = int(over[0]) if over.size else None
    return {"peak_deg": float(angle[peak]), "peak_orbit": int(rec["orbit"][peak]),
            "peak_altitude_km": float(height[peak]),
            "doubled_orbit": None if first is None else int(rec["orbit"][first]),
            "doubled_altitude_km": None if first is None else float(height[first]),
            "tumbles_orbit": None if tumble is None else int(rec["orbit"][tumble]),
            "tumbles_altitude_km": None if tumble is None else float(height[tumble])}


def plot_deorbit(rows, radius_m, path):
    """Altitude, current and the largest angle from the vertical per orbit, against days."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 10))
    FigureCanvasAgg(fig)
    axes = fig.subplots(3, 1, sharex=True)
    for row in rows:
        if not row.get("records"):
            continue
        rec = records_array(row)
        days = 0.5 * (rec["t_start_s"] + rec["t_end_s"]) / DAY_S
        axes[0].plot(days, (rec["semi_major_axis_m"] - radius_m) / 1e3, label=row["label"])
        axes[1].plot(days, rec["current_mean_a"])
        axes[2].plot(days, rec["angle_from_vertical_max_deg"])
    axes[0].axhline(STOP_ALTITUDE_M / 1e3, color="0.6", ls="--", lw=0.8)
    axes[0].set_ylabel("mean a - R_E (km)")
    axes[1].set_ylabel("mean current per orbit (A)")
    axes[2].set_ylabel("largest angle from vertical (deg)")
    axes[2].set_xlabel("days from the capture")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def deorbit_markdown(rows, checks, radius_m, command, wall_s, tables_wall_s, quick, figure=None):
    """DEORBIT.md's text from the rows and their checks (same order)."""
    body = []
    for row, check in zip(rows, checks):
        summary = row.get("summary") or {}
        status = row.get("error") or summary.get("stop_reason") or "-"
        if check is None:
            body.append([row["label"], *["-"] * 9, _num(row.get("wall_time_s"), 0),
                         str(status)[:60]])
            continue
        body.append([row["label"], summary.get("orbits_completed", "-"),
                     _num(check.mean_switch_fraction, 3), _num(check.run_deorbit_days, 2),
                     _num(check.model_deorbit_days, 2),
                     f"{_num(check.run_rate_m_day, 0)} / {_num(check.model_rate_m_day, 0)}",
                     f"{100 * check.difference:+.1f} % ({check.judged_on}): "
                     f"{'holds' if check.holds else '**does not hold**'}",
                     _num(check.angle_max_deg, 1), _num(100 * check.tilt_loss, 1),
                     _num(check.perigee_below_a_km, 1), _num(row.get("wall_time_s"), 0), status])
    header = ["run", "orbits", "mean u", "deorbit (days, mean perigee 250 km)",
              "averaged model (days)",
              "decay rate run / model (m/day)", "model - run", "largest angle (deg)",
              "tilt loss <= (%)", "a - perigee at the end (km)", "wall (s)", "stop"]
    text = ["# Deorbit from 450 to 250 km: the simulator against the orbit-averaged model", "",
            "Issue 18's study (a section of the reproduction beyond the paper; "
            "`edt_sim_ros.reproduce.deorbit`, the model in "
            "`edt_sim_ros.analysis.averaged_deorbit`, docs/deorbit.md).", "",
            f"- command: `{command}`" + (" (**quick smoke run: not results**)" if quick else ""),
            f"- wall time of the section: {wall_s:.0f} s (the averaged model's tables: "
            f"{tables_wall_s:.0f} s); a machine shared with other sessions",
            "- setting: Case 1 captured at the main satellite, dumbbell, `deorbit2027` "
            "(IGRF-14, IRI-2020, NRLMSIS 2.1, J2, epoch 2027-03-01), F10.7 = F10.7a as shown, "
            "Ap 15; in-process closed loop, stop at the end of the first orbit whose mean "
            "perigee is below 250 km. The ANCF does not fit the time today: not run.",
            f"- the check: the averaged model from the run's first orbit (its mean a, at its "
            f"middle) with the run's mean switch fraction u, down to the a at which the run's "
            f"last orbit has its perigee at 250 km (a e below a: the column 'a - perigee'); "
            f"within {100 * TOLERANCE:g} % of the run's deorbit time when the run reached "
            "250 km, else of the altitude the run lost over its horizon.", "",
            _table(header, body)]
    if figure:
        text += ["", f"![altitude, current and libration per orbit]({figure})"]
    text += ["", "## Along the way (per-orbit records, by band of mean a - R_E)", ""]
    for row in rows:
        if not row.get("records"):
            continue
        growth = libration_growth(row, radius_m)
        text += [f"### {row['label']}", "",
                 _table(["band (km)", "orbits", "mean current (A)", "mean u",
                         "largest angle (deg)", "mean H (1/s^2)"], along_the_way(row, radius_m)),
                 ""]
        if growth:
            doubled = ("never doubles the first orbit's" if growth["doubled_orbit"] is None else
                       f"first exceeds twice the first orbit's in orbit "
                       f"{growth['doubled_orbit']} ({growth['doubled_altitude_km']:.0f} km)")
            tumbles = ("" if growth["tumbles_orbit"] is None else
                       f" It passes 90 deg (tumbles) in orbit {growth['tumbles_orbit']} "
                       f"({growth['tumbles_altitude_km']:.0f} km).")
            text += [f"Libration: largest angle {growth['peak_deg']:.1f} deg in orbit "
                     f"{growth['peak_orbit']} ({growth['peak_altitude_km']:.0f} km); it "
                     f"{doubled}.{tumbles}", ""]
    text += ["## What differs", "", WHAT_DIFFERS, ""]
    return "\n".join(text) + "\n"


#: the report's reading of the differences (the columns that measure each)
WHAT_DIFFERS = (
    "(0) Tumbling: always-on tumbles the dumbbell in every setting here (largest angle ~180 "
    "deg); upside down its emitter is above the anode and no current flows, and a spinning "
    "tether's force averages out, so the run comes down two to four times slower than the "
    "vertical tether of the model; the check does not hold, and the model is not a model of a "
    "tumbling tether. "
    "The averaged model keeps the tether rigid and vertical, the orbit circular and the switch "
    "at its mean fraction; the run has none of these. (1) Libration: a tilt theta cuts E_m by "
    "cos theta and turns the force by theta, so the run's along-track Lorentz force is between "
    "cos^2(theta) and 1 of the model's; 'tilt loss <=' is 1 - the time mean of cos^2 of each "
    "orbit's largest angle, an upper bound of what the tilt costs (the mean angle is smaller "
    "than the largest). The model then comes down sooner than the run by up to about that "
    "share. (2) Eccentricity: the run stops on its mean perigee a (1 - e); J2 and the circular "
    "start give it an e of ~1e-3, a perigee ~8 km below a, which the circular model lacks, so "
    "the model is stopped where a - R_E = 250 km + a e of the run's last orbit ('a - perigee "
    "at the end'); the run stops before its mean a reaches 250 km. (3) A law's switch "
    "correlates with the "
    "state: the damping law closes the circuit by the libration's phase, not where the force "
    "is largest, so its mean u is a reading of the law, not a property of the force. (4) The "
    "model's averages over the argument of latitude and one day of UT are exact for a long run; "
    "a horizon of a few days sees a few local times of the node only (psi moves by ~5 deg/day "
    "at 51.6 deg).")

_RUN_FILE = "run.json"


def run_section(run_root, report_dir, workers=2, scheduler=None, quick=False,
                report_only=False, command="./edt reproduce --section deorbit"):
    """Run the study (or read an earlier run's rows) and write DEORBIT.md.

    Returns
    -------
    tuple
        (the report's path, the rows, their :class:`Check` or None, in the runs' order).

    Raises
    ------
    InputError
        ``report_only`` without an earlier run's rows.
    """
    start = time.perf_counter()
    runs = study_runs(quick)
    out_dir = Path(run_root) / "deorbit"
    if report_only:
        by_label = {row["label"]: row for row in read_rows(run_root)}
        rows = [by_label.get(run.label, {"label": run.label, "error": "not run (no row)",
                                         "summary": None, "records": []}) for run in runs]
        meta = json.loads((out_dir / _RUN_FILE).read_text()) if (out_dir / _RUN_FILE).is_file() \
            else {}
    else:
        rows = run_study(runs, out_dir / ROWS_FILE, workers, scheduler)
    tables, tables_wall_s = model_tables(runs)
    checks = []
    for run, row in zip(runs, rows):
        table, scenario = tables[(run.f107_sfu, run.inclination_deg)]
        checks.append(check_run(row, table, scenario) if row.get("records") else None)
    radius = next(iter(tables.values()))[1].earth.equatorial_radius_m
    if report_only:
        wall_s, shown = meta.get("wall_time_s", math.nan), meta.get("command", command)
    else:
        wall_s, shown = time.perf_counter() - start, command
        (out_dir / _RUN_FILE).write_text(json.dumps({"command": command, "wall_time_s": wall_s}))
    report_dir = Path(report_dir)
    figures = report_dir / FIGURE_DIR  # not figures/: make reproduce rebuilds that
    figures.mkdir(parents=True, exist_ok=True)
    figure = plot_deorbit(rows, radius, figures / "deorbit.png")
    path = report_dir / REPORT_FILE
    path.write_text(deorbit_markdown(rows, checks, radius, shown, wall_s, tables_wall_s, quick,
                                     f"{FIGURE_DIR}/{figure.name}"))
    return path, rows, checks
