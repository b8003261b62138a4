"""The price of a quiet tether: deorbit rate against the angle from the vertical (issue 16).

A section of the reproduction beyond the paper. Every law, with a few settings of its knob, on
each capture case (Table 2, captured at the main satellite, inertial speed: the reading of
Section 4.3), ANCF and dumbbell; per run the deorbit rate (osculating semi-major axis lost per
orbit) against the largest angle from the vertical from the third orbit on, with the libration
energy H about the vertical per orbit and its trend. Every run goes through one function,
:func:`~edt_sim_ros.reproduce.driver.run_law`.
"""

import json
import math
from pathlib import Path
from typing import NamedTuple

import numpy as np

from edt_controller_ros.laws import LAWS
from edt_sim_ros.analysis.metrics import semi_major_axis_m
from edt_sim_ros.analysis.orbits import orbit_windows
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.reproduce.driver import run_law
from edt_sim_ros.scenarios import load

#: (law, {parameter: value}) of the study, in table order: the knob of each law at a few
#: settings (always-on, the paper's law, the on-off laws, the modulated law)
LAW_SETTINGS = (
    ("passive", {}),
    ("always_on", {}),
    ("on_off", {}),
    ("libration_damper", {}),
    ("energy_rate", {"dwell_s": 60.0}),
    ("libration_modulator", {"gain": 1.0}),
    ("libration_modulator", {"gain": 5.0}),
    ("libration_modulator", {"gain": 5.0, "base_fraction": 0.05, "roll_weight": 10.0}),
    ("libration_modulator", {"gain": 5.0, "base_fraction": 0.1, "roll_weight": 10.0}),
    ("libration_modulator", {"gain": 5.0, "base_fraction": 0.2, "roll_weight": 10.0}),
)
#: the inclined orbit of the study (the ISS's), rad, and its length, orbits
INCLINATION_RAD = math.radians(51.6)
INCLINED_ORBITS = 24
#: the capture reading of Section 4.3 and the study's numerical settings (generalized-alpha for
#: the ANCF: ~20 times faster than RK4 at these captures; the dumbbell always runs RK4)
SETTINGS = ["capture.node=main", "capture.speed_frame=inertial", "electro.update_period_s=1",
            "integrator.method=generalized_alpha"]
#: the angles the fastest deorbit is sought under, deg
ANGLE_LIMITS_DEG = (1.0, 2.0, 5.0)
#: the orbit (1-based) from which the largest angle is taken
FROM_ORBIT = 3


class PriceRow(NamedTuple):
    """One run of the study."""

    case: str
    model: str
    law: str
    setting: str  #: "name=value ..." of the law's parameters ("" for the defaults)
    deorbit_rate_m_per_orbit: float  #: semi-major axis lost per orbit, m (> 0: descending)
    angle_max_from_orbit_3_deg: float  #: largest angle from the vertical from orbit 3 on, deg
    energy_per_orbit: list  #: mean H about the vertical in each complete orbit, 1/s^2
    energy_falls_every_orbit: bool  #: H fell from each complete orbit to the next
    duty: float  #: mean switch fraction
    error: str  #: a SimulationError that stopped the run, or ""

    @property
    def energy_trend(self):
        """H of the last complete orbit over H of the first (nan with fewer than two)."""
        e = self.energy_per_orbit
        return e[-1] / e[0] if len(e) >= 2 and e[0] > 0 else math.nan


def setting_text(params):
    """``"gain=5 base_fraction=0.1"`` of a law's parameters ("" for none)."""
    return " ".join(f"{k}={v:g}" for k, v in params.items())


def summarise(run):
    """Per-orbit H, the largest angle from orbit 3 on, the deorbit rate, of a :class:`LawRun`.

    Orbits: complete orbits of the centre of mass from the run's start
    (:func:`~edt_sim_ros.analysis.orbits.orbit_windows`); the deorbit rate is the orbit-mean
    osculating semi-major axis of the last complete orbit minus the first's, over the orbits
    between (as ``deorbit_rate_m_per_orbit`` of ``./edt analyze``).

    Returns
    -------
    dict
        ``energy_per_orbit`` (list), ``angle_max_from_orbit_3_deg``, ``deorbit_rate_m_per_orbit``
        (nan with fewer than two complete orbits), ``duty``.
    """
    windows = orbit_windows(run.t_s, run.r_com_eci_m, run.v_com_eci_mps)
    masks = windows.masks(run.t_s)
    sma = semi_major_axis_m(run.r_com_eci_m, run.v_com_eci_mps)
    sma_orbit = [float(sma[m].mean()) for m in masks]
    late = run.t_s >= windows.bounds_s[min(FROM_ORBIT - 1, windows.count)]
    dt = np.diff(run.t_s)
    return {
        "energy_per_orbit": [float(run.energy_s2[m].mean()) for m in masks],
        "angle_max_from_orbit_3_deg": (float(np.degrees(run.angle_rad[late].max()))
                                       if late.any() else math.nan),
        "deorbit_rate_m_per_orbit": ((sma_orbit[0] - sma_orbit[-1]) / (len(masks) - 1)
                                     if len(masks) >= 2 else math.nan),
        "duty": float(np.dot(run.duty[1:], dt) / dt.sum()),
    }


