"""The paper's claims, judged from the reproduction's sweeps (rows and the runs' series).

Each judge takes the results of the sweeps it needs and returns a :class:`Claim`: what the paper
says, the figure, our numbers, a :class:`Verdict` and why.  A claim is never tuned into holding:
the thresholds that decide "similar", "constant" or "settles" are written here, once, next to the
claim, and the numbers behind each verdict are in the claim's text.
"""

import enum
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from edt_sim_ros.analysis import load_run
from edt_sim_ros.analysis.series_file import read_series
from edt_sim_ros.reproduce.studies import CASES, LAW_ORDER

#: "Similar" mean currents (claim 1): within this relative difference.
SIMILAR_REL = 0.05
#: "Constant" uncontrolled amplitude (claim 5): per-orbit amplitudes within this fraction of
#: their mean.
CONSTANT_REL = 0.10
#: An interval of "reduced current" (claim 4): the ANCF current below the rigid dumbbell's (same
#: diameter, same time) by more than this fraction.
REDUCED_REL = 0.01
#: Settling (claims 5, 6): every later local maximum of the libration angle below this, deg
#: (the paper's "converges to below 1 deg"; analysis.metrics.SETTLE_THRESHOLD_DEG).
SETTLE_DEG = 1.0


class Verdict(enum.Enum):
    """How a claim fared."""

    HOLDS = "holds"
    DOES_NOT_HOLD = "does not hold"
    INTERPRETATION = "holds only under an interpretation"
    UNJUDGED = "cannot be judged from these runs"
    NOT_RUN = "not run"


@dataclass(frozen=True)
class Claim:
    """One row of the claims table."""

    number: str  # "1", "2a", ...
    claim: str  # what the paper says
    figure: str  # where
    ours: str  # our numbers
    verdict: Verdict
    why: str


class Results:
    """The reproduction's sweeps: ``{name: (rows, out_dir)}``, with lookups by label/controller."""

    def __init__(self, sweeps):
        self.sweeps = dict(sweeps)
        self._series = {}  # path -> RunSeries: claims and figures read each run once

    def has(self, *names):
        return all(name in self.sweeps for name in names)

    def rows(self, name):
        return self.sweeps[name][0]

    def row(self, name, **match):
        """The ok row of sweep ``name`` whose columns equal ``match``; None if there is none."""
        for row in self.rows(name):
            if row.get("status") == "ok" and all(row.get(k) == v for k, v in match.items()):
                return row
        return None

    def series(self, name, row):
        """The :class:`~edt_sim_ros.analysis.RunSeries` of what a row's run kept (its series
        file, ``keep: series``, or its bag), read once."""
        path = Path(self.sweeps[name][1]) / row["bag"]
        if path not in self._series:
            self._series[path] = read_series(path) if path.suffix == ".npz" else load_run(path)
        return self._series[path]


def _not_run(number, claim, figure, what):
    """A claim whose runs failed (their rows say why)."""
    return Claim(number, claim, figure, "-", Verdict.NOT_RUN, f"{what} failed (see the sweep's "
                 "table for the error)")


def _not_selected(number, claim, figure, section):
    """A claim of a section this reproduction did not run (``--section``)."""
    return Claim(number, claim, figure, "-", Verdict.NOT_RUN, f"Section {section} was not part "
                 "of this reproduction (--section)")


def _fmt_list(values, digits=2):
    return "[" + ", ".join("-" if v is None else f"{v:.{digits}f}" for v in values) + "]"


