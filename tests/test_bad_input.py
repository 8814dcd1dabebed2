"""Bad input stops LAMMPS with an error that names the command, keyword and value.

Each case: extra setup lines, the offending command(s), and fragments that the
error message must contain. Errors raised while parsing appear at the command;
those only checkable at run time (missing variable, fix order, cutoff) at 'run 0'.
"""

import pytest

import lammps_slm
from conftest import STEEL, block, NUMBER, doc_slm_commands, run_lines

HUB = f"fix hub all slm h 1.5e-4 temperature 1500 {STEEL}"
MAT = "material 1 density 7200 law mushy solidus 1679 liquidus 1727 latent 2.69e5 " \
      "cp_solid 711.6 cp_liquid 837.2 k_solid 19.3 k_liquid 135.1"
PAIR = ["pair_style slm/conduction", "pair_coeff * *"]


def mat(**override):
    """The steel material with keywords replaced (None removes the keyword)."""
    kv = dict(density="7200", law="mushy", solidus="1679", liquidus="1727", latent="2.69e5",
              cp_solid="711.6", cp_liquid="837.2", k_solid="19.3", k_liquid="135.1")
    for k, v in override.items():
        kv[k] = v
    return "material 1 " + " ".join(f"{k} {v}" for k, v in kv.items() if v is not None)


CASES = {
    # --- fix slm: top-level keywords
    "h_missing": ([], [f"fix hub all slm temperature 1500 {MAT}"], ["Fix slm", "keyword h"]),
    "h_no_value": ([], ["fix hub all slm h"], ["Fix slm", "keyword h", "needs a value"]),
    "h_negative": ([], [f"fix hub all slm h -1 {MAT}"], ["Fix slm", "keyword h", "-1", "> 0"]),
    "h_zero": ([], [f"fix hub all slm h 0 {MAT}"], ["keyword h", "0", "> 0"]),
    "h_not_number": ([], [f"fix hub all slm h abc {MAT}"], ["Fix slm", "keyword h", "'abc'"]),
    "unknown_keyword": ([], [f"fix hub all slm h 1e-4 {MAT} colour 3"],
                        ["Fix slm", "colour"]),
    "no_material": ([], ["fix hub all slm h 1e-4 temperature 300"], ["Fix slm", "material"]),
    "material_no_types": ([], ["fix hub all slm h 1e-4 material"], ["material", "atom types"]),
    "material_unknown_type": ([], ["fix hub all slm h 1e-4 " + mat().replace("material 1",
                                                                               "material 7")],
                              ["material", "atom type '7'", "does not exist"]),
    "material_bad_type": ([], ["fix hub all slm h 1e-4 " + mat().replace("material 1",
                                                                           "material steel")],
                          ["material", "'steel'", "does not exist"]),
    "material_twice": ([], [f"fix hub all slm h 1e-4 {MAT} {MAT}"],
                       ["type 1", "more than one material"]),
    "phase_threshold_range": ([], [f"fix hub all slm h 1e-4 {MAT} phase_threshold 1.5"],
                              ["phase_threshold", "1.5", "[0,1)"]),
    "phase_threshold_type": ([], [f"fix hub all slm h 1e-4 {MAT} phase_threshold half"],
                             ["phase_threshold", "'half'"]),
    "temperature_no_value": ([], [f"fix hub all slm h 1e-4 {MAT} temperature"],
                             ["temperature", "needs a value"]),
    "temperature_negative": ([], [f"fix hub all slm h 1e-4 {MAT} temperature -5"],
                             ["temperature", "-5", "> 0"]),
    "temperature_not_number": ([], [f"fix hub all slm h 1e-4 {MAT} temperature hot"],
                               ["temperature", "'hot'"]),
    "temperature_missing_var": ([], [f"fix hub all slm h 1.5e-4 {MAT} temperature v_nope"] +
                                PAIR + ["run 0"], ["temperature", "variable 'nope'"]),
    "temperature_string_var": (["variable s string abc"],
                               [f"fix hub all slm h 1.5e-4 {MAT} temperature v_s"] + PAIR +
                               ["run 0"], ["temperature", "'s'", "neither equal- nor atom"]),
    "temperature_absent": ([], [f"fix hub all slm h 1.5e-4 {MAT}"] + PAIR + ["run 0"],
                           ["Fix slm", "keyword temperature is required"]),
    "temperature_var_negative": (["variable T atom 300-1e9*x"],
                                 [f"fix hub all slm h 1.5e-4 {MAT} temperature v_T"] + PAIR +
                                 ["run 0"], ["temperature", "v_T", "non-positive"]),
    # --- fix slm: material keywords
    "law_missing": ([], ["fix hub all slm h 1e-4 " + mat(law=None)], ["material 1", "law"]),
    "law_unknown": ([], ["fix hub all slm h 1e-4 " + mat(law="cubic")],
                    ["material 1", "keyword law", "'cubic'"]),
    "law_no_value": ([], ["fix hub all slm h 1e-4 material 1 density 1 law"],
                     ["material 1", "keyword law", "needs a value"]),
    "mat_unknown_keyword": ([], ["fix hub all slm h 1e-4 " + mat() + " viscosity_x 2"],
                            ["material 1", "'viscosity_x'"]),
    "mat_no_value": ([], ["fix hub all slm h 1e-4 " + mat() + " latent"],
                     ["material 1", "latent", "needs a value"]),
    "solidus_above_liquidus": ([], ["fix hub all slm h 1e-4 " + mat(solidus="1800")],
                               ["material 1", "solidus 1800", "liquidus 1727"]),
    "solidus_equals_liquidus": ([], ["fix hub all slm h 1e-4 " + mat(solidus="1727")],
                                ["material 1", "solidus 1727", "below liquidus"]),
    "latent_negative": ([], ["fix hub all slm h 1e-4 " + mat(latent="-1")],
                        ["material 1", "latent", "-1", ">= 0"]),
    "constant_with_solidus": ([], ["fix hub all slm h 1e-4 material 1 density 1 law constant "
                                   "cp 1 k 1 state solid solidus 5"],
                              ["material 1", "solidus", "does not apply", "constant"]),
    "constant_no_state": ([], ["fix hub all slm h 1e-4 material 1 density 1 law constant cp 1 k 1"],
                          ["material 1", "state", "required"]),
    "constant_bad_state": ([], ["fix hub all slm h 1e-4 material 1 density 1 law constant "
                                "cp 1 k 1 state gas"], ["material 1", "state", "'gas'"]),
    "state_on_mushy": ([], ["fix hub all slm h 1e-4 " + mat() + " state solid"],
                       ["material 1", "state", "constant only"]),
    "constant_with_cp_solid": ([], ["fix hub all slm h 1e-4 material 1 density 1 law constant "
                                    "cp 1 k 1 state solid cp_solid 3"],
                               ["cp_solid", "does not apply"]),
    "mushy_with_cp": ([], ["fix hub all slm h 1e-4 " + mat() + " cp 3"],
                      ["material 1", "cp", "does not apply"]),
    "type_without_material": (["create_atoms 2 single 0.5e-4 0.5e-4 3.05e-4"],
                              [HUB] + PAIR + ["run 0"],
                              ["Fix slm", "type 2", "no material"]),
    "material_atoms_outside_group": (["group one id 1:10"],
                                     [f"fix hub one slm h 1.5e-4 temperature 1500 {STEEL}"] +
                                     PAIR + ["run 0"], ["Fix slm", "type 1", "not in group one"]),
    "two_hubs": ([], [HUB, HUB.replace("fix hub", "fix hub2")] + PAIR + ["run 0"],
                 ["only one fix slm"]),
}
for key in ("density", "solidus", "liquidus", "cp_solid", "cp_liquid", "k_solid", "k_liquid"):
    CASES[f"{key}_missing"] = ([], ["fix hub all slm h 1e-4 " + mat(**{key: None})],
                               ["material 1", f"keyword {key} is required"])
    CASES[f"{key}_negative"] = ([], ["fix hub all slm h 1e-4 " + mat(**{key: "-3"})],
                                ["material 1", f"keyword {key}", "-3", "> 0"])
    CASES[f"{key}_not_number"] = ([], ["fix hub all slm h 1e-4 " + mat(**{key: "x1"})],
                                  ["material 1", f"keyword {key}", "'x1'"])