def study_scenario(case, model, overrides=()):
    """The scenario of one run of the study: ``case`` under :data:`SETTINGS`, ``model``."""
    return load(case, [*SETTINGS, f"model={model}", *overrides])


def price_row(case, model, law, params, duration_s, overrides=()):
    """Run one law at one setting on one case (:func:`run_law`) and summarise it."""
    scenario = study_scenario(case, model, overrides)
    run = run_law(scenario, LAWS[law](**params), duration_s)
    s = summarise(run)
    e = s["energy_per_orbit"]
    return PriceRow(case, model, law, setting_text(params), s["deorbit_rate_m_per_orbit"],
                    s["angle_max_from_orbit_3_deg"], e,
                    bool(len(e) >= 2 and all(b < a for a, b in zip(e, e[1:]))), s["duty"],
                    run.error)


def fastest_under(rows, limit_deg):
    """The row of the fastest deorbit whose angle from orbit 3 on stays below ``limit_deg``
    in every case given (rows of one model); None if no law does."""
    by_key = {}
    for row in rows:
        by_key.setdefault((row.law, row.setting), []).append(row)
    def measured(row):  # a run with two complete orbits from orbit 3 on, no error
        values = (row.deorbit_rate_m_per_orbit, row.angle_max_from_orbit_3_deg)
        return not row.error and all(v is not None and math.isfinite(v) for v in values)

    ok = [(min(r.deorbit_rate_m_per_orbit for r in group), key) for key, group in by_key.items()
          if all(measured(r) and r.angle_max_from_orbit_3_deg < limit_deg for r in group)]
    return max(ok) if ok else None


def row_dict(row):
    """A :class:`PriceRow` as JSON-ready values (nan as None)."""
    out = row._asdict()
    for key, value in out.items():
        if isinstance(value, float) and not math.isfinite(value):
            out[key] = None
    out["energy_trend"] = None if math.isnan(row.energy_trend) else row.energy_trend
    return out


def study_runs(quick=False):
    """The study's runs: ``[(case, model, law, params, duration_s, overrides), ...]``.

    Six orbits of each case, ANCF and dumbbell, every setting of :data:`LAW_SETTINGS`; then the
    inclined orbit (Case 1, 51.6 deg, :data:`INCLINED_ORBITS` orbits, ANCF) under always-on and
    the modulated law. ``quick``: 300 s of Case 1 on a 4-element ANCF, two laws (a smoke run).
    """
    period_s = 5612.0  # the reference orbit (MODEL.md "Reference figures")
    if quick:
        return [("case1", "ancf", law, params, 300.0, ["tether.elements=4"])
                for law, params in (LAW_SETTINGS[1], LAW_SETTINGS[-2])]
    runs = [(case, model, law, params, 6 * period_s, [])
            for model in ("ancf", "dumbbell") for case in ("case1", "case2", "case3")
            for law, params in LAW_SETTINGS]
    inclined = [f"orbit.inclination_rad={INCLINATION_RAD!r}"]
    runs += [("case1", "ancf", law, params, INCLINED_ORBITS * period_s, inclined)
             for law, params in (LAW_SETTINGS[1], LAW_SETTINGS[-2])]
    return runs


ROWS_FILE = "rows.jsonl"  #: the study's rows in ``run_root/price/``, one JSON object a line


def study_row(case, model, law, params, duration_s, overrides=()):
    """One run of :func:`study_runs` as its row (:func:`row_dict` of :func:`price_row`, with
    ``inclination_deg``): the task the reproduction hands a worker."""
    row = row_dict(price_row(case, model, law, params, duration_s, overrides))
    row["inclination_deg"] = (math.degrees(INCLINATION_RAD)
                              if any("inclination" in o for o in overrides) else 0.0)
    return row


def write_price(run_root, rows):
    """Write the study's rows (in :func:`study_runs`' order) to ``run_root/price/rows.jsonl``;
    the rows."""
    out_dir = Path(run_root) / "price"
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / ROWS_FILE).write_text("".join(json.dumps(row) + "\n" for row in rows))
    return rows


def read_price(run_root):
    """The rows an earlier :func:`write_price` left in ``run_root``.

    Raises
    ------
    InputError
        If the rows file is missing.
    """
    path = Path(run_root) / "price" / ROWS_FILE
    if not path.is_file():
        raise InputError(f"{path} is missing: run the reproduction without --report-only first")
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def _label(row):
    return row["law"] + (f" ({row['setting']})" if row["setting"] else "")


