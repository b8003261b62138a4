"""Deorbit from 450 to 250 km in a real environment, against the orbit-averaged model (issue 18).

A section of the reproduction beyond the paper, run on its own (``./edt reproduce --section
deorbit``; it writes ``reproduction/DEORBIT.md``, not REPORT.md). Case 1 captured at the main
satellite (the sub-satellite's capture tumbles the dumbbell), the shipped ``deorbit2027``
setting (IGRF-14, IRI-2020, NRLMSIS 2.1, J2, epoch 2027-03-01). Three groups of runs
(:data:`GROUPS`): the study, the dumbbell at F10.7 = 70 and 180 sfu and inclinations 0 and 51.6
deg, always-on, the damping law libration_modulator (gain 5, base fraction 0.1, roll weight 10:
``make demo``'s setting) and the current off; an ensemble of always-on dumbbells that differ by
a tiny capture speed and by their step (:func:`ensemble_runs`: is one tumbling trajectory's
deorbit time a number?); the ANCF's always-on deorbit at the ensemble's setting. Each run is the
in-process closed loop (:class:`~edt_sim_ros.loop.protocol.ClosedLoop`, the same loop as the ROS
graph) with its per-orbit records (:mod:`edt_sim_ros.core.orbit_record`) and its stop at a mean
perigee of 250 km (or at IGRF-14's end, 2030.0, or the horizon); the runs are tasks of a Dask
cluster (``workers`` local processes, or a scheduler), and a running run keeps its rows so far
in ``partial/``.

Every run is checked against :mod:`edt_sim_ros.analysis.averaged_deorbit` (the Gauss equation of
a circular orbit under the orbit- and day-averaged force of a vertical rigid tether), started
from the run's first orbit (its mean semi-major axis, at its middle, with the run's RAAN) with
the run's mean switch fraction: a run that reaches 250 km by its deorbit time, one that does not
by the altitude it lost over its horizon; and again with the Lorentz part times the tilt
factor of the run's own libration, orbit by orbit (:func:`tilt_factor_of_orbits`).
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


#: Horizons: always-on and the damping law go on to 250 km or to the end of IGRF-14's span
#: (2030.0, 1037 days from the 2027-03-01 epoch: the loop stops there, stop_reason
#: "field_range"), whichever comes first. The current off has one year: drag alone at F10.7 70
#: would take ~15 years (the averaged model), past the span, at 180 about two; its rate is
#: established within the year, and the year is what fits the time of a machine shared with
#: four other sessions. A run that does not come down is reported by its decay rate and the
#: altitude it reached. A constant law is asked every 60 s (its answer does not change); the
#: damping law every 10 s (issue 18's control period; the pitch period is ~3,240 s).
HORIZON_S = 1100 * DAY_S
DRAG_HORIZON_S = 365 * DAY_S
SWITCHINGS = (
    Switching("always-on", "always_on", {}, 60.0, HORIZON_S),
    Switching("damping law", DAMPING_LAW[0], DAMPING_LAW[1], 10.0, HORIZON_S),
    Switching("current off", "passive", {}, 60.0, DRAG_HORIZON_S),
)
#: the horizon of a quick run, s (a little over two orbits: two records)
QUICK_HORIZON_S = 12500.0

#: The ensemble (how well one tumbling deorbit's time is conditioned) and the ANCF's run are at
#: deorbit2027's own F10.7 (150) and inclination (51.6 deg), always-on at a 10 s control period:
#: the setting of ``make bench`` (bench/deorbit.py), where one dumbbell trajectory took 101.4
#: days with 1 s steps and 120.0 with 10 s.
ENSEMBLE_F107_SFU = 150.0
ENSEMBLE_INCLINATION_DEG = 51.6
ENSEMBLE_SWITCHING = Switching("always-on", "always_on", {}, 10.0, HORIZON_S)
#: the members' perturbation: the debris's capture speed (7800 m/s) plus k mm/s. A 50 kg
#: debris at 1 mm/s more moves the system's momentum by 0.05 N s (1e-7 of the capture's
#: impulse) and the initial libration by ~1e-7 of its own: far below what anyone knows of a
#: capture, so a trajectory whose deorbit time moves with it is not conditioned better than the
#: spread it gives.
ENSEMBLE_SPEED_STEPS_MPS = tuple(1e-3 * k for k in range(6))
#: the dumbbell's RK4 steps of the ensemble: 10 s (deorbit2027's step until 2026-12-18; it is 1 s
#: now) for every member, 1 s for two
ENSEMBLE_STEPS_S = ((10.0, ENSEMBLE_SPEED_STEPS_MPS), (1.0, ENSEMBLE_SPEED_STEPS_MPS[:2]))
#: the ANCF (generalized-alpha with error control, bench/deorbit.py's setting)
ANCF_SETTINGS = ("model=ancf", "integrator.method=generalized_alpha",
                 "integrator.step_control=adaptive")
#: the groups of runs, each with its rows file in ``run_root/deorbit/``
GROUPS = ("study", "ensemble", "ancf")


class DeorbitRun(NamedTuple):
    """One run of the study."""

    label: str
    switching: Switching
    f107_sfu: float
    inclination_deg: float
    overrides: tuple  #: the scenario's overrides
    group: str = "study"  #: one of :data:`GROUPS`


def _environment(f107, inclination):
    return (f"environment.f107_sfu={f107!r}", f"environment.f107a_sfu={f107!r}",
            f"orbit.inclination_rad={math.radians(inclination)!r}")


def ensemble_runs():
    """The ensemble (:data:`ENSEMBLE_SPEED_STEPS_MPS` at each of :data:`ENSEMBLE_STEPS_S`)."""
    runs = []
    base = _environment(ENSEMBLE_F107_SFU, ENSEMBLE_INCLINATION_DEG)
    for step_s, speeds in ENSEMBLE_STEPS_S:
        for dv in speeds:
            overrides = (*SETTINGS, *base, f"integrator.dumbbell_step_s={step_s!r}",
                         f"capture.speed_mps={7800.0 + dv!r}")
            label = f"ensemble, step {step_s:g} s, capture +{1e3 * dv:g} mm/s"
            runs.append(DeorbitRun(label, ENSEMBLE_SWITCHING, ENSEMBLE_F107_SFU,
                                   ENSEMBLE_INCLINATION_DEG, overrides, "ensemble"))
    return runs


def ancf_runs():
    """The ANCF's always-on deorbit at the ensemble's setting."""
    overrides = (*SETTINGS, *ANCF_SETTINGS,
                 *_environment(ENSEMBLE_F107_SFU, ENSEMBLE_INCLINATION_DEG))
    label = f"ANCF always-on, F10.7 {ENSEMBLE_F107_SFU:g}, i {ENSEMBLE_INCLINATION_DEG:g} deg"
    return [DeorbitRun(label, ENSEMBLE_SWITCHING, ENSEMBLE_F107_SFU, ENSEMBLE_INCLINATION_DEG,
                       overrides, "ancf")]


def study_runs(quick=False, groups=GROUPS):
    """The runs of ``groups``: "study", every switching at every F10.7 and inclination (the
    dumbbell); "ensemble" (:func:`ensemble_runs`); "ancf" (:func:`ancf_runs`). ``quick``:
    always-on and the damping law at F10.7 = 70, equatorial, over :data:`QUICK_HORIZON_S`: a
    smoke test."""
    runs = []
    for switching in SWITCHINGS:
        for f107 in F107_SFU:
            for inclination in INCLINATIONS_DEG:
                overrides = (*SETTINGS, *_environment(f107, inclination))
                label = f"{switching.name}, F10.7 {f107:g}, i {inclination:g} deg"
                runs.append(DeorbitRun(label, switching, f107, inclination, overrides))
    if quick:
        return [run._replace(switching=run.switching._replace(horizon_s=QUICK_HORIZON_S))
                for run in runs[:1] + runs[4:5]]
    runs += ensemble_runs() + ancf_runs()
    return [run for run in runs if run.group in groups]


#: wall time between two partial rows of a running run, s (:func:`run_one`)
PARTIAL_PERIOD_S = 120.0
PARTIAL_DIR = "partial"  #: in ``run_root/deorbit/``: the rows of runs still running


def partial_path(out_dir, label):
    """Where :func:`run_one` keeps the partial row of the run ``label`` while it runs."""
    name = "".join(c if c.isalnum() else "_" for c in label)
    return Path(out_dir) / PARTIAL_DIR / f"{name}.json"


def run_one(run, partial=None):
    """Run one deorbit in this process; a JSON-ready row (never raises: a failure is the row's
    ``error``).

    Parameters
    ----------
    run : DeorbitRun
    partial : path, optional
        Every :data:`PARTIAL_PERIOD_S` of wall time the row so far (its records, ``error``
        "partial: still running") is written there, and removed at the end: a section cut
        short (a deadline, a lost machine) still has the orbits its runs had done.

    Returns
    -------
    dict
        ``label``, ``group``, ``switching``, ``f107_sfu``, ``inclination_deg``, ``overrides``,
        ``horizon_s``, ``control_period_s``, ``error`` (None if it ran), ``wall_time_s``,
        ``cpu_time_s``, ``summary`` (the loop's), ``records`` (one list of
        :data:`ORBIT_FIELDS` values per orbit).
    """
    from edt_controller_ros.laws import LAWS
    from edt_sim_ros.core.simulation import Simulation
    from edt_sim_ros.loop.in_process import InProcessTransport
    from edt_sim_ros.loop.protocol import ClosedLoop
    from edt_sim_ros.loop.settings import LoopSettings
    from edt_sim_ros.scenarios import load

    start, cpu_start = time.perf_counter(), time.process_time()
    row = {"label": run.label, "group": run.group, "switching": run.switching.name,
           "f107_sfu": run.f107_sfu, "inclination_deg": run.inclination_deg,
           "overrides": list(run.overrides), "horizon_s": run.switching.horizon_s,
           "control_period_s": run.switching.control_period_s, "error": None,
           "summary": None, "records": [], "cpu_time_s": None}
    loop = sim = None
    next_partial = [start + PARTIAL_PERIOD_S]

    def keep_partial(status):
        if partial is None or time.perf_counter() < next_partial[0] or status.final:
            return
        next_partial[0] = time.perf_counter() + PARTIAL_PERIOD_S
        path = Path(partial)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps({
            **row, "error": "partial: still running", "summary": _json_ready(loop.summary()),
            "records": [[float(v) for v in record] for record in loop.orbits.records],
            "wall_time_s": time.perf_counter() - start,
            "cpu_time_s": time.process_time() - cpu_start}))
        tmp.replace(path)

    try:
        sim = Simulation(load(SCENARIO, run.overrides))
        settings = LoopSettings(duration_s=run.switching.horizon_s,
                                control_period_s=run.switching.control_period_s,
                                until_altitude_m=STOP_ALTITUDE_M, status_period_s=10.0)
        loop = ClosedLoop(sim, InProcessTransport(LAWS[run.switching.law](
            **run.switching.params)), settings, report=keep_partial)
        summary = loop.run()
        row["summary"] = _json_ready(summary)
        row["records"] = [[float(v) for v in record] for record in loop.orbits.records]
        row["error"] = summary.get("error")
    except (InputError, SimulationError) as error:
        row["error"] = str(error).splitlines()[0]
    if sim is not None:
        row["end_state"] = end_state(sim)
    row["wall_time_s"] = time.perf_counter() - start
    row["cpu_time_s"] = time.process_time() - cpu_start
    if partial is not None:
        Path(partial).unlink(missing_ok=True)
    return row


def end_state(sim):
    """What the tether carries at the run's end: the spin of its end-to-end line (rad/s,
    inertial), its largest tension (N) and that tension over the section (Pa)."""
    from edt_sim_ros.core.simulation import section

    tension_n = float(np.max(sim.tensions_n()))
    return {"spin_rad_s": sim.end_to_end_spin_rad_s(), "tension_n": tension_n,
            "stress_pa": tension_n / section(sim.scenario.tether)[0]}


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


def rows_file(group):
    """The rows file of a group of runs (in ``run_root/deorbit/``)."""
    return ROWS_FILE if group == "study" else f"rows-{group}.jsonl"


def _submission_order(run):
    """The order the runs are submitted in: what the report needs most and costs least first
    (always-on, the ensemble at 10 s steps), then the damping law, the 1 s steps and the
    current off (the ANCF, run on its own, first of all), so that a section cut short on a
    loaded machine has its main results."""
    if run.group == "ancf":
        return 0
    if run.group == "ensemble":
        return 4 if "step 1 s" in run.label else 2
    return {"always-on": 1, "damping law": 3}.get(run.switching.name, 5)


def run_study(runs, out_dir, workers=2, scheduler=None):
    """Run ``runs`` (Dask tasks of :func:`run_one`, in :func:`_submission_order`; ``workers``
    0: one after the other here), writing each row to its group's file in ``out_dir``
    (:func:`rows_file`, JSON lines) as it ends; the rows in the runs' order."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = [None] * len(runs)
    files = {}
    try:
        for run in runs:
            if run.group not in files:
                files[run.group] = open(out_dir / rows_file(run.group), "w")

        def keep(index, row):
            rows[index] = row
            out = files[runs[index].group]
            out.write(json.dumps(row) + "\n")
            out.flush()

        order = sorted(range(len(runs)), key=lambda i: _submission_order(runs[i]))
        if scheduler is None and workers == 0:
            for index in order:
                keep(index, run_one(runs[index], partial_path(out_dir, runs[index].label)))
            return rows
        from distributed import Client, LocalCluster, as_completed

        cluster = None
        if scheduler is None:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            scheduler = cluster.scheduler_address
        client = Client(scheduler)
        try:
            futures = {client.submit(run_one, runs[i], partial_path(out_dir, runs[i].label),
                                     pure=False, priority=-k): i
                       for k, i in enumerate(order)}
            for future in as_completed(futures):
                index = futures[future]
                try:
                    keep(index, future.result())
                except Exception as error:  # the task died (a worker lost): its row says so
                    keep(index, {"label": runs[index].label, "group": runs[index].group,
                                 "error": f"{type(error).__name__}: {error}", "summary": None,
                                 "records": []})
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    finally:
        for out in files.values():
            out.close()
    return rows