# --- Section 4.1 ------------------------------------------------------------------------------
def claim_1(results):
    text, fig = "ANCF and dumbbell mean currents over one orbit are similar", "Fig. 5"
    if not results.has("s41_models"):
        return _not_selected("1", text, fig, "4.1")
    ancf = results.row("s41_models", label="ancf")
    rod = results.row("s41_models", label="dumbbell")
    if ancf is None or rod is None:
        return _not_run("1", text, fig, "an ANCF or dumbbell run of Section 4.1")
    rel = ancf["current_mean_a"] / rod["current_mean_a"] - 1
    verdict = Verdict.HOLDS if abs(rel) < SIMILAR_REL else Verdict.DOES_NOT_HOLD
    return Claim("1", text, fig, f"ANCF {ancf['current_mean_a']:.4f} A, dumbbell "
                 f"{rod['current_mean_a']:.4f} A ({100 * rel:+.3f} %)", verdict,
                 f"'similar' taken as within {100 * SIMILAR_REL:g} %; both solve the same OML "
                 "problem on almost the same geometry, the ANCF with E_m per element")


def _claim_2_rows(results):
    """(ancf, exact dumbbell, uniform-load dumbbell) largest angles of Section 4.1, deg; None
    for a missing run."""
    rows = [results.row("s41_models", label=label)
            for label in ("ancf", "dumbbell", "dumbbell_uniform_load")]
    return [None if r is None else r["libration_amplitude_max_deg"] for r in rows]


def claim_2a(results):
    """The ordering of Fig. 7, against the paper's dumbbell (a uniform load: half the resultant
    on each end)."""
    text = ("the ANCF model shows a larger libration amplitude than the dumbbell (the paper's: "
            "a uniform load)")
    fig = "Fig. 7"
    if not results.has("s41_models"):
        return _not_selected("2a", text, fig, "4.1")
    ancf, _, uniform = _claim_2_rows(results)
    if ancf is None or uniform is None:
        return _not_run("2a", text, fig, "the ANCF or uniform-load dumbbell run of Section 4.1")
    ours = f"ANCF {ancf:.3f} deg, dumbbell with a uniform load {uniform:.3f} deg"
    if ancf > uniform:
        return Claim("2a", text, fig, ours, Verdict.HOLDS, "the ordering of Fig. 7 is reproduced "
                     "against a dumbbell loaded as the paper's (half the resultant on each end)")
    return Claim("2a", text, fig, ours, Verdict.DOES_NOT_HOLD, "the uniform-load dumbbell "
                 "librates as much as the ANCF or more")


def claim_2b(results):
    """The paper's cause of Fig. 7: the tether's flexibility. Tested against the dumbbell with
    the exact generalised forces of the same current profile (MODEL.md "Dumbbell model")."""
    text = "the larger amplitude comes from the tether's flexibility"
    fig = "Fig. 7"
    if not results.has("s41_models"):
        return _not_selected("2b", text, fig, "4.1")
    ancf, exact, uniform = _claim_2_rows(results)
    if ancf is None or exact is None:
        return _not_run("2b", text, fig, "an ANCF or dumbbell run of Section 4.1")
    ours = (f"ANCF {ancf:.3f} deg, rigid dumbbell with the exact load {exact:.3f} deg "
            f"({100 * (ancf / exact - 1):+.1f} %)")
    if ancf > exact:
        return Claim("2b", text, fig, ours, Verdict.HOLDS, "with the same load the flexible "
                     "tether librates more than the rigid one")
    why = ("with the same load the rigid dumbbell librates as much as the flexible tether "
           "(slightly more: it leaves out the tether's own inertia), so flexibility is not the "
           "cause")
    if uniform is not None and ancf > uniform:
        why += ("; the paper's difference appears when the dumbbell's load is taken uniform (its "
                "moment about the centre of mass is then ~22 % too small: the current rises "
                "from zero at the anode), the likely cause of Fig. 7")
    return Claim("2b", text, fig, ours, Verdict.DOES_NOT_HOLD, why)


# --- Section 4.2 ------------------------------------------------------------------------------
def _by_value(results, name, key, values, **match):
    return [results.row(name, **{key: v}, **match) for v in values]


