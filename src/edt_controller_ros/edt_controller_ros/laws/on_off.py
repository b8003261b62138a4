"""The paper's law (Jang et al. 2025, Section 4.3; MODEL.md "Control law").

C_l = F_l . v_G with F_l the total Lorentz force the closed circuit would give in the present
state and v_G the velocity of the centre of mass: circuit closed when C_l <= 0 (the force takes
orbital energy out), open when C_l > 0.
"""

def control_index(state):
    """C_l = F_l . v_G, W (the power of the closed-circuit force on the centre of mass).

    In plain floats: a 3-vector dot product costs less than numpy's call overhead.
    """
    fx, fy, fz = state.f_lorentz_closed_eci_n.tolist()
    vx, vy, vz = state.v_com_eci_mps.tolist()
    return fx * vx + fy * vy + fz * vz


class OnOffLaw:
    """Closed when F_l . v_G <= 0 (boundary included), open when F_l . v_G > 0."""

    name = "on_off"

    def command(self, state):
        return control_index(state) <= 0.0