def read_rows(run_root, groups=GROUPS):
    """The rows an earlier run of the section left in ``run_root`` (each group's file that is
    there, in the order they ended).

    Raises
    ------
    InputError
        No group's rows file is there.
    """
    folder = Path(run_root) / "deorbit"
    paths = [folder / rows_file(group) for group in groups if (folder / rows_file(group)).is_file()]
    if not paths:
        raise InputError(f"{folder / ROWS_FILE} is missing: run the deorbit section without "
                         "--report-only first")
    return [json.loads(line) for path in paths for line in path.read_text().splitlines()
            if line.strip()]


def records_array(row):
    """The row's records as a dict of arrays keyed by :data:`ORBIT_FIELDS`."""
    a = np.array(row["records"], float).reshape(-1, len(ORBIT_FIELDS))
    return {name: a[:, i] for i, name in enumerate(ORBIT_FIELDS)}


class Check(NamedTuple):
    """A run against the averaged model (the vertical tether's, and the same with the run's own
    tilt distribution)."""

    mean_switch_fraction: float  #: u of the run (time mean over its orbits)
    run_deorbit_days: float  #: the run's deorbit_time_s (mean perigee at 250 km), days (nan)
    model_deorbit_days: float  #: the averaged model's time to a - R_E = 250 km + (a e of the
    #                            run's last orbit): its perigee at 250 km, days
    run_drop_km: float  #: a - R_E lost from the first orbit to the last (orbit means), km
    model_drop_km: float  #: the averaged model's drop over the same time, km
    run_rate_m_day: float  #: the run's mean decay rate over its orbits, m/day
    model_rate_m_day: float  #: the model's over the same time (or its own deorbit), m/day
    final_altitude_km: float  #: the last orbit's mean a - R_E, km
    angle_max_deg: float  #: the run's largest angle from the vertical, deg (0-180)
    tilt_factor: float  #: the time mean over the run of the tilt's share of the vertical
    #                     tether's Lorentz force (:func:`tilt_factor_of_orbits`)
    tilted_deorbit_days: float  #: the averaged model with that factor, orbit by orbit, days
    tilted_drop_km: float  #: its drop over the run's time, km
    tilted_difference: float  #: (tilted model - run) / run, as ``difference``
    perigee_below_a_km: float  #: a - perigee (a e) of the run's last orbit, km
    difference: float  #: (model - run) / run of the deorbit time, or of the drop (horizon)
    judged_on: str  #: "deorbit time" or "altitude drop over the horizon"
    holds: bool  #: |difference| <= TOLERANCE


