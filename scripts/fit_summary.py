#!/usr/bin/python3
"""The figures of one fit, read from its file (`roadbrdf fit ... -o FIT.h5`), for the study scripts.

Prints the requested fields, tab-separated, in the order asked, of the table at the first observation angle:
  n         the fitted index with its 1-sigma uncertainty ("1.637 ± 0.036", or "3 (at the bound)")
  n_value   the index alone
  n_ok      "yes" when n lies in [1.3, 2.0] (the physical range of the targets), else "**no**"
  rms       rms log error over the fitted cells ("11.8 %")
  rms_ok    "yes" when the rms log error is at most 10 % (the target), else "**no**"
  holdout   rms log error over the held-out cells ("–" without --holdout)
  max       max relative error
  s1_diff   S1 fitted / measured - 1
  class     the R/C class of the fitted table against the measured one ("R4/C2 / R4/C2")
  bound     the parameters at a bound ("none", or their names)
  knots     the number of knots of a learned density ("–" for a parametric family)

The study scripts read these figures from the file, not from the text the command prints, so that a change of the
report's layout cannot change a study.

Usage: scripts/fit_summary.py FIT.h5 FIELD [FIELD ...]
"""
import json
import math
import sys

import h5py
import numpy as np


def text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def percent(x):
    return "–" if not math.isfinite(x) else "%.1f %%" % (100.0 * x)


def fields(path):
    with h5py.File(path, "r") as f:
        fit = f["fit"]
        p = fit["parameters"].attrs
        integrals = fit["integrals"]
        errors = fit["table_errors"]
        n = float(p["n"])
        n_text = ("%.5g (at the bound)" % n) if int(p["n_at_bound"]) else "%.5g ± %.2g" % (n, float(p["n_sigma"]))
        classes = {k: json.loads(text(integrals.attrs[k]))[0] for k in integrals.attrs}
        s1 = float(integrals["S1_fitted"][0]) / float(integrals["S1_measured"][0]) - 1.0
        bound = [text(b) for b in np.atleast_1d(json.loads(text(fit.attrs["parameters_at_bound"])))]
        knots = "–"
        if "density" in fit:
            knots = str(fit["density"]["slope"].shape[0])
        rms = float(errors["rms_log_error"][0])
        yes = lambda ok: "yes" if ok else "**no**"  # noqa: E731
        return {
            "n": n_text,
            "n_value": "%.6g" % n,
            "n_ok": yes(1.3 <= n <= 2.0),
            "rms": percent(rms),
            "rms_ok": yes(rms <= 0.10),
            "holdout": percent(float(errors["holdout_rms_log_error"][0])),
            "max": "%.0f %%" % (100.0 * float(errors["max_relative_error"][0])),
            "s1_diff": "%+.1f %%" % (100.0 * s1),
            "class": "%s/%s / %s/%s" % (classes["class_R_measured"], classes["class_C_measured"],
                                        classes["class_R_fitted"], classes["class_C_fitted"]),
            "bound": "; ".join(bound) if bound else "none",
            "knots": knots,
        }


def table_at(path, angle_deg=1.0):
    """The fitted table of FIT.h5 at the observation angle nearest angle_deg, for the study scripts that work on
    cells: a dict of measured, fitted, relative_residual (29 x 20 arrays), used (bool, the fitted cells), tan_gamma
    and beta_deg."""
    with h5py.File(path, "r") as f:
        fit = f["fit"]
        k = int(np.argmin(np.abs(fit["observation_angle_deg"][()] - angle_deg)))
        table = {name: fit[name][()][k] for name in ("measured", "fitted", "relative_residual")}
        table["used"] = fit["used"][()][k] == 1
        table["tan_gamma"], table["beta_deg"] = fit["tan_gamma"][()], fit["beta_deg"][()]
    return table


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    values = fields(sys.argv[1])
    unknown = [k for k in sys.argv[2:] if k not in values]
    if unknown:
        sys.exit("fit_summary.py: unknown field(s) %s; known: %s" % (", ".join(unknown), ", ".join(values)))
    print("\t".join(values[k] for k in sys.argv[2:]))


if __name__ == "__main__":
    main()
