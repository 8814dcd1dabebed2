"""Verification cases: each module has NAME, DESCRIPTION, RESOLUTIONS and
run(resolution, np_ranks, outdir, ...) returning metrics, references and verdict."""

from . import (gaussian_conduction, hatch, hydrostatic, laser_deposit, line_scan, marangoni_layer,
               oscillating_drop, poiseuille, powder_multilayer, powder_track, spot_melting, square_droplet, static_drop, stefan,
               thermal_expansion)

CASES = {m.NAME: m for m in (stefan, hydrostatic, poiseuille, thermal_expansion, static_drop,
                              square_droplet, oscillating_drop, marangoni_layer, laser_deposit,
                              gaussian_conduction, line_scan, spot_melting, powder_track,
                              powder_multilayer, hatch)}