#: where the tilt factors are computed (a - R_E, m), linear in between
FACTOR_ALTITUDES_M = (260e3, 440e3)


def tilt_factor_of_orbits(rec, factors, radius_m, mu_m3_s2):
    """Per orbit, the time mean of the tilt's share of the vertical tether's Lorentz force
    over the planar motion of the orbit's mean libration energy H (records'
    ``libration_energy_s2``; :func:`~edt_sim_ros.analysis.averaged_deorbit.angle_mean_factor`),
    ``factors`` the model's (:func:`~edt_sim_ros.analysis.averaged_deorbit.tilt_factors` at
    :data:`FACTOR_ALTITUDES_M`), linear in a - R_E between them."""
    a = rec["semi_major_axis_m"]
    low, high = FACTOR_ALTITUDES_M
    w = np.clip((a - radius_m - low) / (high - low), 0.0, 1.0)
    out = np.empty(a.size)
    for k in range(a.size):
        row = (1 - w[k]) * factors[0] + w[k] * factors[1]
        out[k] = ad.angle_mean_factor(row, ad.TILTS_RAD, float(rec["libration_energy_s2"][k]),
                                      math.sqrt(mu_m3_s2 / a[k] ** 3))
    return out


def check_run(row, table, scenario, factors=None):
    """Compare one run with the averaged model (module docstring); None without two orbits.
    ``factors``: the model's tilt factors (:func:`tilt_factor_of_orbits`); None: no tilted
    model (its fields nan)."""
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
    stop = STOP_ALTITUDE_M + 1e3 * below_km
    elapsed = mid[-1] - mid[0]
    # the run's drop: first orbit to last (their orbit means scatter by ~1 m tumbling or not,
    # against drops of km over the horizons here)
    run_drop = float(height[0] - height[-1])
    summary = row.get("summary") or {}
    deorbit_s = summary.get("deorbit_time_s")
    run_days = deorbit_s / DAY_S if deorbit_s is not None else math.nan

    def against(lorentz_factor):
        curve = ad.deorbit_curve(table, u, float(height[0]), stop, psi0,
                                 lorentz_factor=lorentz_factor)
        days = (mid[0] + curve.deorbit_time_s) / DAY_S
        drop = float(height[0] - np.interp(elapsed, curve.t_s, curve.altitude_m))
        if math.isfinite(run_days):
            return days, drop, (days - run_days) / run_days
        return days, drop, (drop - run_drop) / run_drop

    model_days, model_drop, difference = against(None)
    # the model's mean rate over the run's time, or over its own deorbit if that is shorter
    model_elapsed = min(elapsed, (model_days * DAY_S - mid[0]) if math.isfinite(model_days)
                        else math.inf)
    judged_on = "deorbit time" if math.isfinite(run_days) else "altitude drop over the horizon"
    tilt_factor = tilted_days = tilted_drop = tilted_difference = math.nan
    if factors is not None:
        per_orbit = tilt_factor_of_orbits(rec, factors, radius, scenario.earth.mu_m3_s2)
        tilt_factor = float(np.dot(per_orbit, span) / span.sum())
        tilted_days, tilted_drop, tilted_difference = against(
            lambda t: float(np.interp(mid[0] + t, mid, per_orbit)))
    return Check(u, run_days, model_days, run_drop / 1e3, model_drop / 1e3,
                 run_drop / elapsed * DAY_S, model_drop / model_elapsed * DAY_S,
                 float(height[-1] / 1e3), float(rec["angle_from_vertical_max_deg"].max()),
                 tilt_factor, tilted_days, tilted_drop / 1e3, tilted_difference, below_km,
                 difference, judged_on, abs(difference) <= TOLERANCE)