CASES.update({
    # --- pair slm/conduction
    "pair_no_hub": ([], PAIR + ["run 0"], ["slm/conduction", "requires fix slm"]),
    "pair_args": ([HUB], ["pair_style slm/conduction 2.0"],
                  ["slm/conduction", "unknown keyword", "'2.0'"]),
    "pair_surface_unknown": ([HUB], ["pair_style slm/conduction surface mirror"],
                             ["slm/conduction", "surface", "'mirror'", "none or image"]),
    "pair_surface_no_value": ([HUB], ["pair_style slm/conduction surface"],
                              ["slm/conduction", "surface", "needs a value"]),
    "pair_h_no_value": ([HUB], ["pair_style slm/conduction h"],
                        ["slm/conduction", "keyword h", "needs a value"]),
    "pair_h_negative": ([HUB], ["pair_style slm/conduction h -1e-4"],
                        ["slm/conduction", "keyword h", "-1e-4", "> 0"]),
    "pair_h_not_number": ([HUB], ["pair_style slm/conduction h wide"],
                          ["slm/conduction", "h", "wide"]),
    "pair_h_above_hub": ([HUB], ["pair_style slm/conduction h 2e-4", "pair_coeff * *", "run 0"],
                         ["slm/conduction", "keyword h", "must not exceed", "fix slm"]),
    "pair_coeff_types": ([HUB, "pair_style slm/conduction"], ["pair_coeff 1 1"],
                         ["slm/conduction", "pair_coeff * *", "'1 1'"]),
    "pair_coeff_cutoff_type": ([HUB, "pair_style slm/conduction"], ["pair_coeff * * far"],
                               ["slm/conduction", "cutoff", "'far'"]),
    "pair_coeff_cutoff_negative": ([HUB, "pair_style slm/conduction"], ["pair_coeff * * -1"],
                                   ["slm/conduction", "cutoff", "-1", "> 0"]),
    "pair_coeff_too_many": ([HUB, "pair_style slm/conduction"], ["pair_coeff * * 3e-4 5"],
                            ["slm/conduction"]),
    "pair_cutoff_mismatch": ([HUB, "pair_style slm/conduction"], ["pair_coeff * * 2e-4", "run 0"],
                             ["slm/conduction", "cutoff 0.0002", "2h = 0.0003"]),
    # --- fix slm/temperature
    "temp_fix_no_arg": ([HUB], ["fix b all slm/temperature"], ["slm/temperature", "T|v_name"]),
    "temp_fix_extra": ([HUB], ["fix b all slm/temperature 300 400"], ["slm/temperature"]),
    "temp_fix_negative": ([HUB], ["fix b all slm/temperature -300"],
                          ["slm/temperature", "-300", "> 0"]),
    "temp_fix_not_number": ([HUB], ["fix b all slm/temperature warm"],
                            ["slm/temperature", "'warm'"]),
    "temp_fix_missing_var": ([HUB] + PAIR, ["fix b all slm/temperature v_nope", "run 0"],
                             ["slm/temperature", "variable 'nope'"]),
    "temp_fix_no_hub": ([], ["fix b all slm/temperature 300", "run 0"],
                        ["slm/temperature", "requires fix slm"]),
    "temp_fix_before_hub": ([], ["fix b all slm/temperature 300", HUB] + PAIR + ["run 0"],
                            ["slm/temperature b", "after fix slm hub"]),
    "temp_fix_group_outside_hub": (["create_atoms 2 single 0.5e-4 0.5e-4 3.05e-4",
                                    "group two type 2",
                                    f"fix hub two slm h 1.5e-4 temperature 1500 "
                                    + MAT.replace("material 1", "material 2"),
                                    ], ["group one type 1", "fix b one slm/temperature 300"] +
                                   PAIR + ["run 0"],
                                   ["slm/temperature b", "group one", "outside"]),
    "temp_fix_var_negative": ([HUB] + PAIR + ["variable Tb atom 300-1e9*x"],
                              ["fix b all slm/temperature v_Tb", "run 0"],
                              ["slm/temperature b", "v_Tb", "temperature"]),
})