def claim_3(results):
    text = ("current and force grow with length (5, 10, 20 km); the force grows more than the "
            "current from 10 to 20 km")
    fig = "Fig. 9"
    lengths = (5000.0, 10000.0, 20000.0)
    if not results.has("s42_length"):
        return _not_selected("3", text, fig, "4.2")
    rows = _by_value(results, "s42_length", "tether.length_m", lengths)
    if any(r is None for r in rows):
        return _not_run("3", text, fig, "a run of the length sweep")
    current = [r["current_mean_a"] for r in rows]
    force = [r["force_mean_n"] for r in rows]
    grows = all(b > a for a, b in zip(current, current[1:])) and all(
        b > a for a, b in zip(force, force[1:]))
    more = force[2] / force[1] > current[2] / current[1]
    ours = (f"I_av {_fmt_list(current, 3)} A, |F| {_fmt_list(force, 3)} N; 10 -> 20 km: current "
            f"x{current[2] / current[1]:.2f}, force x{force[2] / force[1]:.2f}")
    verdict = Verdict.HOLDS if grows and more else Verdict.DOES_NOT_HOLD
    return Claim("3", text, fig, ours, verdict,
                 "the force is the current times the length (F ~ I_av L B), so it grows faster "
                 "than the current" if verdict is Verdict.HOLDS else
                 "see the numbers: the trend is not monotonic or the force does not outgrow the "
                 "current")


def reduced_current(results, diameter_m):
    """(largest deficit, time fraction with a deficit > REDUCED_REL) of the ANCF current
    against the dumbbell's at one diameter, or None when a run is missing."""
    ancf = results.row("s42_diameter", model="ancf", **{"tether.diameter_m": diameter_m})
    rod = results.row("s42_diameter", model="dumbbell", **{"tether.diameter_m": diameter_m})
    if ancf is None or rod is None:
        return None
    a = results.series("s42_diameter", ancf)
    b = results.series("s42_diameter", rod)
    count = min(len(a), len(b))
    on = (a.current_a[1:count] > 0) & (b.current_a[1:count] > 0)
    deficit = 1.0 - a.current_a[1:count][on] / b.current_a[1:count][on]
    if deficit.size == 0:
        return None
    return float(deficit.max()), float(np.mean(deficit > REDUCED_REL))


def claim_4(results):
    text = ("current grows with diameter (0.5, 1, 1.5 mm); at 1.5 mm, intervals of reduced "
            "current appear as the tether deforms")
    fig = "Fig. 11"
    diameters = (0.0005, 0.001, 0.0015)
    if not results.has("s42_diameter"):
        return _not_selected("4", text, fig, "4.2")
    rows = _by_value(results, "s42_diameter", "tether.diameter_m", diameters, model="ancf")
    if any(r is None for r in rows):
        return _not_run("4", text, fig, "an ANCF run of the diameter sweep")
    current = [r["current_mean_a"] for r in rows]
    grows = all(b > a for a, b in zip(current, current[1:]))
    reduced = [reduced_current(results, d) for d in diameters]
    parts = [f"I_av {_fmt_list(current, 3)} A"]
    for d, r in zip(diameters, reduced):
        if r is not None:
            parts.append(f"{1e3 * d:g} mm: largest shortfall of the ANCF current against the "
                         f"dumbbell's {100 * r[0]:+.2f} %, more than {100 * REDUCED_REL:g} % "
                         f"short {100 * r[1]:.1f} % of the time")
    ours = "; ".join(parts)
    if not grows:
        return Claim("4", text, fig, ours, Verdict.DOES_NOT_HOLD, "the current does not grow with "
                     "the diameter")
    if reduced[2] is None or reduced[0] is None:
        return Claim("4", text, fig, ours, Verdict.NOT_RUN, "the dumbbell reference runs are "
                     "missing, so the reduced-current intervals were not measured")
    if reduced[2][1] > 0 and reduced[2][1] > reduced[0][1]:
        return Claim("4", text, fig, ours, Verdict.HOLDS, "a thicker tether collects more (OML: "
                     "I ~ d) and carries a larger Lorentz load, which bends it: its elements "
                     "tilt away from the rigid line and their E_m falls")
    return Claim("4", text, fig, ours, Verdict.DOES_NOT_HOLD,
                 "the growth with diameter holds; intervals where the flexible tether carries "
                 f"less than the rigid one by more than {100 * REDUCED_REL:g} % do not appear at "
                 "1.5 mm: the tether bows under the Lorentz load (Figure 4), but tilting its "
                 "elements by a few degrees changes their E_m = (v_rel x B) . e_t only by the "
                 "cosine of the tilt")