def model_tables(runs, tilts=True):
    """The averaged model's rate table of each (F10.7, inclination) of ``runs``, its scenario
    and its tilt factors at :data:`FACTOR_ALTITUDES_M` (None without ``tilts``):
    ``{(f107, inclination): (table, scenario, factors)}``; and the wall time, s."""
    from edt_sim_ros.scenarios import load

    start = time.perf_counter()
    tables = {}
    for run in runs:
        key = (run.f107_sfu, run.inclination_deg)
        if key not in tables:
            scenario = load(SCENARIO, run.overrides)
            factors = (ad.tilt_factors(scenario, FACTOR_ALTITUDES_M, psi_samples=TILT_PSI_SAMPLES)
                       if tilts else None)
            tables[key] = (ad.rate_table(scenario, TABLE_ALTITUDES_M), scenario, factors)
    return tables, time.perf_counter() - start


#: the psi samples of the tilt factors (a ratio of two psi means: 2 is enough for a ratio)
TILT_PSI_SAMPLES = 2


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


def _status(row):
    summary = row.get("summary") or {}
    return str(row.get("error") or summary.get("stop_reason") or "-")[:60]


def _cpu_min(row):
    return _num((row.get("cpu_time_s") or math.nan) / 60.0, 1)


def _verdict(difference, holds=None):
    if not math.isfinite(difference):
        return "-"
    holds = abs(difference) <= TOLERANCE if holds is None else holds
    return f"{100 * difference:+.1f} %: {'holds' if holds else '**does not hold**'}"


