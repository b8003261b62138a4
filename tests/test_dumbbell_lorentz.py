"""The dumbbell against the flexible tether under the Lorentz force (issue 7).

Oracle: physics.  The reference tether (10 km, 0.5 mm) is far stiffer than the loads on it, so
with the same distributed Lorentz load the ANCF tether librates as a rigid rod; the dumbbell
then differs only by the tether's own mass, which it leaves out (2.85 kg spread along the
tether adds m_t L^2 / 3 to the 50 kg sub-satellite's m_s L^2: 1.9 % more inertia, so a 1.9 %
smaller response to the same moment).
"""

import numpy as np

from conftest import simulate

DURATION_S = 3000.0


def in_plane_peak_deg(model):
    _, _, rows = simulate("reference", [f"model={model}", "electro.switch=true"], DURATION_S, 10.0)
    return float(np.degrees(np.abs(rows[:, 2]).max()))


def test_dumbbell_and_ancf_librate_alike_under_the_same_lorentz_load():
    """Both start straight along the local vertical with the switch closed; the Lorentz moment
    tilts them.  The in-plane peaks over 3000 s agree within 3 % (the issue's bound).

    Mutation caught: the dumbbell's ends given half of the resultant each (its moment 22 % too
    small): 3.03 deg against 3.77 deg, 20 % apart.  Measured: ANCF N = 20 3.773 deg, dumbbell
    3.848 deg (2.0 %, the tether's inertia).
    """
    ancf = in_plane_peak_deg("ancf")
    dumbbell = in_plane_peak_deg("dumbbell")
    assert ancf > 1.0  # the load really tilts them
    assert abs(dumbbell - ancf) < 0.03 * ancf