# --- Section 4.3 ------------------------------------------------------------------------------
def _amplitudes(row):
    """Largest libration angle per complete orbit, deg; a run shorter than an orbit (the quick
    smoke run) gives its largest angle overall as its only entry."""
    amplitudes = [a for a in row["libration_amplitude_deg_per_orbit"] if a is not None]
    return amplitudes or [row["libration_amplitude_max_deg"]]


def _is_constant(row):
    amplitudes = _amplitudes(row)
    mean = float(np.mean(amplitudes))
    return (max(amplitudes) - min(amplitudes)) <= CONSTANT_REL * mean


@dataclass(frozen=True)
class Tilt:
    """The pitch equilibrium of a run with the switch closed, and what drives it."""

    predicted_deg: float  # theta_eq from the mean moment: sin 2 theta_eq = 2 Q / (3 I n^2)
    measured_deg: float  # the run's mean in-plane angle (the centre of its oscillation)
    moment_periods_s: tuple  # the strongest periods of Q(t) - mean, s, strongest first
    moment_variation: float  # std of Q(t) over |mean Q|


def equilibrium_tilt(results, name, row, scenario):
    """The :class:`Tilt` of a run with the switch closed, or None without the moment or nodes.

    theta_eq from the mean in-plane closed-circuit moment Q about the centre of mass
    (/edt/lorentz_torque, ``torque_closed_eci_nm``, on the orbit normal), the inertia I of the post-capture masses about
    the centre of mass (tether mass lumped at the nodes) and n from /edt/com (MODEL.md); the
    periods of Q's variation from its spectrum (Hann window).
    """
    series = results.series(name, row)
    measured = float(np.degrees(np.mean(series.in_plane_rad)))
    tau = series.torque_closed_eci_nm
    if tau is None or series.nodes_eci_m is None:
        return None
    count = len(series)
    r, v = series.r_com_eci_m, series.v_com_eci_mps
    h = np.cross(r, v)
    n = np.linalg.norm(h, axis=1) / np.einsum("ij,ij->i", r, r)
    h_hat = h / np.linalg.norm(h, axis=1)[:, None]
    q = np.einsum("ij,ij->i", tau, h_hat)
    masses = lumped_masses(scenario, series.nodes_eci_m.shape[1])
    rel = series.nodes_eci_m - r[:, None, :]
    inertia = np.einsum("k,tkj,tkj->t", masses, rel, rel)
    ratio = float(np.mean(2 * q / (3 * inertia * n ** 2)))
    # a positive moment about the orbit normal turns the tether so that the sub-satellite
    # (below the main) trails: a negative pitch in MODEL.md's convention
    predicted = -math.degrees(0.5 * math.asin(max(-1.0, min(1.0, ratio))))
    variation = q - q.mean()
    spectrum = np.abs(np.fft.rfft(variation * np.hanning(count)))
    frequency_hz = np.fft.rfftfreq(count, float(np.mean(np.diff(series.t_s))))
    strongest = [i for i in np.argsort(spectrum)[::-1] if frequency_hz[i] > 0][:3]
    return Tilt(predicted, measured, tuple(float(1 / frequency_hz[i]) for i in strongest),
                float(q.std() / abs(q.mean())))


def lumped_masses(scenario, n_nodes):
    """Post-capture node masses, kg: the end masses, the debris at its node, the tether's mass
    rho A L spread as l_e per element (half to each of its nodes)."""
    tether = scenario.tether
    masses = np.zeros(n_nodes)
    if n_nodes > 2:
        per_element = tether.density_kg_m3 * math.pi * tether.diameter_m ** 2 / 4 * (
            tether.length_m / (n_nodes - 1))
        masses[:-1] += per_element / 2
        masses[1:] += per_element / 2
    masses[0] += scenario.main.mass_kg
    masses[-1] += scenario.sub.mass_kg
    if scenario.capture.enabled:
        masses[0 if scenario.capture.node == "main" else -1] += scenario.capture.mass_kg
    return masses