FLOWMAT = ("material 1 density 7200 law constant cp 500 k 20 state liquid "
           "viscosity 6e-3 sound_speed 10 beta 1e-5 T_ref 300")
FLOWHUB = f"fix hub all slm h 1.5e-4 temperature 1500 {FLOWMAT}"
FLOWPAIR = ["pair_style slm/flow", "pair_coeff * *"]
CASES.update({
    # --- flow keywords of the material
    "viscosity_without_sound": ([], ["fix hub all slm h 1e-4 " + mat(viscosity="1e-3")],
                                ["material 1", "viscosity and sound_speed", "together"]),
    "sound_without_viscosity": ([], ["fix hub all slm h 1e-4 " + mat(sound_speed="10")],
                                ["material 1", "viscosity and sound_speed"]),
    "viscosity_negative": ([], ["fix hub all slm h 1e-4 " + mat(viscosity="-1", sound_speed="10")],
                           ["material 1", "keyword viscosity", "-1", "> 0"]),
    "sound_speed_zero": ([], ["fix hub all slm h 1e-4 " + mat(viscosity="1e-3", sound_speed="0")],
                         ["material 1", "keyword sound_speed", "0", "> 0"]),
    "flow_without_beta": ([], ["fix hub all slm h 1e-4 " + mat(viscosity="1e-3", sound_speed="10")],
                          ["material 1", "needs beta and T_ref"]),
    "beta_negative": ([], ["fix hub all slm h 1e-4 " + mat(viscosity="1e-3", sound_speed="10",
                                                            beta="-1e-5", T_ref="300")],
                      ["material 1", "keyword beta", "-1e-5", ">= 0"]),
    "beta_without_flow": ([], ["fix hub all slm h 1e-4 " + mat(beta="1e-5", T_ref="300")],
                          ["material 1", "beta and T_ref need", "viscosity and sound_speed"]),
    "T_ref_not_number": ([], ["fix hub all slm h 1e-4 " + mat(viscosity="1e-3", sound_speed="10",
                                                               beta="0", T_ref="room")],
                         ["material 1", "keyword T_ref", "'room'"]),
    "surface_tension_negative": ([], ["fix hub all slm h 1e-4 " + mat(surface_tension="-1")],
                                 ["material 1", "keyword surface_tension", "-1", ">= 0"]),
    # --- pair slm/flow
    "flow_no_hub": ([], FLOWPAIR + ["run 0"], ["slm/flow", "requires fix slm"]),
    "flow_material_without_flow": ([HUB], FLOWPAIR + ["run 0"],
                                   ["slm/flow", "type 1", "no flow properties"]),
    "flow_coeff_types": ([FLOWHUB, "pair_style slm/flow"], ["pair_coeff 1 2"],
                         ["slm/flow", "pair_coeff * *", "'1 2'"]),
    "flow_cutoff_mismatch": ([FLOWHUB, "pair_style slm/flow"], ["pair_coeff * * 1e-4", "run 0"],
                             ["slm/flow", "cutoff 0.0001", "2h = 0.0003"]),
    "k_mushy_unknown": ([], ["fix hub all slm h 1e-4 " + mat(k_mushy="harmonic")],
                        ["material 1", "k_mushy", "'harmonic'"]),
    "k_mushy_on_constant": ([], ["fix hub all slm h 1e-4 material 1 density 1 law constant "
                                 "cp 1 k 1 state solid k_mushy step"],
                            ["material 1", "k_mushy", "does not apply", "constant"]),
    "flow_delta_range": ([FLOWHUB], ["pair_style slm/flow delta 2"],
                         ["slm/flow", "delta", "2", "[0,1]"]),
    "flow_delta_type": ([FLOWHUB], ["pair_style slm/flow delta some"],
                        ["slm/flow", "delta", "'some'"]),
    "flow_delta_no_value": ([FLOWHUB], ["pair_style slm/flow delta"],
                            ["slm/flow", "delta", "needs a value"]),
    "flow_wall_pressure_bad": ([FLOWHUB], ["pair_style slm/flow wall_pressure positive"],
                               ["Pair style slm/flow", "keyword wall_pressure", "'positive'",
                                "signed or nonnegative"]),
    "flow_wall_pressure_no_value": ([FLOWHUB], ["pair_style slm/flow wall_pressure"],
                                    ["Pair style slm/flow", "keyword wall_pressure",
                                     "needs a value"]),
    "flow_wall_gradient_bad": ([FLOWHUB], ["pair_style slm/flow wall_gradient wendland"],
                               ["Pair style slm/flow", "keyword wall_gradient", "'wendland'",
                                "spline or peak"]),
    "flow_wall_gradient_no_value": ([FLOWHUB], ["pair_style slm/flow delta 0.1 wall_gradient"],
                                    ["Pair style slm/flow", "keyword wall_gradient",
                                     "needs a value"]),
    "flow_unknown_keyword": ([FLOWHUB], ["pair_style slm/flow gamma 7"],
                             ["slm/flow", "unknown keyword", "'gamma'"]),
    # --- surface tension laws (material keywords)
    "dsigma_without_sigma": ([], ["fix hub all slm h 1e-4 " + FLOWMAT + " dsigma_dT -4e-4 T_sigma 1700"],
                             ["material 1", "dsigma_dT, T_sigma and sahoo need surface_tension"]),
    "dsigma_without_T_sigma": ([], ["fix hub all slm h 1e-4 " + FLOWMAT +
                                    " surface_tension 1.5 dsigma_dT -4e-4"],
                               ["material 1", "dsigma_dT and T_sigma", "together"]),
    "dsigma_not_number": ([], ["fix hub all slm h 1e-4 " + FLOWMAT +
                               " surface_tension 1.5 dsigma_dT steep T_sigma 1700"],
                          ["material 1", "keyword dsigma_dT", "'steep'"]),
    "sahoo_without_linear": ([], ["fix hub all slm h 1e-4 " + FLOWMAT +
                                  " surface_tension 1.943 sahoo 1.3e-8 3.18e-3 0.0022 -1.66e8"],
                             ["material 1", "sahoo needs dsigma_dT and T_sigma"]),
    "sahoo_too_few": ([], ["fix hub all slm h 1e-4 " + FLOWMAT +
                           " surface_tension 1.943 dsigma_dT -4.3e-4 T_sigma 1773 sahoo 1.3e-8 3.18e-3"],
                      ["material 1", "sahoo needs 4 values"]),
    "sahoo_k1_negative": ([], ["fix hub all slm h 1e-4 " + FLOWMAT + " surface_tension 1.943 "
                               "dsigma_dT -4.3e-4 T_sigma 1773 sahoo 1.3e-8 -3 0.0022 -1.66e8"],
                          ["material 1", "sahoo", "k1", "-3", "> 0"]),
    "sahoo_not_number": ([], ["fix hub all slm h 1e-4 " + FLOWMAT + " surface_tension 1.943 "
                              "dsigma_dT -4.3e-4 T_sigma 1773 sahoo 1.3e-8 3.18e-3 lots -1.66e8"],
                         ["material 1", "sahoo a_s", "'lots'"]),
    "sigma_max_without_law": ([], ["fix hub all slm h 1e-4 " + FLOWMAT +
                                   " surface_tension 1.5 T_sigma_max 3090"],
                              ["material 1", "T_sigma_max needs", "dsigma_dT and T_sigma"]),
    "sigma_max_negative_sigma": ([], ["fix hub all slm h 1e-4 " + FLOWMAT + " surface_tension 1.943 "
                                      "dsigma_dT -4.3e-4 T_sigma 1773 sahoo 1.3e-8 3.18e-3 0.0022 "
                                      "-1.66e8 T_sigma_max 7000"],
                                 ["material 1", "T_sigma_max value 7000", "negative surface tension"]),
    "sigma_max_not_positive": ([], ["fix hub all slm h 1e-4 " + FLOWMAT + " surface_tension 1.5 "
                                    "dsigma_dT -4e-4 T_sigma 1700 T_sigma_max -5"],
                               ["material 1", "T_sigma_max", "-5", "> 0"]),
    "sigma_without_flow": ([], ["fix hub all slm h 1e-4 " + mat(surface_tension="1.5")],
                           ["material 1", "surface_tension needs", "viscosity and sound_speed"]),
    # --- pair slm/surface
    "surface_no_hub": ([], ["pair_style slm/surface", "pair_coeff * *", "run 0"],
                       ["slm/surface", "requires fix slm"]),
    "surface_threshold_range": ([FLOWHUB], ["pair_style slm/surface threshold 1.5"],
                                ["slm/surface", "threshold", "1.5", "(0,1]"]),
    "surface_threshold_type": ([FLOWHUB], ["pair_style slm/surface threshold high"],
                               ["slm/surface", "threshold", "'high'"]),
    "surface_threshold_no_value": ([FLOWHUB], ["pair_style slm/surface threshold"],
                                   ["slm/surface", "threshold", "needs a value"]),
    "surface_min_radius_zero": ([FLOWHUB], ["pair_style slm/surface min_radius 0"],
                                ["slm/surface", "min_radius", "0", "> 0"]),
    "surface_min_radius_type": ([FLOWHUB], ["pair_style slm/surface min_radius half"],
                                ["slm/surface", "min_radius", "'half'"]),
    "surface_delta_unknown": ([FLOWHUB], ["pair_style slm/surface delta flat"],
                              ["slm/surface", "delta", "'flat'", "plain or balanced"]),
    "surface_drops_unknown": ([FLOWHUB], ["pair_style slm/surface drops keep"],
                              ["slm/surface", "drops", "'keep'", "none or conserve"]),
    "surface_curvature_unknown": ([FLOWHUB], ["pair_style slm/surface curvature mean"],
                                  ["slm/surface", "curvature", "'mean'", "morris or tangent"]),
    "surface_normal_unknown": ([FLOWHUB], ["pair_style slm/surface normal exact"],
                               ["slm/surface", "normal", "'exact'", "plain or corrected"]),
    "surface_normal_no_value": ([FLOWHUB], ["pair_style slm/surface normal"],
                                ["slm/surface", "normal", "needs a value"]),
    "surface_gradient_unknown": ([FLOWHUB], ["pair_style slm/surface gradient sph"],
                                 ["slm/surface", "gradient", "'sph'", "plain, corrected or surface"]),
    "surface_delta_no_value": ([FLOWHUB], ["pair_style slm/surface delta"],
                               ["slm/surface", "keyword delta", "needs a value"]),
    "surface_curvature_no_value": ([FLOWHUB], ["pair_style slm/surface curvature"],
                                   ["slm/surface", "keyword curvature", "needs a value"]),
    "surface_gradient_no_value": ([FLOWHUB], ["pair_style slm/surface gradient"],
                                  ["slm/surface", "keyword gradient", "needs a value"]),
    "surface_unknown_keyword": ([FLOWHUB], ["pair_style slm/surface kappa 1"],
                                ["slm/surface", "unknown keyword", "'kappa'"]),
    "surface_cutoff_mismatch": ([FLOWHUB, "pair_style slm/surface"], ["pair_coeff * * 2e-4", "run 0"],
                                ["slm/surface", "cutoff 0.0002", "2h = 0.0003"]),
    # --- fix slm/dt
    "dt_no_N": ([FLOWHUB], ["fix dt all slm/dt"], ["slm/dt", "N"]),
    "dt_N_zero": ([FLOWHUB], ["fix dt all slm/dt 0"], ["slm/dt", "positive integer", "'0'"]),
    "dt_N_float": ([FLOWHUB], ["fix dt all slm/dt 2.5"], ["slm/dt", "positive integer", "'2.5'"]),
    "dt_unknown_keyword": ([FLOWHUB], ["fix dt all slm/dt 1 sonic 0.3"], ["slm/dt", "'sonic'"]),
    "dt_coef_negative": ([FLOWHUB], ["fix dt all slm/dt 1 acoustic -0.3"],
                         ["slm/dt", "acoustic", "-0.3", "> 0"]),
    "dt_coef_no_value": ([FLOWHUB], ["fix dt all slm/dt 1 viscous"],
                         ["slm/dt", "viscous", "needs a value"]),
    "dt_coef_not_number": ([FLOWHUB], ["fix dt all slm/dt 1 thermal big"],
                           ["slm/dt", "thermal", "'big'"]),
    "dt_min_above_max": ([FLOWHUB], ["fix dt all slm/dt 1 min 1e-5 max 1e-6"],
                         ["slm/dt", "min 1e-05", "max 1e-06"]),
    "dt_no_hub": ([], ["fix dt all slm/dt 1", "run 0"], ["slm/dt", "requires fix slm"]),
    "dt_heating_negative": ([FLOWHUB], ["fix dt all slm/dt 1 heating -20"],
                            ["slm/dt", "heating", "-20", "> 0"]),
    "dt_heating_not_number": ([FLOWHUB], ["fix dt all slm/dt 1 heating hot"],
                              ["slm/dt", "heating", "'hot'"]),
    "dt_heating_zero": ([FLOWHUB], ["fix dt all slm/dt 1 heating 0"],
                        ["slm/dt", "heating", "0", "> 0"]),
    "dt_heating_no_value": ([FLOWHUB], ["fix dt all slm/dt 1 heating"],
                            ["slm/dt", "heating", "needs a value"]),
    "dt_heating_before_laser": ([HUB, "pair_style slm/conduction", "pair_coeff * *"],
                                ["fix dt all slm/dt 1 heating 20",
                                 "fix beam all slm/laser power 100 radius 1e-4 reflectance 0.7 "
                                 "absorption 1e5", "run 0"],
                                ["slm/dt", "heating", "beam", "slm/laser", "before"]),
    "dt_heating_before_loss": ([HUB, "pair_style slm/surface", "pair_coeff * *"],
                               ["fix dt all slm/dt 1 heating 20",
                                "fix cool all slm/loss ambient 300 convection 20", "run 0"],
                               ["slm/dt", "heating", "cool", "slm/loss", "before"]),
})

