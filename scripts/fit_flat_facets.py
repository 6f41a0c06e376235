#!/usr/bin/python3
"""What the facets that no cell sees do in the shipped learned fits.

A cell of an r-table sees the facets whose slope is that of the half vector of its two directions (observer 1 deg
above the road, docs/conventions.md). The smallest such slope over the fitted cells bounds what the table can say
about the density directly; facets flatter than it reflect only into directions outside the table (the mirror
direction of the observer is at tan gamma = 57). They still act on every cell through the density's own Smith
Lambda: a surface whose facets are mostly flat shadows little.

For each shipped learned fit (tables/<T>-learned.scene.json, tables/<T>-learned-fit.h5) this script prints:
- the smallest slope a fitted cell sees (from the geometry, independent of the code) and the first knot r_1;
- the share of the facets below r_1 (the normalised density's mass on [0, r_1], computed here from the scene's
  samples with the interpolant of model/tabulated_slopes.h, re-implemented independently);
- f = alpha_sc / alpha_sc_ref of the fit;
- the fit's rms log error (`roadbrdf rtable` of the shipped scene against the measured table), and that of the
  same scene with the flat facets removed: W(0) set to W(r_1), alpha_sc scaled by the same factor, so that the
  rough term is unchanged at every slope >= r_1 (f becomes f times the share of the facets kept); only the Smith
  Lambda (and rho_surf) of the density change; the ratios of the rough and of the volume term over the fitted
  cells (median, min ... max) show which: D and Fresnel are the same in both, so the rough term changes by the
  shadowing alone.

Usage: scripts/fit_flat_facets.py ROADBRDF [SOURCE_DIR]   (docs/fit-data/flat-facets.md is built around its output)
"""
import json
import math
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

from fit_summary import table_at

TABLES = ["R1", "R2", "R3", "R4", "C1", "C2"]


def pchip_slopes(r, w):
    """The slopes of the monotone cubic Hermite interpolant (Fritsch-Carlson, Brodlie's weights, 0 at r_0)."""
    delta = np.diff(w) / np.diff(r)
    d = np.zeros_like(w)
    for j in range(1, len(r) - 1):
        if delta[j - 1] * delta[j] <= 0:
            continue
        h0, h1 = r[j] - r[j - 1], r[j + 1] - r[j]
        w1, w2 = 2 * h1 + h0, h1 + 2 * h0
        d[j] = (w1 + w2) / (w1 / delta[j - 1] + w2 / delta[j])
    d[-1] = delta[-1]
    return d


def interval_masses(r, w):
    """2 pi integral W(x) x dx over each interval (never below 0), by 64-point Gauss-Legendre."""
    d = pchip_slopes(r, w)
    x, g = np.polynomial.legendre.leggauss(64)
    out = []
    for j in range(len(r) - 1):
        a, b = r[j], r[j + 1]
        h = b - a
        t = 0.5 * (x + 1)
        v = ((2 * t**3 - 3 * t**2 + 1) * w[j] + (t**3 - 2 * t**2 + t) * h * d[j]
             + (-2 * t**3 + 3 * t**2) * w[j + 1] + (t**3 - t**2) * h * d[j + 1])
        out.append(2 * math.pi * 0.5 * h * np.sum(g * np.maximum(v, 0) * (a + t * h)))
    return np.array(out)


def smallest_seen_slope(tan_gamma, beta_deg, used, alpha_deg=1.0):
    """The smallest half-vector slope over the used cells (docs/conventions.md, observer on -x)."""
    a = math.radians(alpha_deg)
    w_o = np.array([-math.cos(a), 0.0, math.sin(a)])
    best = math.inf
    for i, tg in enumerate(tan_gamma):
        g = math.atan(tg)
        for j, b in enumerate(beta_deg):
            if not used[i, j]:
                continue
            bb = math.radians(b)
            h = np.array([math.sin(g) * math.cos(bb), math.sin(g) * math.sin(bb), math.cos(g)]) + w_o
            best = min(best, math.hypot(h[0], h[1]) / h[2])
    return best


def rms_log(binary, scene, measured, used, workdir, name):
    path = os.path.join(workdir, name + ".json")
    with open(path, "w") as f:
        json.dump(scene, f)
    out = os.path.join(workdir, name + ".h5")
    subprocess.run([binary, "rtable", path, "--alpha", "1", "-o", out, "--quiet"], check=True,
                   stdout=subprocess.DEVNULL)
    with h5py.File(out, "r") as f:
        r = f["rtable/r"][()].reshape(measured.shape)
        terms = {k: f["rtable/terms/" + k][()].reshape(measured.shape) for k in ("rough", "volume")}
    cells = used & np.isfinite(measured) & (measured > 0)
    return 100 * math.sqrt(np.mean(np.log(r[cells] / measured[cells]) ** 2)), {k: v[cells] for k, v in terms.items()}


def main():
    binary = sys.argv[1]
    source = sys.argv[2] if len(sys.argv) > 2 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    print("| table | smallest slope a cell sees | r_1 | facets below r_1 | f | rms log, shipped scene | "
          "without the facets below r_1 (f then) | rough term without / shipped | volume term without / shipped |")
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as work:
        for t in TABLES:
            with open(os.path.join(source, "tables", "%s-learned.scene.json" % t)) as f:
                scene = json.load(f)
            table = table_at(os.path.join(source, "tables", "%s-learned-fit.h5" % t))
            measured, used, tan_gamma, beta = table["measured"], table["used"], table["tan_gamma"], table["beta_deg"]
            scene["outputs"] = {"rtable": {"observation_angles_deg": [1.0], "spectral": False}}
            surface = scene["surface"]
            r = np.array(surface["slopes"]["slope"], dtype=float)
            w = np.array(surface["slopes"]["density"], dtype=float)
            masses = interval_masses(r, w)
            total = masses.sum()
            f_fit = surface["alpha_sc"] / (0.25 * math.pi * w[0] / total)
            rms_shipped, terms_shipped = rms_log(binary, scene, measured, used, work, t + "-shipped")
            w_flat = w.copy()
            w_flat[0] = w[1]
            kept = interval_masses(r, w_flat).sum() / total
            surface["slopes"]["density"] = list(w_flat)
            surface["alpha_sc"] *= w[1] / w[0]
            rms_without, terms_without = rms_log(binary, scene, measured, used, work, t + "-without")
            ratio = {k: terms_without[k] / terms_shipped[k] for k in terms_shipped}
            spread = lambda x: "%.3g (%.3g … %.3g)" % (np.median(x), x.min(), x.max())  # noqa: E731
            print("| %s | %.4f | %.4f | %.1f %% | %.3f | %.1f %% | %.1f %% (%.3f) | %s | %s |"
                  % (t, smallest_seen_slope(tan_gamma, beta, used), r[1], 100 * masses[0] / total, f_fit,
                     rms_shipped, rms_without, f_fit * kept, spread(ratio["rough"]), spread(ratio["volume"])))


if __name__ == "__main__":
    main()
