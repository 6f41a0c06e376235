#!/usr/bin/python3
"""roadbrdf fit --atlas (docs/atlas.md): starting from the nearest atlas entries.

Usage (ctest): test_atlas_fit.py ROADBRDF_BINARY SOURCE_DIR
(a) on the CIE tables R2 and C2 the fit started from a small atlas ends at a cost no higher than the fit from the
    fixed pre-scan grid (relative 1e-6), by the r-tables and (an atlas without r-tables) by Q0, S1, S2;
(b) an atlas whose fixed parameters the fit cannot reproduce (alpha_s > 0, another observation angle, an axis the
    fit has no parameter for) and --atlas with another slope model are refused: exit 2, a message naming --atlas.
"""
import json
import os
import shutil
import sys
import tempfile

import h5py

sys.path.insert(0, os.path.dirname(__file__))
import harness  # noqa: E402
from harness import check  # noqa: E402

binary, source = harness.arguments()
if not os.path.exists(os.path.join(os.path.dirname(binary), "roadbrdf-fit")):
    harness.skip("no roadbrdf-fit beside roadbrdf (built without Ceres)")
    sys.exit(harness.summary(skippable=True))
tmp = tempfile.mkdtemp(prefix="roadbrdf-atlas-fit-")


def atlas(name, scene, axes, store):
    spec = os.path.join(tmp, name + ".json")
    with open(spec, "w") as stream:
        json.dump({"name": name, "scene": scene, "axes": axes, "store": store}, stream)
    out = os.path.join(tmp, name + ".h5")
    p = harness.run([binary, "atlas", spec, "-o", out, "--quiet"])
    check(p.returncode == 0, "atlas %s: %s" % (name, p.stderr))
    return out


def fit_cost(table, extra):
    out = os.path.join(tmp, "fit.h5")
    if os.path.exists(out):
        os.remove(out)
    p = harness.run([binary, "fit", table, "-o", out, "--quiet"] + extra)
    check(p.returncode == 0, "fit %s %s: %s" % (table, extra, p.stderr))
    with h5py.File(out, "r") as f:
        return float(f["fit"].attrs["cost"]), p.stdout


AXES = {"n": [1.2, 1.6, 2.2], "s": {"start": 0.2, "stop": 4.0, "count": 8, "spacing": "log"},
        "alpha_v": {"start": 0.02, "stop": 0.3, "count": 4, "spacing": "log"}, "alpha_sc_fraction": [0.5, 1.0]}
BASE = {"surface": {"n": 1.5, "s": 1.0}}
with_r = atlas("with-r", BASE, AXES, ["rtable", "Q0", "S1", "S2"])
without_r = atlas("without-r", BASE, AXES, ["Q0", "S1", "S2"])

# (a)
for t in ["R2", "C2"]:
    table = os.path.join(source, "data", "rtables", t + ".csv")
    grid, _ = fit_cost(table, [])
    by_r, out = fit_cost(table, ["--atlas", with_r])
    check("nearest the table by r-tables" in out, "%s: says how the starts were chosen: %r" % (t, out[:200]))
    check(by_r <= grid * (1 + 1e-6), "%s: atlas start (r-tables) cost %.9g <= grid start %.9g" % (t, by_r, grid))
    by_q, out = fit_cost(table, ["--atlas", without_r])
    check("by Q0, S1, S2" in out, "%s: without r-tables by Q0, S1, S2: %r" % (t, out[:200]))
    check(by_q <= grid * (1 + 1e-6), "%s: atlas start (Q0, S1, S2) cost %.9g <= grid start %.9g" % (t, by_q, grid))

# (b)
table = os.path.join(source, "data", "rtables", "R2.csv")
bad = [
    (atlas("specular", {"surface": {"n": 1.5, "s": 1.0, "alpha_s": 0.1}}, {"n": [1.4, 1.6]}, ["Q0", "S1", "S2"]), [],
     "alpha_s"),
    (atlas("angle", {"surface": {"n": 1.5, "s": 1.0}, "outputs": {"rtable": {"observation_angles_deg": [2.29]}}},
           {"n": [1.4, 1.6]}, ["Q0", "S1", "S2"]), [], "observation angle"),
    (atlas("k-axis", BASE, {"k": [0.0, 0.1]}, ["Q0", "S1", "S2"]), [], "axis k"),
    (with_r, ["--model", "student_t"], "--model gaussian"),
]
for path, extra, word in bad:
    p = harness.run([binary, "fit", table, "--quiet", "--atlas", path] + extra)
    check(p.returncode == 2 and "--atlas" in p.stderr and word in p.stderr,
          "refused (%s): exit %d: %s" % (word, p.returncode, p.stderr.strip()))

shutil.rmtree(tmp)
sys.exit(harness.summary())