def check_table(rows, checks):
    """The runs' table: each run, how it ended, and both checks."""
    header = ["run", "orbits", "mean u", "horizon (days)", "stop", "deorbit (days)",
              "averaged model (days)",
              "mean a - R_E at the end (km)", "decay run / model (m/day)", "model - run",
              "largest angle (deg)", "tilt factor", "tilted model (days)", "tilted model - run",
              "spin at the end (rad/s)", "tension at the end (kN)", "CPU (min)"]
    body = []
    for row, check in zip(rows, checks):
        summary = row.get("summary") or {}
        end = row.get("end_state") or {}
        tension_n = end.get("tension_n")
        carried = [_num(end.get("spin_rad_s"), 4),
                   "-" if tension_n is None else f"{tension_n / 1e3:.3g}"]
        if check is None:
            body.append([row["label"], *["-"] * 3, _status(row), *["-"] * 9, *carried,
                         _cpu_min(row)])
            continue
        body.append([row["label"], summary.get("orbits_completed", len(row["records"])),
                     _num(check.mean_switch_fraction, 3),
                     _num((row.get("horizon_s") or math.nan) / DAY_S, 0), _status(row),
                     _num(check.run_deorbit_days, 1), _num(check.model_deorbit_days, 1),
                     _num(check.final_altitude_km, 1),
                     f"{_num(check.run_rate_m_day, 0)} / {_num(check.model_rate_m_day, 0)}",
                     f"{_verdict(check.difference, check.holds)} ({check.judged_on})",
                     _num(check.angle_max_deg, 1), _num(check.tilt_factor, 3),
                     _num(check.tilted_deorbit_days, 1), _verdict(check.tilted_difference),
                     *carried, _cpu_min(row)])
    return _table(header, body)


class Spread(NamedTuple):
    """The deorbit times of a set of runs that differ by a tiny perturbation."""

    days: tuple  #: each run's deorbit time, days (those that reached 250 km)
    median: float
    low: float
    high: float


def spread(rows):
    """The :class:`Spread` of ``rows``' deorbit times (None if none reached 250 km)."""
    days = [row["summary"]["deorbit_time_s"] / DAY_S for row in rows
            if (row.get("summary") or {}).get("deorbit_time_s") is not None]
    if not days:
        return None
    return Spread(tuple(days), float(np.median(days)), min(days), max(days))


#: the 1 s dumbbell deorbit of this setting measured before the ensemble (the commit that set
#: deorbit2027's 10 s dumbbell step; bench/deorbit.py's docstring): days
EARLIER_ONE_SECOND_DAYS = 101.4


def ensemble_text(rows):
    """The ensemble's paragraph: the spread at 10 s steps, the 1 s runs against it."""
    ten = [row for row in rows if row.get("group") == "ensemble" and "step 10 s" in row["label"]]
    one = [row for row in rows if row.get("group") == "ensemble" and "step 1 s" in row["label"]]
    at_ten, at_one = spread(ten), spread(one)
    if at_ten is None:
        return "No member of the ensemble at 10 s steps reached 250 km: no spread to give."
    width = 100 * (at_ten.high - at_ten.low) / at_ten.median
    text = (f"At 10 s steps, {len(at_ten.days)} of {len(ten)} members reached 250 km: median "
            f"{at_ten.median:.1f} days, range {at_ten.low:.3f} to {at_ten.high:.3f} "
            f"({width:.2g} % of the median).")
    if at_one is not None:
        inside = [at_ten.low <= d <= at_ten.high for d in at_one.days]
        earlier = at_ten.low <= EARLIER_ONE_SECOND_DAYS <= at_ten.high
        text += (f" At 1 s steps: {', '.join(f'{d:.1f}' for d in at_one.days)} days "
                 f"({sum(inside)} of {len(inside)} inside the 10 s range).")
    earlier = at_ten.low <= EARLIER_ONE_SECOND_DAYS <= at_ten.high
    text += (f" The earlier 1 s run of this setting took {EARLIER_ONE_SECOND_DAYS:g} days "
             f"({'inside' if earlier else 'outside'} the 10 s range).")
    for row in one:
        if (row.get("summary") or {}).get("deorbit_time_s") is None and row.get("records"):
            text += " " + _same_time(row, ten)
    return text


