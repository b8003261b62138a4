"""Benchmark of the OML current solver: one solve of the 20-element reference tether, and the
shots and time per solve along a deorbit-like sequence of warm-started solves.

Reference system of MODEL.md (L = 10 km, d = 0.5 mm, sigma_c = 3.5e7 S/m, N_e = 1e11 m^-3,
O+ ions) in LEO fields E_m from 0.10 to 0.20 V/m along the tether, with a non-ideal emitter
(V_CC = 50 V, Z_T = 100 ohm) so that an ion-collecting segment exists.  "cold" solves from
no guess; "warm" starts from the anode potential of a field 0.1 % weaker, as the simulator
does from its previous step (E_m changes by about 6e-4 per second along an orbit).

The sequence (:func:`deorbit_like_sequence`, also tests/test_oml.py's): 3000 solves at 1 s
steps on the deorbit's Case 1 tether (10 km, d = 1 mm, ideal emitter, 40 steps), E_m and N_e
varying over an orbit as along deorbit2027 at 450 km (N_e 0.9e11-5.1e11 m^-3), warm-started
as the simulator does (core/electrodynamics.py's quadratic guess and the solve's memory);
"dense" multiplies N_e by 10/3, where F jumps at the root (l = L/L* > 4).  The target is 3
shots per solve on average.
Run: ``python -m bench.oml`` from the repository root.
"""

import math
import time

import numpy as np

from bench.common import Target, median_seconds
from edt_sim_ros.core.electrodynamics import _anode_guess, _remember_anode
from edt_sim_ros.core.oml import (DEFAULT_STEPS, ION_MASS_O_PLUS_KG, OmlStatus, solve_oml,
                                  solve_oml_profile)

N_ELEM = 20
REPEATS = 5000
LIMIT_US = 50.0
SHOTS_LIMIT = 3.0  # shots per solve along the sequence (the deorbit's target)
SEQUENCE_STEPS = 40  # the simulator's RK4 steps per shot (electrodynamics.DEFAULT_OML_STEPS)


def deorbit_like_sequence(n_elem, density_m3, n_solves=3000):
    """E_m (V/m) and N_e (m^-3) of ``n_solves`` solves 1 s apart, (n_solves, n_elem) each:
    E_m 0.08-0.14 V/m and N_e from 0.3 to 1.7 times ``density_m3`` over an orbit of 5640 s
    (3e11: the deorbit's range at 450 km, F10.7 150), slightly graded along the tether."""
    phase = 2.0 * math.pi * np.arange(n_solves) / 5640.0
    along = (np.arange(n_elem) + 0.5) / n_elem
    field = (0.11 + 0.03 * np.sin(phase))[:, None] * (1.0 + 0.05 * (along - 0.5))
    density = (density_m3 * (1.0 + 0.7 * np.sin(phase + 1.0)))[:, None] * (1.0 + 0.02 * along)
    return field, density


def solve_sequence(n_elem, density_m3):
    """Solve :func:`deorbit_like_sequence` warm-started as the simulator does; return the
    total shots and the number of solves (every solve must succeed with a current)."""
    diameter_m = 1e-3
    resistance = 4.0 / (3.5e7 * math.pi * diameter_m ** 2)
    fields, densities = deorbit_like_sequence(n_elem, density_m3)
    lengths = np.full(n_elem, 10_000.0 / n_elem)
    warm, memory, shots = np.full(6, math.nan), np.full(2, math.nan), np.zeros(1)
    arrays = (np.empty(n_elem), np.empty(n_elem), np.empty(n_elem + 1), np.empty(n_elem + 1))
    for k in range(len(fields)):
        status, anode_v, cathode_a, _, _ = solve_oml_profile(
            fields[k], lengths, densities[k], diameter_m, resistance, ION_MASS_O_PLUS_KG, 0.0,
            0.0, SEQUENCE_STEPS, _anode_guess(warm, float(k)), *arrays, memory, shots)
        if status != OmlStatus.OK or not cathode_a > 0.0:
            raise RuntimeError(f"sequence solve {k} failed with {OmlStatus(status).name}")
        _remember_anode(warm, float(k), anode_v)
    return shots[0], len(fields)


def run():
    """Return the OML targets: microseconds per solve, cold and warm-started; shots and
    microseconds per solve along the sequences."""
    em_v_m = np.linspace(0.10, 0.20, N_ELEM)
    length_m = np.full(N_ELEM, 10_000.0 / N_ELEM)
    outputs = (np.empty(N_ELEM), np.empty(N_ELEM), np.empty(N_ELEM + 1), np.empty(N_ELEM + 1))

    def solve(field_v_m, guess_v):
        return solve_oml(field_v_m, length_m, 5e-4, 3.5e7, 1e11, ION_MASS_O_PLUS_KG, 50.0,
                         100.0, DEFAULT_STEPS, guess_v, *outputs)

    status, previous_v, *_ = solve(0.999 * em_v_m, math.nan)  # also compiles or loads the cache
    if status != OmlStatus.OK:
        raise RuntimeError(f"OML solve failed with {OmlStatus(status).name}")
    targets = []
    for name, guess_v in (("cold", math.nan), ("warm", previous_v)):
        seconds = median_seconds(lambda: solve(em_v_m, guess_v), REPEATS)
        targets.append(Target(f"oml solve, 20 elements, {name} start", seconds * 1e6, "us",
                              LIMIT_US))
    for n_elem, model in ((1, "dumbbell"), (N_ELEM, "20 elements")):
        for density_m3, plasma in ((3e11, "deorbit"), (1e12, "dense")):
            solve_sequence(n_elem, density_m3)  # compiles or loads the cache
            start = time.perf_counter()
            shots, solves = solve_sequence(n_elem, density_m3)
            per_solve_us = (time.perf_counter() - start) / solves * 1e6
            targets.append(Target(f"oml sequence, {model}, {plasma} plasma, shots per solve "
                                  f"({per_solve_us:.3g} us per solve with the Python loop)",
                                  shots / solves, "shots", SHOTS_LIMIT))
    return targets


if __name__ == "__main__":
    for target in run():
        print(target.line())