#: A reading "tumbles" when its largest libration angle passes this, deg.
TUMBLE_DEG = 90.0


def orbits_to_damp(row, threshold_deg=SETTLE_DEG):
    """The first complete orbit (1-based) from which the pitch oscillation about its mean stays
    below ``threshold_deg``; None if it never does (the oscillation's settling, as opposed to
    the angle from the vertical's)."""
    oscillation = [v for v in row["libration_oscillation_deg_per_orbit"] if v is not None]
    for k in range(len(oscillation)):
        if all(v < threshold_deg for v in oscillation[k:]):
            return k + 1
    return None


def bounded_readings(summary):
    """The capture readings whose largest angle stays below :data:`TUMBLE_DEG` in every case."""
    readings = set.intersection(*(set(values) for values in summary.values())) if summary else set()
    return sorted(r for r in readings if all(summary[c][r] < TUMBLE_DEG for c in summary))


def readings_summary(results):
    """{case: {(node, frame): max libration deg}} of the capture-readings study."""
    out = {}
    for case in CASES:
        name = f"s43_{case}_readings"
        if not results.has(name):
            continue
        out[case] = {(row["capture.node"], row["capture.speed_frame"]):
                     row["libration_amplitude_max_deg"] for row in results.rows(name)
                     if row.get("status") == "ok"}
    return out


def claim_5(results, best_law="energy_rate"):
    """Claim 5, answered for the paper's law and for ``best_law``, each for the angle from the
    vertical (settles below 1 deg) and for the oscillation about the mean (falls below 1 deg
    for good, :func:`orbits_to_damp`).  The verdict is the paper's law's: it holds if the angle
    settles, holds under an interpretation if only the oscillation does."""
    text = ("after each capture, without current the amplitude stays constant; with the on-off "
            "law it decreases and settles below 1 deg")
    fig = "Fig. 12"
    names = [f"s43_{case}_laws" for case in CASES]
    if not results.has(*names):
        return _not_selected("5", text, fig, "4.3")
    parts, constant = [], True
    settles = {"on_off": True, best_law: True}
    damps = {"on_off": True, best_law: True}
    for case, name in zip(CASES, names):
        passive = results.row(name, controller="passive")
        if passive is None or results.row(name, controller="on_off") is None:
            return _not_run("5", text, fig, f"a passive or on_off run of {case}")
        constant &= _is_constant(passive)
        part = [f"{case}: passive {_fmt_list(_amplitudes(passive))} deg"]
        for law in settles:
            row = results.row(name, controller=law)
            if row is None:
                settles[law] = damps[law] = None
                continue
            settles[law] = settles[law] and row["settle_time_s"] is not None
            damps[law] = damps[law] and orbits_to_damp(row) is not None
            part.append(f"{law} angle {_fmt_list(_amplitudes(row))} deg, oscillation "
                        f"{_fmt_list(row['libration_oscillation_deg_per_orbit'])} deg")
        parts.append("; ".join(part))

    def answer(law):
        if settles[law] is None:
            return f"{law}: not run"
        angle = "settles" if settles[law] else "does not settle"
        oscillation = "falls below it for good" if damps[law] else "does not fall below it"
        return (f"{law}: the angle from the vertical {angle} below {SETTLE_DEG:g} deg, the "
                f"oscillation about the mean {oscillation}")

    why = ["without current the amplitude is constant" if constant else
           "without current the amplitude is not constant", answer("on_off"), answer(best_law)]
    if not settles["on_off"]:
        why.append("the paper's law C_l = F_l . v_G <= 0 keeps the switch closed always: for a "
                   "straight tether F . v_rel = -I_av L E_m < 0 whenever current flows, and in "
                   "an equatorial orbit omega_E x r_G is parallel to v_G (tests/"
                   "test_energy_rate.py), so it is always-on: the "
                   "one-signed moment moves the pitch equilibrium to theta_eq and the switch-on "
                   "excites an oscillation about it (below)")
    if damps.get(best_law) and not settles.get(best_law):
        last = [_amplitudes(results.row(name, controller=best_law))[-1] for name in names]
        why.append(f"{best_law} leaves the angle from the vertical at {min(last):.1f}-"
                   f"{max(last):.1f} deg in the last orbit: the roll the current excites, which "
                   "the law does not remove, and the tilt while the current flows")
    if not constant:
        verdict = Verdict.DOES_NOT_HOLD
    elif settles["on_off"]:
        verdict = Verdict.HOLDS
    elif damps["on_off"]:
        verdict = Verdict.INTERPRETATION
    else:
        verdict = Verdict.DOES_NOT_HOLD
    return Claim("5", text, fig, "; ".join(parts), verdict, "; ".join(why))