def _same_time(row, others):
    """A run that did not end against ``others`` at its last orbit's end: mean a and the last
    orbit's mean libration energy H (and the spin rate sqrt(2 H) it stands for)."""
    rec = records_array(row)
    t_end = float(rec["t_end_s"][-1])
    h_now = float(rec["libration_energy_s2"][-1])
    heights, energies = [], []
    for other in others:
        m = records_array(other)
        if m["t_end_s"].size and m["t_end_s"][-1] >= t_end:
            k = int(np.searchsorted(m["t_end_s"], t_end))
            heights.append(float(m["semi_major_axis_m"][k] - rec["semi_major_axis_m"][-1]))
            energies.append(float(m["libration_energy_s2"][k]))
    text = (f"'{row['label']}' ran {t_end / DAY_S:.1f} days ({rec['orbit'].size} orbits, "
            f"{_status(row)})")
    if not heights:
        return text + "."
    return (text + f": at its end the 10 s members' mean a is {min(heights):+.0f} to "
            f"{max(heights):+.0f} m from its own, and their last orbit's mean H "
            f"{min(energies):.3g}-{max(energies):.3g} 1/s^2 (spin sqrt(2H) "
            f"{math.sqrt(2 * max(energies)):.3f} rad/s) against its {h_now:.3g} "
            f"({math.sqrt(2 * h_now):.3f} rad/s).")


def deorbit_markdown(rows, checks, radius_m, meta, tables_wall_s, quick, figure=None,
                     ensemble_figure=None):
    """DEORBIT.md's text from the rows and their checks (same order); ``meta``: the command and
    wall time of each group's run (``{group: {"command": ..., "wall_time_s": ...}}``)."""
    groups = {group: [(row, check) for row, check in zip(rows, checks)
                      if row.get("group", "study") == group] for group in GROUPS}
    text = ["# Deorbit from 450 to 250 km: the simulator against the orbit-averaged model", "",
            "Issue 18's study (a section of the reproduction beyond the paper; "
            "`edt_sim_ros.reproduce.deorbit`, the model in "
            "`edt_sim_ros.analysis.averaged_deorbit`, docs/deorbit.md).", "",
            *[f"- {group}: `{entry['command']}`, {entry['wall_time_s'] / 60:.0f} min of wall "
              f"time" for group, entry in sorted(meta.items())],
            *(["- **quick smoke run: not results**"] if quick else []),
            f"- the averaged model's tables: {tables_wall_s:.0f} s; each run's CPU time is in "
            "the tables (its wall time counts whatever else the machine ran)",
            "- setting: Case 1 captured at the main satellite, `deorbit2027` "
            "(IGRF-14, IRI-2020, NRLMSIS 2.1, J2, epoch 2027-03-01), F10.7 = F10.7a as shown, "
            "Ap 15; in-process closed loop, stop at the end of the first orbit whose mean "
            "perigee is below 250 km, or at IGRF-14's end (2030.0, stop 'field_range'), or at "
            f"the horizon (always-on and the damping law {HORIZON_S / DAY_S:.0f} days, beyond "
            f"2030.0; the current off {DRAG_HORIZON_S / DAY_S:.0f} days)",
            f"- the check: the averaged model from the run's first orbit (its mean a, at its "
            f"middle) with the run's mean switch fraction u, down to the a at which the run's "
            f"last orbit has its perigee at 250 km (a e below a); within {100 * TOLERANCE:g} % "
            "of the run's deorbit time when the run reached 250 km, else of the altitude the run "
            "lost over its horizon. 'Tilted model': the same with the Lorentz part times the "
            "'tilt factor', orbit by orbit: the model's own force on a tether turned in the "
            "orbit plane, averaged over the planar motion of that orbit's libration energy H "
            "(what differs, (0)).", "",
            "## The study (dumbbell)", "", check_table(*zip(*groups["study"]))
            if groups["study"] else "(none)", "",
            load_text([row for row, _ in groups["study"]]), "",
            tilt_text(*zip(*groups["study"])) if groups["study"] else ""]
    if figure:
        text += ["", f"![altitude, current and libration per orbit]({figure})"]
    text += ["", "## Is a tumbling deorbit's time one number? (the ensemble)", "",
             f"Always-on, F10.7 {ENSEMBLE_F107_SFU:g}, i {ENSEMBLE_INCLINATION_DEG:g} deg (the "
             "setting of `make bench`), a 10 s control period; the members differ by the "
             "debris's capture speed (7800 m/s + k mm/s, k = 0-5: 1e-7 of the capture's "
             "impulse) and by the dumbbell's step (10 s, and 1 s for k = 0, 1).", ""]
    if groups["ensemble"]:
        text += [check_table(*zip(*groups["ensemble"])), "", ensemble_text(rows), "",
                 tilt_text(*zip(*groups["ensemble"]))]
    if ensemble_figure:
        text += ["", f"![the ensemble and the ANCF per orbit]({ensemble_figure})"]
    text += ["", "## The ANCF", ""]
    if groups["ancf"]:
        text += [check_table(*zip(*groups["ancf"])), "", ancf_text(rows, radius_m)]
    text += ["", "## Along the way (per-orbit records, by band of mean a - R_E)", ""]
    for row in rows:
        if not row.get("records") or row.get("group") == "ensemble":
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


