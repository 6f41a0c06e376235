#!/usr/bin/python3
"""roadbrdf fit / export from the command line, read back with h5py (an independent reader).

- A table computed by `roadbrdf rtable` from a scene with known parameters, fitted from its .h5 file, gives the
  scene's parameters back (noise-free: to 0.5 %), and FIT.h5 has the documented layout.
- export converts CSV -> grid text -> CSV without changing a number; .h5 -> grid text at a chosen angle.
- `fit --road`: the road-luminance deltas it reports and stores equal those of two `roadbrdf luminance` runs, one
  on the measured table and one on the fitted table written by --rtables-out.
- Bad input exits with status 2 and a message naming the problem.

Usage (ctest): test_fit_cli.py ROADBRDF_BINARY SOURCE_DIR
"""
import json
import math
import os
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import harness  # noqa: E402
from harness import check, run  # noqa: E402


def read_csv(path):
    rows = [line.rstrip("\n").split(",") for line in open(path) if line.strip()]
    return np.array([[float(c) if c.strip() else np.nan for c in row[1:]] for row in rows[1:]])


def road_deltas(binary, source, tmp):
    """fit --road against `roadbrdf luminance` run on the measured and on the fitted table."""
    r3 = os.path.abspath(os.path.join(source, "data", "rtables", "R3.csv"))
    road = json.load(open(os.path.join(source, "docs", "road-luminance", "two-lane-r3.json")))
    road["luminaires"]["photometry"] = os.path.abspath(os.path.join(source, "data", "photometry", "synthetic-road.ldt"))
    road_file = os.path.join(tmp, "road.json")
    json.dump(road, open(road_file, "w"))
    fit, fitted = os.path.join(tmp, "fit-road.h5"), os.path.join(tmp, "fitted-R3.csv")
    p = run([binary, "fit", r3, "--road", road_file, "--quiet", "-o", fit, "--rtables-out", fitted,
             "--scene-alpha", "1"])
    check(p.returncode == 0 and "road luminance (two-lane road" in p.stdout, f"fit --road: {p.stdout} {p.stderr}")
    figures = {}
    for what, surface in (("measured", {"file": r3}), ("fitted", {"file": fitted})):
        road["surface"] = surface
        json.dump(road, open(road_file, "w"))
        p = run([binary, "luminance", road_file, "--json"])
        check(p.returncode == 0, f"luminance on the {what} table: {p.stderr}")
        figures[what] = json.loads(p.stdout)["standard"] if p.returncode == 0 else None
    if not all(figures.values()):
        return
    with h5py.File(fit, "r") as f:
        g = f["fit/road_luminance"]
        for key, name in (("L_avg", "delta_L_avg"), ("U0", "delta_U0"), ("Ul", "delta_Ul")):
            expected = figures["fitted"][key] / figures["measured"][key] - 1
            got = float(g[name][0])
            check(abs(got - expected) < 1e-6, f"{name}: fit --road {got}, luminance runs {expected}")
            check(abs(expected) > 1e-3, f"{name}: the Gaussian fit of R3 changes the road ({expected})")


