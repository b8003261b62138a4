"""The sweeps behind each section of the paper (Jang et al. 2025, Section 4).

Each study is a sweep file's content (:func:`edt_sim_ros.sweep.spec.sweep_from_dict`), so
anything here can be run alone with ``./edt sweep`` from the same YAML.  Numerical settings are
the scenario defaults except ``electro.update_period_s = 1``: the coupled convergence study
(``python -m bench.convergence``, README "Convergence") moves the libration amplitude by 0.001 %
and the mean current by 0.002 % against recomputing the force every RK4 step, at a third of the
cost.

* 4.1: the reference system over one orbit, ANCF against the dumbbell, current on (Figures 4,
  5, 7);
* 4.2: tether length 5, 10, 20 km and diameter 0.5, 1, 1.5 mm, one orbit, current on (Figures
  9, 11), the diameter sweep for both models (the dumbbell is the rigid reference against which
  the ANCF's "intervals of reduced current" are measured);
* 4.3: the three capture cases (Table 2) under the four readings of the capture (node main or
  sub, speed inertial or relative to the node), uncontrolled, in the dumbbell; then each case
  under the reading that keeps the tether from tumbling (main, inertial; the readings study
  shows it is the only one) with every law, six orbits, ANCF (Figure 12);
* price: no sweep (:mod:`edt_sim_ros.reproduce.price` runs its laws through one driver);
* deorbit: no sweep either (:mod:`edt_sim_ros.reproduce.deorbit` runs its deorbits as Dask
  tasks of the closed loop with per-orbit records, no bags).
"""

from edt_controller_ros.laws import LAWS

#: The sections, in report order ("price": the price of a quiet tether, beyond the paper,
#: :mod:`edt_sim_ros.reproduce.price`; it runs through its own driver, not a sweep).
SECTIONS = ("4.1", "4.2", "4.3", "price")
#: Sections with a report file of their own, run only when named (not by "all", not in
#: REPORT.md): the deorbit study of issue 18 (:mod:`edt_sim_ros.reproduce.deorbit`, DEORBIT.md).
OWN_REPORT_SECTIONS = ("deorbit",)
#: The laws compared in Section 4.3, in the order of the report's tables. ``libration_damper``
#: is ``energy_rate`` with its default options (tests/test_energy_rate.py: they decide the same
#: at every state), so it is left out here; the price section runs both, energy_rate with a
#: dwell, where they differ.
LAW_ORDER = ("passive", "on_off", "always_on", "energy_rate")
#: The capture readings of Section 4.3 (MODEL.md "Debris capture").
READINGS = {"capture.node": ["main", "sub"], "capture.speed_frame": ["inertial", "relative"]}
#: The reading the law comparison runs under (justified by the readings study).
CAPTURE_READING = ["capture.node=main", "capture.speed_frame=inertial"]
CASES = ("case1", "case2", "case3")

_SETTINGS = ["electro.update_period_s=1"]
_QUICK = ["tether.elements=4"]


def laws():
    """The laws of :data:`LAW_ORDER` that are registered (a missing one is reported as such)."""
    return [name for name in LAW_ORDER if name in LAWS]


def _length(quick, orbits, quick_s):
    return {"duration_s": quick_s} if quick else {"orbits": orbits}


def sweeps(section, quick=False):
    """The sweep trees of one section: ``[(name, tree), ...]``.

    Every study keeps its runs' series (``keep: series``), not bags: the report reads only the
    series (:mod:`edt_sim_ros.analysis.series_file`, the arrays the bags' analysis would read,
    bit for bit), and recording a bag costs about three times the run's physics.

    Parameters
    ----------
    section : str
        One of :data:`SECTIONS`.
    quick : bool
        Very short runs of a coarse tether (a smoke test of the whole pipeline, not results).
    """
    return [(name, {**tree, "keep": "series"}) for name, tree in _trees(section, quick)]


def _trees(section, quick):
    base = _SETTINGS + (_QUICK if quick else [])
    if section == "4.1":
        return [("s41_models", {
            "name": "s41_models", "scenario": "reference", **_length(quick, 1, 120),
            "set": base, "controllers": ["always_on"],
            "runs": [{"label": "ancf", "set": ["model=ancf"]},
                     {"label": "dumbbell", "set": ["model=dumbbell"]},
                     {"label": "dumbbell_uniform_load",
                      "set": ["model=dumbbell", "electro.dumbbell_load=uniform"]}]})]
    if section == "4.2":
        return [
            ("s42_length", {"name": "s42_length", "scenario": "reference",
                            **_length(quick, 1, 120), "set": base, "controllers": ["always_on"],
                            "grid": {"tether.length_m": [5000.0, 10000.0, 20000.0]},
                            "plots": ["current_mean_a", "force_mean_n"]}),
            ("s42_diameter", {"name": "s42_diameter", "scenario": "reference",
                              **_length(quick, 1, 120), "set": base,
                              "controllers": ["always_on"],
                              "grid": {"model": ["ancf", "dumbbell"],
                                       "tether.diameter_m": [0.0005, 0.001, 0.0015]},
                              "plots": ["current_mean_a", "force_mean_n"]})]
    if section == "4.3":
        trees = []
        for case in CASES:
            trees.append((f"s43_{case}_readings", {
                "name": f"s43_{case}_readings", "scenario": case, **_length(quick, 3, 200),
                "set": base + ["model=dumbbell"], "controllers": ["passive"],
                "grid": READINGS, "plots": ["libration_amplitude_max_deg"]}))
        for case in CASES:
            trees.append((f"s43_{case}_laws", {
                "name": f"s43_{case}_laws", "scenario": case, **_length(quick, 6, 300),
                "set": base + CAPTURE_READING, "controllers": laws(),
                "plots": ["libration_amplitude_max_deg", "switch_on_fraction"]}))
        return trees
    if section == "price":
        return []
    raise ValueError(f"unknown section {section!r}; known: {', '.join(SECTIONS)}")