def load_text(rows):
    """What the tethers carry at the runs' ends (their ``end_state``), always-on against the
    rest: a spinning tether needs a tension of about m_red omega^2 L."""
    def carried(name):
        ends = [row["end_state"] for row in rows
                if row.get("switching") == name and row.get("end_state")
                and row["end_state"].get("stress_pa") is not None]
        if not ends:
            return None
        spins = [end["spin_rad_s"] for end in ends]
        stresses = [end["stress_pa"] / 1e9 for end in ends]
        return (f"{name}: {len(ends)} runs end spinning at {min(spins):.3g}-{max(spins):.3g} "
                f"rad/s, the largest tension {min(stresses):.3g}-{max(stresses):.3g} GPa on the "
                "section")
    parts = [text for text in map(carried, ("always-on", "damping law", "current off")) if text]
    if not parts:
        return "No run recorded its end state."
    return ("The tether's load at each run's end ('spin at the end': the inertial rotation "
            "rate of its end-to-end line, 1.1e-3 rad/s for a tether hanging vertical; a spin "
            "omega needs a tension of about m_red omega^2 L): " + "; ".join(parts) + ". A bare "
            "tether's current flows one way along it, so while it flows the Lorentz torque "
            "about the centre of mass keeps its sign, and an always-on tether that tumbles "
            "spins up. The dumbbell's rigid rod carries any tension; an aramid fibre "
            "(the scenario's E and density) breaks near 2-3 % strain, 3-4 GPa.")


def aliased(row):
    """Whether the run's per-orbit libration energy H is aliased: the records take H from the
    pitch and roll differences between the states the loop sees (one per control period,
    the pitch difference wrapped to half a turn), so a tether that turns by more than pi
    between two of them (its spin at the end times the control period) has a wrong H, and
    so has the tilt factor, which is made of it."""
    spin = (row.get("end_state") or {}).get("spin_rad_s")
    period = row.get("control_period_s")
    return spin is not None and period is not None and spin * period > math.pi


def tilt_text(rows, checks):
    """The tilted model's agreement with the runs whose tether tumbled (largest angle past
    90 deg), from the checks, the runs whose H is :func:`aliased` apart."""
    tumbled = [(row, check) for row, check in zip(rows, checks) if check is not None
               and math.isfinite(check.angle_max_deg) and check.angle_max_deg > 90.0
               and math.isfinite(check.tilted_difference)]
    if not tumbled:
        return "No run tumbled."
    wrong = [row["label"] for row, _ in tumbled if aliased(row)]
    fair = [check.tilted_difference for row, check in tumbled if not aliased(row)]
    text = ""
    if fair:
        held = sum(abs(difference) <= TOLERANCE for difference in fair)
        text = (f"The tilted model against the {len(fair)} runs that tumbled with an H the "
                f"records resolve: {100 * min(fair):+.1f} to {100 * max(fair):+.1f} % ({held} "
                f"within {100 * TOLERANCE:g} %); the vertical model misses the tumble, (0) "
                "below. ")
    if wrong:
        text += (f"**The mean H, the tilt factor and the tilted model of {', '.join(wrong)} "
                 "are wrong**: these tethers end spinning by more than half a turn per control "
                 "period, and the records take H from the angles' differences between the "
                 "states the loop sees, wrapped to half a turn (aliased).")
    return text.strip()


def ancf_text(rows, radius_m):
    """The ANCF's run against the dumbbell ensemble of its setting: at the ANCF's last orbit,
    its mean a - R_E and each member's at the same time."""
    ancf = [row for row in rows if row.get("group") == "ancf" and row.get("records")]
    members = [row for row in rows if row.get("group") == "ensemble" and row.get("records")]
    if not ancf:
        return "The ANCF's run has no complete orbit."
    rec = records_array(ancf[0])
    t_end = float(rec["t_end_s"][-1])
    height = (rec["semi_major_axis_m"][-1] - radius_m) / 1e3
    reached = (ancf[0].get("summary") or {}).get("deorbit_time_s")
    rate = ((rec["semi_major_axis_m"][0] - rec["semi_major_axis_m"][-1])
            / (t_end - rec["t_start_s"][0]) * DAY_S)
    how = (f"reached 250 km in {reached / DAY_S:.1f} days" if reached is not None else
           f"ran {t_end / DAY_S:.1f} days ({rec['orbit'].size} orbits; "
           f"{_status(ancf[0])}): mean a - R_E {height:.1f} km at its end, {rate:.0f} m/day")
    out = [f"The ANCF {how}."]
    at = []
    for row in members:
        m = records_array(row)
        mid = 0.5 * (m["t_start_s"] + m["t_end_s"])
        if mid[-1] >= t_end:
            at.append(float(np.interp(t_end, mid, m["semi_major_axis_m"]) - radius_m) / 1e3)
    if at:
        out.append(f" The dumbbell ensemble at the same time: mean a - R_E {min(at):.1f} to "
                   f"{max(at):.1f} km (median {float(np.median(at)):.1f}, {len(at)} members).")
    return "".join(out)