def plot_price(rows, path):
    """Deorbit rate against the largest angle from orbit 3 on, one panel per model."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    flat = [r for r in rows if not r.get("inclination_deg")]
    models = sorted({r["model"] for r in flat})
    fig, axes = plt.subplots(1, len(models), figsize=(6.5 * len(models), 5), squeeze=False)
    labels = sorted({_label(r) for r in flat})
    markers = "osD^v<>ph*"
    for ax, model in zip(axes[0], models):
        for i, label in enumerate(labels):
            points = [(r["angle_max_from_orbit_3_deg"], r["deorbit_rate_m_per_orbit"])
                      for r in flat if r["model"] == model and _label(r) == label
                      and r["deorbit_rate_m_per_orbit"] is not None]
            if points:
                x, y = zip(*points)
                ax.scatter(x, y, marker=markers[i % len(markers)], label=label)
        for limit in ANGLE_LIMITS_DEG:
            ax.axvline(limit, color="0.7", lw=0.8, ls="--")
        ax.set_xscale("log")
        ax.set_xlabel("largest angle from the vertical from orbit 3 on (deg)")
        ax.set_ylabel("deorbit rate (m of semi-major axis per orbit)")
        ax.set_title(f"{model}, Cases 1-3 captured at the main satellite")
    if axes[0][-1].get_legend_handles_labels()[0]:
        axes[0][-1].legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _num(value, digits=1):
    return "-" if value is None else f"{value:.{digits}f}"


def price_markdown(rows, figure=None):
    """The report's section: the table, the fastest deorbit under each angle, the inclined
    orbit and the done-when of issue 16, from the rows."""
    flat = [r for r in rows if not r.get("inclination_deg")]
    always = {(r["case"], r["model"], r.get("inclination_deg", 0.0)):
              r["deorbit_rate_m_per_orbit"] for r in rows if r["law"] == "always_on"}
    body = []
    for r in rows:
        ref = always.get((r["case"], r["model"], r.get("inclination_deg", 0.0)))
        share = (100 * r["deorbit_rate_m_per_orbit"] / ref
                 if ref and r["deorbit_rate_m_per_orbit"] is not None else None)
        energy = r["energy_per_orbit"]
        trend = ("-" if len(energy) < 2 or r["energy_trend"] is None else
                 f"{'falls every orbit' if r['energy_falls_every_orbit'] else 'not monotone'}, "
                 f"last/first {r['energy_trend']:.3g}")
        body.append([r["case"] + (" (51.6 deg)" if r.get("inclination_deg") else ""),
                     r["model"], r["law"], r["setting"] or "-",
                     _num(r["deorbit_rate_m_per_orbit"]), _num(share), f"{r['duty']:.3f}",
                     _num(r["angle_max_from_orbit_3_deg"], 2), trend, r["error"][:60] or "ok"])
    header = ["case", "model", "law", "setting", "deorbit rate (m/orbit)", "% of always-on",
              "mean duty", "largest angle from orbit 3 (deg)", "H about the vertical",
              "status"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in body]
    out = ["", "## The price of a quiet tether (beyond the paper)", "",
           "Every law with a few settings of its knob, on each Case captured at the main "
           "satellite (inertial speed), six orbits of the initial period from the capture, "
           "ANCF (N = 20, generalized-alpha, 1 s) and dumbbell, 1 s control period, run by "
           "`edt_sim_ros.reproduce.driver.run_law` (`Simulation.switch_fraction` set to the "
           "law's answer; libration_modulator answers the sigma-delta switch of its fraction, "
           "which on this 1 s grid is the same run as the fraction itself, tested). Deorbit rate: the orbit-mean osculating "
           "semi-major axis lost per orbit from the first to the last complete orbit. H: the "
           "chord's libration energy about the local vertical (from node positions and "
           "velocities), mean per complete orbit.", "", "\n".join(lines)]
    if figure:
        out += ["", f"![deorbit rate against the angle from the vertical]({figure})"]
    out += ["", "Fastest deorbit that keeps the largest angle from orbit 3 on below a limit in "
            "all three Cases (the slowest of the three Cases' rates):", ""]
    for model in sorted({r["model"] for r in flat}):
        model_rows = [PriceRow(**{k: r[k] for k in PriceRow._fields}) for r in flat
                      if r["model"] == model]
        for limit in ANGLE_LIMITS_DEG:
            best = fastest_under(model_rows, limit)
            if best is None:
                out.append(f"- {model}, below {limit:g} deg: no law")
                continue
            rate, (law, setting) = best
            share = min(r["deorbit_rate_m_per_orbit"] / always[(r["case"], model, 0.0)]
                        for r in flat if r["model"] == model and r["law"] == law
                        and r["setting"] == setting)
            out.append(f"- {model}, below {limit:g} deg: {law} {setting or '(defaults)'}, "
                       f"{rate:.1f} m/orbit in its slowest Case; at least {100 * share:.1f} % "
                       "of always-on's rate in each Case")
            if model == "ancf" and limit == 1.0:
                done = share >= 0.05
                out.append(f"  - issue 16's done-when (below 1 deg from orbit 3 in Cases 1-3 "
                           f"on the ANCF at >= 5 % of always-on's rate): "
                           f"{'met' if done else 'not met'} by this law")
    return "\n".join(out)