LASER = "fix laser all slm/laser power 100 radius 1e-4 reflectance 0.7 absorption 1e5"
PATHFILE = "print 'line 0 0 {} 0 0.5 100' file bad.path screen no"
CASES.update({
    # --- fix slm/laser
    "laser_no_radius": ([HUB], ["fix laser all slm/laser power 100 reflectance 0.7 absorption 1e5"],
                        ["Fix slm/laser", "keyword radius", "required"]),
    "laser_no_reflectance": ([HUB], ["fix laser all slm/laser power 100 radius 1e-4 absorption 1e5"],
                             ["Fix slm/laser", "keyword reflectance", "required"]),
    "laser_no_absorption": ([HUB], ["fix laser all slm/laser power 100 radius 1e-4 reflectance 0.7"],
                            ["Fix slm/laser", "keyword absorption", "required"]),
    "laser_no_power": ([HUB], ["fix laser all slm/laser radius 1e-4 reflectance 0.7 absorption 1e5"],
                       ["Fix slm/laser", "keyword power", "or path", "required"]),
    "laser_radius_negative": ([HUB], [LASER.replace("radius 1e-4", "radius -1e-4")],
                              ["Fix slm/laser", "keyword radius", "-1e-4", "> 0"]),
    "laser_radius_not_number": ([HUB], [LASER.replace("radius 1e-4", "radius wide")],
                                ["Fix slm/laser", "keyword radius", "'wide'"]),
    "laser_reflectance_one": ([HUB], [LASER.replace("reflectance 0.7", "reflectance 1")],
                              ["Fix slm/laser", "keyword reflectance", "1", "[0,1)"]),
    "laser_absorption_zero": ([HUB], [LASER.replace("absorption 1e5", "absorption 0")],
                              ["Fix slm/laser", "keyword absorption", "0", "> 0"]),
    "laser_power_negative": ([HUB], [LASER.replace("power 100", "power -5")],
                             ["Fix slm/laser", "keyword power", "-5", ">= 0"]),
    "laser_power_not_number": ([HUB], [LASER.replace("power 100", "power strong")],
                               ["Fix slm/laser keyword power", "'strong'"]),
    "laser_power_variable_missing": ([HUB], [LASER.replace("power 100", "power v_nope"), "run 0"],
                                     ["Fix slm/laser keyword power", "variable 'nope'"]),
    "laser_power_atom_variable": ([HUB, "variable pa atom 100*x"],
                                  [LASER.replace("power 100", "power v_pa"), "run 0"],
                                  ["Fix slm/laser", "variable pa", "equal-style"]),
    "laser_position_one_value": ([HUB], [LASER + " position 0"],
                                 ["Fix slm/laser", "keyword position", "two values"]),
    "laser_velocity_not_number": ([HUB], [LASER + " velocity fast 0"],
                                  ["Fix slm/laser", "keyword velocity", "'fast'"]),
    "laser_velocity_with_variables": ([HUB, "variable bx equal 1e-4*time"],
                                      [LASER + " position v_bx 0 velocity 1 0"],
                                      ["Fix slm/laser", "variables cannot have a velocity"]),
    "laser_stop_before_start": ([HUB], [LASER + " start 1e-3 stop 1e-4"],
                                ["Fix slm/laser", "keyword stop", "after start"]),
    "laser_depth_unknown": ([HUB], [LASER + " depth top"],
                            ["Fix slm/laser", "keyword depth", "'top'", "plane or surface"]),
    "laser_depth_plane_no_z": ([HUB], [LASER + " depth plane"],
                               ["Fix slm/laser", "keyword depth plane", "needs a value"]),
    "laser_deposit_unknown": ([HUB], [LASER + " deposit smooth"],
                              ["Fix slm/laser", "keyword deposit", "'smooth'", "point or exact"]),
    "laser_deposit_no_value": ([HUB], [LASER + " deposit"],
                               ["Fix slm/laser", "keyword deposit", "needs a value"]),
    "laser_depth_no_value": ([HUB], [LASER + " depth"],
                             ["Fix slm/laser", "keyword depth", "needs a value"]),
    "laser_cell_zero": ([HUB], [LASER + " cell 0"], ["Fix slm/laser", "keyword cell", "0", "> 0"]),
    "laser_unknown_keyword": ([HUB], [LASER + " focus 1"], ["Fix slm/laser", "unknown keyword", "'focus'"]),
    "laser_path_missing_file": ([HUB], ["fix laser all slm/laser path nofile.path radius 1e-4 "
                                        "reflectance 0.7 absorption 1e5"],
                                ["Fix slm/laser", "cannot open path file", "nofile.path"]),
    "laser_path_with_power": ([HUB, PATHFILE.format(1e-4)],
                              ["fix laser all slm/laser path bad.path power 5 radius 1e-4 "
                               "reflectance 0.7 absorption 1e5"],
                              ["Fix slm/laser", "keyword path", "do not combine"]),
    "laser_path_bad_segment": ([HUB, "print 'circle 0 0 1e-4 1 100' file bad.path screen no"],
                               ["fix laser all slm/laser path bad.path radius 1e-4 "
                                "reflectance 0.7 absorption 1e5"],
                               ["Fix slm/laser", "bad.path", "line 1", "unknown segment 'circle'"]),
    "laser_path_zero_length": ([HUB, PATHFILE.format(0)],
                               ["fix laser all slm/laser path bad.path radius 1e-4 "
                                "reflectance 0.7 absorption 1e5"],
                               ["Fix slm/laser", "bad.path", "line 1", "distinct end points"]),
    "laser_path_not_number": ([HUB, "print 'dwell 0 0 1e-3 lots' file bad.path screen no"],
                              ["fix laser all slm/laser path bad.path radius 1e-4 "
                               "reflectance 0.7 absorption 1e5"],
                              ["Fix slm/laser", "bad.path", "line 1", "'lots' is not a number"]),
    # --- numbers beyond a double or an int: an error, not std::stod's exception
    # (which LAMMPS does not catch: the process aborted)
    "overflow_keyword": ([HUB], [LASER.replace("power 100", "power 1e999")],
                         ["Fix slm/laser", "keyword power", "1e999", "out of range"]),
    "overflow_material": ([], [f"fix hub all slm h 1.5e-4 {mat(density='1e400')}"],
                          ["Fix slm", "keyword density", "1e400", "out of range"]),
    "overflow_per_atom_value": ([HUB], ["fix b all slm/temperature 1e999"],
                                ["slm/temperature", "1e999", "out of range"]),
    "overflow_cutoff": ([HUB, "pair_style slm/conduction"], ["pair_coeff * * 1e999"],
                        ["slm/conduction", "cutoff 1e999", "out of range"]),
    "overflow_path_file": ([HUB, "print 'dwell 0 0 1e-3 1e999' file bad.path screen no"],
                           ["fix laser all slm/laser path bad.path radius 1e-4 "
                            "reflectance 0.7 absorption 1e5"],
                           ["Fix slm/laser", "bad.path", "line 1", "'1e999' is out of range"]),
    "overflow_dt_N": ([FLOWHUB], ["fix dt all slm/dt 99999999999"],
                      ["slm/dt", "positive integer", "'99999999999'"]),
    "overflow_material_type": ([], ["fix hub all slm h 1e-4 " + mat().replace(
                                   "material 1", "material 99999999999999999999")],
                               ["material", "atom type '99999999999999999999'", "does not exist"]),
    "laser_no_hub": ([], [LASER, "run 0"], ["Fix slm/laser", "requires fix slm"]),
    # --- fix slm/loss
    "loss_no_ambient": ([HUB], ["fix loss all slm/loss convection 20"],
                        ["Fix slm/loss", "keyword ambient", "required"]),
    "loss_no_mechanism": ([HUB], ["fix loss all slm/loss ambient 300"],
                          ["Fix slm/loss", "convection and radiation"]),
    "loss_emissivity_range": ([HUB], ["fix loss all slm/loss ambient 300 radiation 1.5"],
                              ["Fix slm/loss", "keyword radiation", "1.5", "[0,1]"]),
    "loss_convection_negative": ([HUB], ["fix loss all slm/loss ambient 300 convection -20"],
                                 ["Fix slm/loss", "keyword convection", "-20", ">= 0"]),
    "loss_ambient_not_number": ([HUB], ["fix loss all slm/loss ambient room convection 20"],
                                ["Fix slm/loss", "keyword ambient", "'room'"]),
    "loss_no_value": ([HUB], ["fix loss all slm/loss ambient 300 convection"],
                      ["Fix slm/loss", "keyword convection", "needs a value"]),
    "loss_unknown_keyword": ([HUB], ["fix loss all slm/loss ambient 300 conduction 5"],
                             ["Fix slm/loss", "unknown keyword", "'conduction'"]),
    "loss_without_surface_pair": ([HUB] + PAIR, ["fix loss all slm/loss ambient 300 convection 20",
                                                 "run 0"],
                                  ["Fix slm/loss", "requires pair style slm/surface"]),
    # --- fix slm/shift
    "shift_coefficient_zero": ([HUB], ["fix s all slm/shift coefficient 0"],
                               ["Fix slm/shift", "keyword coefficient", "0", "> 0"]),
    "shift_tensile_negative": ([HUB], ["fix s all slm/shift tensile -0.2"],
                               ["Fix slm/shift", "keyword tensile", "-0.2", ">= 0"]),
    "shift_limit_range": ([HUB], ["fix s all slm/shift limit 0.8"],
                          ["Fix slm/shift", "keyword limit", "0.8", "(0,0.5]"]),
    "shift_surface_range": ([HUB], ["fix s all slm/shift surface 1"],
                            ["Fix slm/shift", "keyword surface", "1", "(0,1)"]),
    "shift_not_number": ([HUB], ["fix s all slm/shift coefficient four"],
                         ["Fix slm/shift", "keyword coefficient", "'four'"]),
    "shift_no_value": ([HUB], ["fix s all slm/shift limit"],
                       ["Fix slm/shift", "keyword limit", "needs a value"]),
    "shift_unknown_keyword": ([HUB], ["fix s all slm/shift shuffle 1"],
                              ["Fix slm/shift", "unknown keyword", "'shuffle'"]),
    "shift_speed_bad": ([HUB], ["fix s all slm/shift speed fast"],
                        ["Fix slm/shift", "keyword speed", "'fast'", "local or max"]),
    "shift_speed_no_value": ([HUB], ["fix s all slm/shift speed"],
                             ["Fix slm/shift", "keyword speed", "needs a value"]),
    "shift_no_hub": ([], ["fix s all slm/shift"], ["Fix slm/shift", "requires fix slm"]),
    "shift_without_surface_pair": ([HUB] + PAIR, ["fix s all slm/shift", "run 0"],
                                   ["Fix slm/shift", "requires pair style slm/surface"]),
    # --- compute slm/energy
    "energy_extra_args": ([HUB], ["compute e all slm/energy laser"],
                          ["Compute slm/energy", "extra argument"]),
    "energy_other_group": ([HUB] + PAIR + ["region half block 0 3 INF INF INF INF", "group half region half",
                                           "compute e half slm/energy", "thermo_style custom step c_e[1]"],
                           ["run 0"], ["Compute slm/energy", "group half", "must be the group of fix slm"]),
    "energy_no_hub": ([], ["compute e all slm/energy", "thermo_style custom step c_e[1]", "run 0"],
                      ["Compute slm/energy", "requires fix slm"]),
})