#: the report's reading of the differences (the columns that measure each)
WHAT_DIFFERS = (
    "The averaged model keeps the tether rigid and vertical, the orbit circular and the switch "
    "at its mean fraction; the run has none of these. (0) Tumbling: always-on tumbles the "
    "dumbbell in every setting here (largest angle ~180 deg, from the first orbits on). A tether "
    "turned by theta in the orbit plane has E_m cut by cos theta and its force turned by theta; "
    "past 90 deg its emitter end is above and no current flows. Over a fast tumble that leaves "
    "about a quarter of the vertical tether's Lorentz force (the model's own force of a turned "
    "tether: 0.26 of it over a uniform turn, between the ohmic limit's 0.250 and the short "
    "tether's 0.278), so the vertical model comes down three to four times sooner than the run "
    "('model - run': the 10 % check does not hold, and the model is not a model of a tumbling "
    "tether). With the run's own libration energy per orbit ('tilt factor': the time mean of "
    "that share over the planar motion of each orbit's H) the same model is corrected for the "
    "tumble ('tilted model - run', and the line under the study's table, say how far that "
    "goes). That second number is not independent of the run: H is the run's; the force of "
    "the turned tether is the model's, and the motion is taken planar (the roll left out). (1) Libration under the damping law: a few degrees, a tilt factor "
    "within 1 % of one. (2) Eccentricity: the run stops on its mean perigee a (1 - e); J2 and "
    "the circular start give it an e of ~1e-3, a perigee 5-12 km below a, which the circular "
    "model lacks, so the model is stopped where a - R_E = 250 km + a e of the run's last orbit. "
    "(3) A law's switch correlates with the state: the damping law closes the circuit by the "
    "libration's phase, not where the force is largest, so its mean u is a reading of the law, "
    "not a property of the force. (4) Drag: the model's tether drag is the vertical tether's "
    "cross-flow, also in the tilted model (a tumbling tether presents less of itself to the "
    "wind on average); the bodies' drag is the same in both. (5) The model's averages over the "
    "argument of latitude and one day of UT are exact for a long run; a horizon of a few weeks "
    "sees part of the node's local times only (psi moves by ~5 deg/day at 51.6 deg).")

_RUN_FILE = "run.json"


def _partial_row(out_dir, run):
    """The partial row a run that did not end left (:func:`run_one`), or a row saying it did
    not run."""
    path = partial_path(out_dir, run.label)
    if path.is_file():
        return json.loads(path.read_text())
    return {"label": run.label, "group": run.group, "error": "not run (no row)",
            "summary": None, "records": []}


def run_section(run_root, report_dir, workers=2, scheduler=None, quick=False,
                report_only=False, command="./edt reproduce --section deorbit", groups=GROUPS):
    """Run the study's ``groups`` (or nothing: ``report_only``) and write DEORBIT.md from the
    rows of every group there is in ``run_root`` (a group run on its own, e.g. the ANCF's
    which takes longest, is reported with the others).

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
    meta_path = out_dir / _RUN_FILE
    if not report_only:
        ran = study_runs(quick, groups)
        run_study(ran, out_dir, workers, scheduler)
    meta = json.loads(meta_path.read_text()) if meta_path.is_file() else {}
    if not report_only:  # read after the runs: a group run at the same time keeps its entry
        meta.update({group: {"command": command, "wall_time_s": time.perf_counter() - start}
                     for group in {run.group for run in ran}})
        meta_path.write_text(json.dumps(meta))
    by_label = {row["label"]: row for row in read_rows(run_root)}
    rows = [by_label.get(run.label) or _partial_row(out_dir, run) for run in runs]
    tables, tables_wall_s = model_tables(runs, tilts=not quick)
    checks = []
    for run, row in zip(runs, rows):
        table, scenario, factors = tables[(run.f107_sfu, run.inclination_deg)]
        checks.append(check_run(row, table, scenario, factors) if row.get("records") else None)
    radius = next(iter(tables.values()))[1].earth.equatorial_radius_m
    report_dir = Path(report_dir)
    figures = report_dir / FIGURE_DIR  # not figures/: make reproduce rebuilds that
    figures.mkdir(parents=True, exist_ok=True)
    figure = plot_deorbit([row for row in rows if row.get("group", "study") == "study"],
                          radius, figures / "deorbit.png")
    others = [row for row in rows if row.get("group") in ("ensemble", "ancf")]
    second = plot_deorbit(others, radius, figures / "ensemble.png") if others else None
    path = report_dir / REPORT_FILE
    path.write_text(deorbit_markdown(rows, checks, radius, meta, tables_wall_s, quick,
                                     f"{FIGURE_DIR}/{figure.name}",
                                     second and f"{FIGURE_DIR}/{second.name}"))
    return path, rows, checks
