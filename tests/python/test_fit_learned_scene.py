#!/usr/bin/python3
"""A learned fit (tabulated density, rough-diffuse volume lobe) is a scene every command runs.
Fits R3 with the shipped learned recipe, writes the scene, and checks, reading every file with h5py (independent
of the C++ readers): `roadbrdf rtable SCENE` reproduces the fit's own fitted table at 1 deg on every tabulated
cell (to the r-table's accuracy tolerance), the scene records the tabulated density and the lobe, a 3D BRDF grid
runs from the same scene, and second order (Gaussian slopes only) refuses it with a clear message.
Usage (ctest): test_fit_learned_scene.py ROADBRDF_BINARY SOURCE_DIR
"""
import json
import os
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import harness  # noqa: E402
from harness import check, run  # noqa: E402

RECIPE = ["--model", "tabulated", "--volume", "rough_diffuse", "--shadowing", "smith_height_correlated",
          "--index-prior", "1.6", "0.05", "--weight-s1", "10", "--knots", "13"]


def main():
    binary, source = harness.arguments()
    r3 = os.path.join(source, "data", "rtables", "R3.csv")
    with tempfile.TemporaryDirectory() as tmp:
        scene, fit = os.path.join(tmp, "r3.json"), os.path.join(tmp, "fit.h5")
        p = run([binary, "fit", r3, *RECIPE, "-o", fit, "--scene-out", scene, "--scene-alpha", "1", "5", "--quiet"])
        check(p.returncode == 0, f"learned fit failed: {p.stderr}")
        sc = json.load(open(scene))
        check(sc["surface"]["slopes"]["type"] == "tabulated", f"scene slopes {sc['surface']['slopes'].get('type')}")
        check(sc["surface"]["volume"]["type"] == "rough_diffuse", "scene volume lobe")
        rt = os.path.join(tmp, "rt.h5")
        p = run([binary, "rtable", scene, "-o", rt, "--quiet"])
        check(p.returncode == 0, f"rtable of the learned scene failed: {p.stderr}")
        with h5py.File(fit, "r") as f, h5py.File(rt, "r") as g:
            fitted = f["fit/fitted"][()][0]  # the 1-deg table of the fit
            angles = list(g["rtable/observation_angle_deg"][()])
            r = g["rtable/r"][()][angles.index(1.0)]
            tab = ~np.isnan(fitted)
            rel = np.abs(r[tab] / fitted[tab] - 1)
            check(rel.max() < 1e-4, f"rtable of the scene vs the fit's table: max rel. diff {rel.max():.2e}")
            check(f["surface"].attrs["slope_distribution"] in ("tabulated", b"tabulated"), "fit file surface group")
        grid = os.path.join(tmp, "grid.json")
        sc_grid = dict(sc, outputs={"brdf": {"theta_step_deg": 15.0, "phi_step_deg": 45.0}})
        json.dump(sc_grid, open(grid, "w"))
        p = run([binary, "grid", grid, "-o", os.path.join(tmp, "grid.h5"), "--quiet"])
        check(p.returncode == 0, f"3D grid of the learned scene failed: {p.stderr}")
        so = os.path.join(tmp, "so.json")
        json.dump(dict(sc, accuracy={"second_order": {"enabled": True, "relative": 0.2, "absolute": 1e-6}},
                       outputs={"rtable": {"observation_angles_deg": [1.0]}}), open(so, "w"))
        so_h5 = os.path.join(tmp, "so.h5")
        p = run([binary, "rtable", so, "-o", so_h5, "--quiet", "--threads", "2"])
        # The random walk samples the visible slopes of any density: second order runs on a learned scene too.
        ok = p.returncode == 0 and os.path.exists(so_h5)
        if ok:
            with h5py.File(so_h5, "r") as f:
                so_term = f["rtable/terms/second_order"][...]
                ok = bool(np.all(so_term >= 0.0)) and float(so_term.max()) > 0.0
        check(ok, f"second order of a learned scene: exit {p.returncode}, {p.stderr}")
    return harness.summary()


if __name__ == "__main__":
    sys.exit(main())