MP = "compute mp all slm/meltpool"
CASES.update({
    # --- compute slm/meltpool
    "mp_unknown_keyword": ([HUB], [MP + " colour 3"], ["slm/meltpool", "unknown keyword", "'colour'"]),
    "mp_criterion_unknown": ([HUB], [MP + " criterion solidus"],
                             ["slm/meltpool", "criterion", "'solidus'", "liquid or isotherm"]),
    "mp_criterion_no_value": ([HUB], [MP + " criterion"],
                              ["slm/meltpool", "criterion", "needs a value"]),
    "mp_top_not_number": ([HUB], [MP + " top surface"],
                          ["slm/meltpool", "keyword top", "auto or a number", "'surface'"]),
    "mp_top_no_value": ([HUB], [MP + " top"], ["slm/meltpool", "keyword top", "needs a value"]),
    "mp_top_inf": ([HUB], [MP + " top inf"], ["slm/meltpool", "keyword top", "'inf'"]),
    "mp_axis_one_value": ([HUB], [MP + " axis 3e-4"], ["slm/meltpool", "axis Y", "needs a value"]),
    "mp_axis_not_number": ([HUB], [MP + " axis centre 3e-4"],
                           ["slm/meltpool", "axis X", "'centre'"]),
    "mp_axis_Y_not_number": ([HUB], [MP + " axis 3e-4 top"],
                             ["slm/meltpool", "axis Y", "'top'"]),
    "mp_pool_unknown": ([HUB], [MP + " pool largest"],
                        ["slm/meltpool", "keyword pool", "'largest'", "all or connected"]),
    "mp_pool_no_value": ([HUB], [MP + " pool"], ["slm/meltpool", "keyword pool", "needs a value"]),
    "mp_link_zero": ([HUB], [MP + " pool connected link 0"],
                     ["slm/meltpool", "keyword link", "positive", "0"]),
    "mp_link_not_number": ([HUB], [MP + " pool connected link h"],
                           ["slm/meltpool", "keyword link", "expects a number", "'h'"]),
    "mp_link_without_connected": ([HUB], [MP + " link 1e-4"],
                                  ["slm/meltpool", "keyword link", "pool connected only"]),
    "mp_connected_no_pair": ([HUB], [MP + " pool connected", "run 0"],
                             ["slm/meltpool", "pool connected", "pair cutoff", "link = 0.00015",
                              "no pair style"]),
    "mp_link_beyond_cutoff": ([HUB] + PAIR, [MP + " pool connected link 4e-4", "run 0"],
                              ["slm/meltpool", "pool connected", "link = 0.0004", "it is 0.0003"]),
    "mp_no_hub": ([], [MP, "run 0"], ["slm/meltpool", "requires fix slm"]),
    "mp_isotherm_no_pair": ([HUB], [MP + " criterion isotherm", "run 0"],
                            ["slm/meltpool", "criterion isotherm", "pair style", "2h = 0.0003"]),
    "mp_no_melting_material": (["fix hub all slm h 1.5e-4 temperature 300 material 1 density 1 "
                                "law constant cp 1 k 1 state solid"], [MP, "run 0"],
                               ["slm/meltpool", "no material", "melts"]),
    "mp_group_outside_hub": (["create_atoms 2 single 0.5e-4 0.5e-4 3.05e-4", "group two type 2",
                              "fix hub two slm h 1.5e-4 temperature 1500 "
                              + MAT.replace("material 1", "material 2")],
                             [MP, "run 0"], ["slm/meltpool mp", "group all", "outside"]),
    "mp_internal_fix_deleted": ([HUB, MP, "thermo_style custom step c_mp[1]"],
                                ["unfix mp_PEAKS", "run 0"],
                                ["slm/meltpool mp", "internal fix mp_PEAKS", "deleted"]),
})


