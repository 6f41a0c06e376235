#!/usr/bin/python3
"""Result files with second order, read by h5py (independent of the C++ reader).

Usage (ctest): test_second_order_file.py ROADBRDF_BINARY SOURCE_DIR
Checks: r = rough + volume + second_order; the rough term equals that of the first-order file bit for bit;
every cell met its target stderr <= max(absolute, relative * first-order r) when no cell is at the budget; the
volume term moved only by the order-2 albedo (a small rho_surf correction); the summary attributes agree with
the datasets; the layout checker accepts the file.
"""
import json
import os
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import harness  # noqa: E402
from check_layout import check_layout  # noqa: E402
from harness import check, run  # noqa: E402

binary, source = harness.arguments()

with tempfile.TemporaryDirectory() as tmp:
    scene = {"surface": {"n": 1.6, "s": 0.8, "alpha_v": 0.3},
             "accuracy": {"second_order": {"relative": 0.05, "absolute": 1e-7}}, "seed": 5}
    sp = os.path.join(tmp, "scene.json")
    json.dump(scene, open(sp, "w"))
    with_so, without = os.path.join(tmp, "so.h5"), os.path.join(tmp, "first.h5")
    run([binary, "rtable", sp, "--quiet", "--threads", "2", "-o", with_so], check=True)
    del scene["accuracy"]
    json.dump(scene, open(sp, "w"))
    run([binary, "rtable", sp, "--quiet", "--threads", "2", "-o", without], check=True)
    with h5py.File(with_so, "r") as f, h5py.File(without, "r") as g:
        r, rough, vol = f["rtable/r"][()], f["rtable/terms/rough"][()], f["rtable/terms/volume"][()]
        so, se = f["rtable/terms/second_order"][()], f["rtable/terms/second_order_stderr"][()]
        r1 = g["rtable/r"][()]
        check(np.array_equal(r, rough + vol + so), "r = rough + volume + second_order")
        check(np.array_equal(rough, g["rtable/terms/rough"][()]), "rough term unchanged by second order")
        check("second_order" not in g["rtable/terms"], "no second-order datasets when off")
        check(np.all(so >= 0) and np.all(se >= 0), "non-negative estimates and errors")
        attrs = f["rtable/terms/second_order"].attrs
        check(int(attrs["cells_at_budget"]) == 0, "no cell at the budget for this scene")
        target = np.maximum(1e-7, 0.05 * r1)
        check(np.all(se <= target * (1 + 1e-9)), "every cell met its stderr target")
        worst = np.max(np.where(r1 > 0, se / np.where(r1 > 0, r1, 1), 0))
        check(abs(float(attrs["worst_relative_stderr"]) - worst) <= 1e-12 * max(worst, 1e-300),
              "worst_relative_stderr is the largest stderr / first-order r")
        dv = (vol - g["rtable/terms/volume"][()]) / g["rtable/terms/volume"][()]
        check(np.all(dv <= 0) and np.all(dv > -0.01), "volume lowered by less than 1 % (rho_surf + order-2 albedo)")
        check(json.loads(f["provenance"].attrs["effects"]).count("second_order") == 1, "effects list second_order")
    layout = harness.load_layout(source)
    check(check_layout(with_so, layout) == [], "layout accepts the file with second order")
    check(check_layout(without, layout) == [], "layout accepts the file without")

    # A 4D grid whose plan turns second order off (asked for without "enabled", its estimated size below tau_2):
    # the grid is the first-order one and its file has no second-order terms.
    smooth = {"surface": {"n": 1.5, "s": 0.02, "alpha_sc": 1e-4, "alpha_v": 0.1},
              "outputs": {"brdf": {"theta_step_deg": 15, "phi_step_deg": 30}}, "seed": 5}
    first_sp, auto_sp = os.path.join(tmp, "smooth1.json"), os.path.join(tmp, "smooth_auto.json")
    json.dump(smooth, open(first_sp, "w"))
    json.dump(dict(smooth, accuracy={"effects": "auto", "second_order": {"relative": 0.9, "brdf": True,
                                                                          "max_paths": 4096}}), open(auto_sp, "w"))
    first4, auto4 = os.path.join(tmp, "smooth1.h5"), os.path.join(tmp, "smooth_auto.h5")
    run([binary, "grid", first_sp, "--4d", "--quiet", "-o", first4], check=True)
    p = run([binary, "plan", auto_sp, "--4d"])
    check(p.returncode == 0 and any(line.startswith("second_order") and " no " in line
                                    for line in p.stdout.splitlines()), f"the plan turns second order off: {p.stdout}")
    p = run([binary, "grid", auto_sp, "--4d", "--quiet", "-o", auto4])
    check(p.returncode == 0, f"4D grid with second order planned off: exit {p.returncode} {p.stderr}")
    if p.returncode == 0:
        with h5py.File(auto4, "r") as f, h5py.File(first4, "r") as g:
            check("second_order" not in f["brdf4d/terms"], "no second-order terms in /brdf4d")
            check(np.array_equal(f["brdf4d/q"][()], g["brdf4d/q"][()]), "the first-order 4D grid")
        check(check_layout(auto4, layout) == [], "layout accepts the 4D file")

sys.exit(harness.summary())
