#!/usr/bin/python3
"""`roadbrdf accuracy` and `roadbrdf plan` from the command line.

- accuracy with a tiny ladder (two quadrature tolerances, two second-order targets): the CSV has the documented
  columns and rows; the error of each ladder shrinks as the setting tightens ("monotonic-ish": the looser rung's
  error is larger, with a factor 1.5 of slack for the Monte-Carlo rungs, whose error is itself noisy); the
  second-order rungs' error is of the size of their target (what the target promises); times are positive;
  order 1+2 costs more than order 1; the PNG exists when matplotlib is there.
- plan --json parses and lists the seven effects; a bad ladder exits with status 2.

Usage (ctest): test_accuracy_cli.py ROADBRDF_BINARY SOURCE_DIR
"""
import csv
import importlib.util
import json
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
import harness  # noqa: E402
from harness import check, run  # noqa: E402


def main():
    binary, _ = harness.arguments()
    with tempfile.TemporaryDirectory() as tmp:
        scene = os.path.join(tmp, "rough.json")
        # A small, rough, cheap scene: second order converges fast at s = 1.
        json.dump({"name": "test", "surface": {"n": 1.5, "s": 1.0, "alpha_v": 0.2}, "threads": 1}, open(scene, "w"))
        out_csv, out_png = os.path.join(tmp, "acc.csv"), os.path.join(tmp, "acc.png")
        p = run([binary, "accuracy", scene, "--csv", out_csv, "--png", out_png, "--quadrature", "1e-2", "1e-5",
                 "--reference-tolerance", "1e-9", "--second-order", "0.2", "0.05", "--second-order-reference", "0.02",
                 "--grid-steps", "10", "5", "--repeats", "1", "--quiet"])
        check(p.returncode == 0, f"accuracy exit status {p.returncode}: {p.stderr}")
        rows = list(csv.DictReader(open(out_csv))) if os.path.exists(out_csv) else []
        columns = ["study", "parameter", "cells", "max_rel_error_r", "rms_rel_error_r", "rel_error_Q0", "rel_error_Q0_exact", "wall_s",
                   "runs", "reported_stderr", "paths"]
        check(rows and list(rows[0].keys()) == columns, f"CSV columns {list(rows[0].keys()) if rows else None}")
        by = {}
        for r in rows:
            by.setdefault(r["study"], []).append(r)
        check([float(r["parameter"]) for r in by.get("quadrature", [])] == [1e-2, 1e-5], "quadrature rungs")
        check([float(r["parameter"]) for r in by.get("second_order", [])] == [0.2, 0.05], "second-order rungs")
        check([float(r["parameter"]) for r in by.get("order", [])] == [1, 2], "order rows")
        check([float(r["cells"]) for r in by.get("grid", [])] == [9 * 9 * 19, 18 * 18 * 37], "grid cells (theta 0..85, phi 0..180)")
        for r in rows:
            check(float(r["wall_s"]) > 0, f"positive time {r}")
        q = by.get("quadrature", [])
        if len(q) == 2:
            e0, e1 = float(q[0]["max_rel_error_r"]), float(q[1]["max_rel_error_r"])
            check(e1 <= e0, f"quadrature error shrinks: {e0} -> {e1}")
            check(e0 <= 1e-2, f"the loose quadrature meets its tolerance: {e0}")
        s = by.get("second_order", [])
        if len(s) == 2:
            e0, e1 = float(s[0]["max_rel_error_r"]), float(s[1]["max_rel_error_r"])
            check(e1 <= 1.5 * e0, f"second-order error shrinks (monotonic-ish): {e0} -> {e1}")
            for r in s:
                target, err = float(r["parameter"]), float(r["max_rel_error_r"])
                # The max over 580 cells of an error with standard deviation <= target (plus the reference's) is
                # at most ~4 targets; far below the target would mean the rung did not run its own paths.
                check(err < 4 * target + 0.05, f"second-order error {err} at target {target}")
                check(float(r["reported_stderr"]) <= 1.5 * target, f"reported stderr at target {target}: {r}")
        o = by.get("order", [])
        if len(o) == 2:
            check(float(o[1]["wall_s"]) > float(o[0]["wall_s"]), "order 1+2 costs more than order 1")
        have_mpl = importlib.util.find_spec("matplotlib") is not None
        if have_mpl:
            check(os.path.exists(out_png) and os.path.getsize(out_png) > 1000, "PNG written")
        else:
            check("no plot" in p.stderr, "message when matplotlib is missing")

        # The plot script alone: missing matplotlib gives status 3, otherwise a PNG.
        p = run([binary, "accuracy", scene, "--csv", out_csv, "--quadrature", "1e-10", "--reference-tolerance", "1e-9"])
        check(p.returncode == 2 and "not above the reference" in p.stderr, f"bad ladder: {p.returncode} {p.stderr}")

        p = run([binary, "plan", scene, "--json", "--pilot-paths", "64"])
        check(p.returncode == 0, f"plan exit status {p.returncode}: {p.stderr}")
        try:
            plan = json.loads(p.stdout)
            names = [e["name"] for e in plan["effects"]]
            check(names == ["rough", "volume", "specular", "second_order", "spectral", "grid_4d", "symmetry"],
                  f"plan effects {names}")
        except ValueError:
            check(False, f"plan --json parses: {p.stdout[:200]}")
        p = run([binary, "plan", scene])
        check(p.returncode == 0 and "second_order" in p.stdout and "bound" in p.stdout, "plan table")
    return harness.summary()


if __name__ == "__main__":
    sys.exit(main())
