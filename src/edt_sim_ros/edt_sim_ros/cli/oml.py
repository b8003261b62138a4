"""Print the OML current of a straight bare tether in a uniform motional field (MODEL.md)."""

import json

from edt_sim_ros.core.oml import (
    ALUMINIUM_CONDUCTIVITY_S_M, ION_MASS_O_PLUS_KG, check_finite, check_non_negative,
    check_positive, solve_straight_tether)


def add_arguments(parser):
    """Add the options of ``edt oml`` to ``parser``."""
    parser.add_argument("--length-m", type=float, required=True, help="tether length L (m)")
    parser.add_argument("--diameter-m", type=float, required=True, help="tether diameter d (m)")
    parser.add_argument("--emf-v-m", type=float, required=True,
                        help="motional field E_m along the tether (V/m); <= 0 gives no current")
    parser.add_argument("--electron-density-m3", type=float, required=True,
                        help="plasma density N_e (m^-3)")
    parser.add_argument("--conductivity-s-m", type=float, default=ALUMINIUM_CONDUCTIVITY_S_M,
                        help="conductivity sigma_c (S/m, default %(default)g: aluminium)")
    parser.add_argument("--cathode-drop-v", type=float, default=0.0,
                        help="emitter voltage drop V_CC (V, default %(default)g)")
    parser.add_argument("--emitter-impedance-ohm", type=float, default=0.0,
                        help="emitter impedance Z_T (ohm, default %(default)g)")
    parser.add_argument("--ion-mass-kg", type=float, default=ION_MASS_O_PLUS_KG,
                        help="ion mass m_i (kg, default %(default)g: O+; inf: no ion collection)")
    parser.add_argument("--json", action="store_true", help="print one JSON object on one line")


def run(args):
    """Solve and print; return the exit status (0).

    Raises
    ------
    InputError
        If an option is outside its allowed range (the message names the option).
    SimulationError
        If the solver fails.
    """
    solution = solve_straight_tether(
        length_m=check_positive("--length-m", args.length_m),
        diameter_m=check_positive("--diameter-m", args.diameter_m),
        emf_v_m=check_finite("--emf-v-m", args.emf_v_m),
        electron_density_m3=check_positive("--electron-density-m3", args.electron_density_m3),
        conductivity_s_m=check_positive("--conductivity-s-m", args.conductivity_s_m),
        cathode_drop_v=check_non_negative("--cathode-drop-v", args.cathode_drop_v),
        emitter_impedance_ohm=check_non_negative("--emitter-impedance-ohm",
                                                 args.emitter_impedance_ohm),
        ion_mass_kg=check_positive("--ion-mass-kg", args.ion_mass_kg, allow_infinite=True))
    summary = {
        "current_mean_a": solution.current_mean_a,
        "current_cathode_a": solution.current_cathode_a,
        "anode_potential_v": solution.anode_potential_v,
        "zero_potential_m": solution.zero_potential_m,
    }
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"mean current       {solution.current_mean_a:.6g} A")
        print(f"cathode current    {solution.current_cathode_a:.6g} A")
        print(f"anode potential    {solution.anode_potential_v:.6g} V")
        print(f"zero-potential at  {solution.zero_potential_m:.6g} m from the anode")
    return 0