def claim_6(results):
    """The paper: Case 2 settles more slowly than Case 1; Case 3's uncontrolled amplitude
    exceeds Cases 1 and 2, and it settles more slowly. The amplitudes are judged from the
    passive runs; the settling with the paper's law (the angle from the vertical below 1 deg,
    ``settle_time_s``) cannot be judged when that law never settles in some case."""
    text = ("Case 2 (100 kg) settles more slowly than Case 1; Case 3 (7900 m/s) has a larger "
            "uncontrolled amplitude than Cases 1 and 2 and settles more slowly")
    fig = "Fig. 12"
    names = [f"s43_{case}_laws" for case in CASES]
    if not results.has(*names):
        return _not_selected("6", text, fig, "4.3")
    passive = [results.row(n, controller="passive") for n in names]
    paper = [results.row(n, controller="on_off") for n in names]
    if any(r is None for r in passive + paper):
        return _not_run("6", text, fig, "a passive or on_off run of Section 4.3")
    amplitude = [r["libration_amplitude_max_deg"] for r in passive]
    settle = [r["settle_time_s"] for r in paper]
    times = ", ".join("never" if t is None else f"{t:.0f} s" for t in settle)
    ours = (f"uncontrolled amplitude {_fmt_list(amplitude)} deg (cases 1-3); on_off settle time "
            f"[{times}]")
    largest = amplitude[2] > amplitude[0] and amplitude[2] > amplitude[1]
    why = [f"Case 3's uncontrolled amplitude is {'' if largest else 'not '}larger than those of "
           f"Cases 1 and 2 ({amplitude[2]:.2f} against {amplitude[0]:.2f} and "
           f"{amplitude[1]:.2f} deg)",
           f"Case 2's is {amplitude[1] / amplitude[0]:.2f} times Case 1's (captured at the 10 t "
           "main satellite, the impulse and so the amplitude scale with the debris mass)"]
    if not largest:
        return Claim("6", text, fig, ours, Verdict.DOES_NOT_HOLD, "; ".join(why))
    if any(t is None for t in settle):
        why.append("the settling cannot be judged: the paper's law never brings the angle "
                   "from the vertical below 1 deg in some case")
        return Claim("6", text, fig, ours, Verdict.UNJUDGED, "; ".join(why))
    ordered = settle[1] > settle[0] and settle[2] > settle[0]
    why.append(f"with the paper's law Cases 2 and 3 settle {'' if ordered else 'not '}later "
               "than Case 1")
    return Claim("6", text, fig, ours, Verdict.HOLDS if ordered else Verdict.DOES_NOT_HOLD,
                 "; ".join(why))


def judge(results):
    """Every claim, in order.

    Parameters
    ----------
    results : Results

    Returns
    -------
    list of Claim
    """
    return [claim_1(results), claim_2a(results), claim_2b(results), claim_3(results),
            claim_4(results), claim_5(results), claim_6(results)]


__all__ = ["Claim", "LAW_ORDER", "Results", "Tilt", "Verdict", "equilibrium_tilt", "judge",
           "lumped_masses", "readings_summary", "reduced_current"]