@pytest.mark.parametrize("name", sorted(CASES))
def test_bad_input_is_a_clear_error(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)    # some cases write files (scan paths)
    setup, bad, fragments = CASES[name]
    lmp = lammps_slm.lammps()
    try:
        run_lines(lmp, block(6) + setup)
        with pytest.raises(Exception) as info:
            run_lines(lmp, bad)
        msg = str(info.value)
        assert "ERROR" in msg
        for frag in fragments:
            assert frag in msg, f"{frag!r} not in {msg!r}"
    finally:
        lmp.close()


def test_atom_style_must_be_sph():
    lmp = lammps_slm.lammps()
    try:
        run_lines(lmp, ["units si", "atom_style atomic", "region b block 0 1 0 1 0 1",
                        "create_box 1 b"])
        with pytest.raises(Exception, match="Fix slm requires atom_style sph"):
            lmp.command(HUB)
    finally:
        lmp.close()


@pytest.mark.parametrize("argv,fragment", [
    (["verify", "stefan", "--np", "0"], "rank count must be >= 1, got 0"),
    (["run", "deck", "--np", "-2"], "rank count must be >= 1, got -2"),
    (["demo", "--np", "two"], "expected a rank count, got 'two'"),
    (["bench", "full", "--np", "1,0"], "rank count must be >= 1, got 0"),
])
def test_cli_rank_count_must_be_positive(argv, fragment, capsys):
    # a run on no ranks used to go ahead (in one process) and report np 0
    from lammps_slm import cli
    with pytest.raises(SystemExit) as info:
        cli.main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "argument --np" in err and fragment in err


def overflow_cases():
    """Every number of a USER-SLM command in the doc decks, replaced by 1e999."""
    cases = []
    for block, cmds, ci, words, _ in doc_slm_commands():
        for wi, w in enumerate(words[1:], start=1):
            if NUMBER.fullmatch(w):
                bad = " ".join(words[:wi] + ["1e999"] + words[wi + 1:])
                cases.append(pytest.param(cmds[:ci], bad, id=f"{block}:{ci}:{wi}"))
    return cases


@pytest.mark.parametrize("setup,bad", overflow_cases())
def test_every_doc_number_rejects_overflow(setup, bad, tmp_path, monkeypatch):
    # each number a style reads goes through a check that names it (std::stod's
    # out_of_range exception aborted the process before)
    monkeypatch.chdir(tmp_path)
    lmp = lammps_slm.lammps()
    try:
        run_lines(lmp, setup)
        with pytest.raises(Exception) as info:
            lmp.command(bad)
        assert "1e999" in str(info.value), str(info.value)
    finally:
        lmp.close()