def main():
    binary, source = harness.arguments()
    tables = os.path.join(source, "data", "rtables")  # the repository's CIE standard tables
    r1 = os.path.join(tables, "R1.csv")
    if not os.path.isfile(r1):
        check(False, f"CIE r-table not found: {r1} (the repository's data/rtables/)")
        return harness.summary()
    with tempfile.TemporaryDirectory() as tmp:
        truth = {"n": 1.6, "s": 2.2, "alpha_sc": 0.5 * 2.2 ** 2 / 4, "alpha_v": 0.22}
        scene = os.path.join(tmp, "scene.json")
        json.dump({"name": "known", "surface": dict(truth, alpha_s=0.0),
                   "outputs": {"rtable": {"observation_angles_deg": [1.0, 5.0]}}}, open(scene, "w"))
        rt = os.path.join(tmp, "rt.h5")
        p = run([binary, "rtable", scene, "-o", rt, "--quiet"])
        check(p.returncode == 0, f"rtable failed: {p.stderr}")
        fit = os.path.join(tmp, "fit.h5")
        p = run([binary, "fit", rt, "-o", fit, "--quiet"])
        check(p.returncode == 0, f"fit of an .h5 failed: {p.stderr}")
        with h5py.File(fit, "r") as f:
            par = f["fit/parameters"].attrs
            for k, v in truth.items():
                check(abs(par[k] / v - 1) < 5e-3, f"{k}: fitted {par[k]}, true {v}")
            g = f["fit"]
            for name in ("measured", "fitted", "relative_residual", "used", "tan_gamma", "beta_deg", "covariance"):
                check(name in g, f"/fit/{name} missing")
            m, r = g["measured"][()], g["fitted"][()]
            # Both observation angles of the file are fitted at once: one table per angle.
            check(m.shape == (2, 29, 20) and r.shape == (2, 29, 20), f"table shapes {m.shape} {r.shape}")
            check(np.allclose(g["observation_angle_deg"][()], [1.0, 5.0]), "observation angles of the fit")
            check(np.array_equal(np.isnan(m), np.isnan(r)), "fitted NaN pattern = measured NaN pattern")
            check(np.isnan(m).sum() == 2 * (580 - 396), f"staircase: {np.isnan(m).sum()} blank cells, expected 368")
            check(g["measured"].attrs["units"] in ("sr^-1", b"sr^-1"), "units of /fit/measured")
            check(g["covariance"].shape == (4, 4), "covariance is 4 x 4 for the Gaussian")
            check(float(g.attrs["rms_log_error"]) < 2e-3, f"noise-free rms {g.attrs['rms_log_error']}")
            check(f["surface"].attrs["slope_distribution"] in ("gaussian", b"gaussian"), "surface group")
        # The 5-degree table of the same file.
        p = run([binary, "fit", rt, "--alpha", "5", "--quiet"])
        check(p.returncode == 0 and "alpha_obs = 5 deg" in p.stdout, f"fit at 5 deg: {p.stdout} {p.stderr}")

        road_deltas(binary, source, tmp)

        # export round trip CSV -> grid text -> CSV, and .h5 -> grid text.
        txt, csv = os.path.join(tmp, "R1.txt"), os.path.join(tmp, "R1.csv")
        check(run([binary, "export", r1, "-o", txt]).returncode == 0, "export to txt")
        check(run([binary, "export", txt, "-o", csv]).returncode == 0, "export back to csv")
        a, b = read_csv(r1), read_csv(csv)
        check(a.shape == b.shape and np.allclose(a, b, rtol=1e-12, equal_nan=True), "CSV -> txt -> CSV keeps r")
        t5 = os.path.join(tmp, "rt5.txt")
        p = run([binary, "export", rt, "--alpha", "5", "-o", t5])
        check(p.returncode == 0 and "observation_angle_deg: 5" in open(t5).read(), f"h5 -> txt at 5 deg {p.stderr}")

        # Bad input: exit 2 with a message.
        p = run([binary, "fit", os.path.join(tmp, "table.xyz")])
        check(p.returncode == 2 and "table.xyz" in p.stderr, f"unknown extension: {p.returncode} {p.stderr}")
        bad = os.path.join(tmp, "bad.h5")
        open(bad, "w").write("not hdf5\n")
        p = run([binary, "fit", bad])
        check(p.returncode == 2 and "not a readable roadbrdf HDF5 file" in p.stderr, f"bad h5: {p.stderr}")
        p = run([binary, "fit", rt, "--alpha", "3"])
        check(p.returncode == 2 and "no r-table at observation angle 3 deg" in p.stderr, f"angle: {p.stderr}")
        p = run([binary, "fit", r1, "--model", "nope"])
        check(p.returncode == 2 and "available: gaussian" in p.stderr, f"model: {p.stderr}")
        p = run([binary, "fit", r1, "--road", os.path.join(tmp, "missing-road.json"), "-o", os.path.join(tmp, "no.h5")])
        check(p.returncode == 2 and "missing-road.json" in p.stderr and not os.path.exists(os.path.join(tmp, "no.h5")),
              f"missing road: {p.returncode} {p.stderr}")
        p = run([binary, "fit", r1, "--phase-asymmetry", "-o", os.path.join(tmp, "no.h5")])
        check(p.returncode == 2 and "--phase-asymmetry: needs --single-scattering" in p.stderr
              and not os.path.exists(os.path.join(tmp, "no.h5")), f"asymmetry alone: {p.returncode} {p.stderr}")
    return harness.summary()


if __name__ == "__main__":
    sys.exit(main())
