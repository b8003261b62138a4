"""Benchmark of the OML current solver: one solve of the 20-element reference tether.

Reference system of MODEL.md (L = 10 km, d = 0.5 mm, sigma_c = 3.5e7 S/m, N_e = 1e11 m^-3,
O+ ions) in LEO fields E_m from 0.10 to 0.20 V/m along the tether, with a non-ideal emitter
(V_CC = 50 V, Z_T = 100 ohm) so that an ion-collecting segment exists.  "cold" solves from
no guess; "warm" starts from the anode potential of a field 0.1 % weaker, as the simulator
does from its previous step (E_m changes by about 6e-4 per second along an orbit).
Run: ``python -m bench.oml`` from the repository root.
"""

import math

import numpy as np

from bench.common import Target, median_seconds
from edt_sim_ros.core.oml import DEFAULT_STEPS, ION_MASS_O_PLUS_KG, OmlStatus, solve_oml

N_ELEM = 20
REPEATS = 5000
LIMIT_US = 50.0


def run():
    """Return the OML targets: microseconds per solve, cold and warm-started."""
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
    return targets


if __name__ == "__main__":
    for target in run():
        print(target.line())
