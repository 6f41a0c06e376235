#!/usr/bin/python3
"""Two sets of cells that see the same facets and that the shipped learned fit misses in opposite directions.

In the model every cell of an r-table is the slope density at the slope of its half vector times factors of its
two directions: Fresnel's reflectance at the facet (local incidence delta, cos delta = |w_i + w_o| / 2), the
shadowing of the light and the masking of the observer, the Jacobian of the half vector, and the volume term. Where
two sets of cells see the same slopes, the density cancels from their ratio, and a miss of opposite sign on the two
sets is a miss of the ratio of those factors. For R4 and C2 this script prints, per set: the cells, their
half-vector slopes, the incidence gamma of the light, the local incidence delta, Fresnel's reflectance at delta
for the fit's n, and the fit's mean log residual (tables/<T>-learned-fit.h5 and -learned.scene.json). The geometry
is that of docs/conventions.md (observer on -x at 1 deg), computed here independently of the code.

Usage: scripts/fit_same_slopes.py [SOURCE_DIR]   (docs/fit-data/residuals-by-size.md cites its output)
"""
import json
import math
import os
import sys

import numpy as np

from fit_summary import table_at

# (table, label, tan gamma range, beta range in degrees), two sets per table as docs/fit.md names them.
SETS = [
    ("R4", "A", (1.5, 2.0), (0, 5)),
    ("R4", "B", (8.0, 12.0), (2, 2)),
    ("C2", "A", (4.0, 9.0), (2, 10)),
    ("C2", "B", (0.75, 1.75), (15, 30)),
]


def fresnel_dielectric(cos_i, n):
    """Unpolarised reflectance of a plane dielectric interface of index n (stable form)."""
    sin2_t = (1 - cos_i * cos_i) / (n * n)
    cos_t = math.sqrt(max(0.0, 1 - sin2_t))
    rs = (cos_i - n * cos_t) / (cos_i + n * cos_t)
    rp = (n * cos_i - cos_t) / (n * cos_i + cos_t)
    return 0.5 * (rs * rs + rp * rp)


def cell_geometry(tan_gamma, beta_deg, alpha_deg=1.0):
    a, g, b = math.radians(alpha_deg), math.atan(tan_gamma), math.radians(beta_deg)
    w_o = np.array([-math.cos(a), 0.0, math.sin(a)])
    w_i = np.array([math.sin(g) * math.cos(b), math.sin(g) * math.sin(b), math.cos(g)])
    h = w_i + w_o
    slope = math.hypot(h[0], h[1]) / h[2]
    cos_delta = 0.5 * np.linalg.norm(h)
    return slope, math.degrees(g), math.degrees(math.acos(cos_delta)), cos_delta


def main():
    source = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    print("| table | set | cells (tan γ; β) | count | half-vector slope | γ of the light | local incidence δ | "
          "Fresnel at δ (fit's n) | mean log residual |")
    print("|---|---|---|---|---|---|---|---|---|")
    for table, label, (t_lo, t_hi), (b_lo, b_hi) in SETS:
        fit = table_at(os.path.join(source, "tables", "%s-learned-fit.h5" % table))
        residual, used, tan_gamma, beta = fit["relative_residual"], fit["used"], fit["tan_gamma"], fit["beta_deg"]
        with open(os.path.join(source, "tables", "%s-learned.scene.json" % table)) as f:
            n = json.load(f)["surface"]["n"]
        rows = []
        for i, tg in enumerate(tan_gamma):
            for j, b in enumerate(beta):
                if t_lo <= tg <= t_hi and b_lo <= b <= b_hi and used[i, j] and np.isfinite(residual[i, j]):
                    slope, gamma, delta, cos_delta = cell_geometry(tg, b)
                    rows.append((slope, gamma, delta, fresnel_dielectric(cos_delta, n), math.log1p(residual[i, j])))
        x = np.array(rows)
        span = lambda c, fmt: (fmt + " … " + fmt) % (x[:, c].min(), x[:, c].max())  # noqa: E731
        print("| %s | %s | %g–%g; %g–%g° | %d | %s | %s° | %s° | %s | %+.1f %% |"
              % (table, label, t_lo, t_hi, b_lo, b_hi, len(rows), span(0, "%.2f"), span(1, "%.0f"), span(2, "%.0f"),
                 span(3, "%.2f"), 100 * x[:, 4].mean()))


if __name__ == "__main__":
    main()
