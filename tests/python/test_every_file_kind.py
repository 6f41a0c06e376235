#!/usr/bin/env python3
"""Every kind of file the tool writes goes through its one write path: each has /surface and /provenance with the
effect plan (a JSON object naming every effect), the scene as run (valid JSON that the tool itself accepts as a
scene), and passes the layout check (schemas/output-layout.json, checked by check_layout.py, a reader of its own).

Kinds: rtable (first order; second order, built in a checkpoint; spectral alpha_v), grid (3D; 3D with second
order; 4D), plane, fit (-o FIT.h5 and --rtables-out), atlas.

usage: test_every_file_kind.py ROADBRDF_BINARY SOURCE_DIR
"""
import json
import os
import sys
import tempfile

import h5py

sys.path.insert(0, os.path.dirname(__file__))
import harness  # noqa: E402
from check_layout import check_layout  # noqa: E402
from harness import check, run  # noqa: E402

SURFACE = {"n": 1.5, "s": 0.7, "alpha_v": 0.2}
SO = {"relative": 0.2, "min_paths": 64, "max_paths": 2048, "rho_surf_paths": 1024, "rho_surf_nodes": 4}


def scene(tmp, name, **parts):
    path = os.path.join(tmp, name + ".json")
    with open(path, "w") as f:
        json.dump(dict({"name": name, "surface": SURFACE}, **parts), f)
    return path


def atlas_spec(tmp):
    path = os.path.join(tmp, "atlas.json")
    with open(path, "w") as f:
        json.dump({"scene": {"name": "atlas", "surface": SURFACE}, "axes": {"s": [0.5, 1.0], "n": [1.4, 1.6]},
                   "store": ["rtable", "Q0", "Qd", "S1", "S2", "classes", "rho_surf"]}, f)
    return path


def check_file(binary, tmp, layout, path, kind, expect_groups):
    check(os.path.exists(path), kind + ": file written")
    if not os.path.exists(path):
        return
    violations = check_layout(path, layout)
    check(not violations, kind + ": layout " + str(violations[:3]))
    with h5py.File(path, "r") as f:
        for g in ["surface", "provenance"] + expect_groups:
            check(g in f, kind + ": has /" + g)
        prov = f["provenance"].attrs
        plan = json.loads(prov["plan"])
        names = [e["name"] for e in plan.get("effects", [])]
        check(names == ["rough", "volume", "specular", "second_order", "spectral", "grid_4d", "symmetry"],
              kind + ": /provenance/plan names every effect (" + str(names) + ")")
        check(isinstance(json.loads(prov["skipped_effects"]), list), kind + ": skipped_effects")
        as_run = json.loads(prov["scene_json"])
    # The scene as run is a scene the tool accepts.
    again = os.path.join(tmp, kind.replace(" ", "_") + ".again.json")
    with open(again, "w") as f:
        json.dump(as_run, f)
    p = run([binary, "plan", again])
    check(p.returncode == 0, kind + ": /provenance/scene_json is a valid scene (" + p.stderr.strip()[:200] + ")")


def main():
    binary, source = harness.arguments()
    layout = harness.load_layout(source)
    with tempfile.TemporaryDirectory() as tmp:
        out = lambda name: os.path.join(tmp, name + ".h5")  # noqa: E731
        jobs = [
            ("rtable", [binary, "rtable", "--quiet", "-o", out("rtable")], ["rtable"]),
            ("rtable second order", [binary, "rtable", scene(tmp, "so", accuracy={"second_order": SO}), "--quiet",
                                     "-o", out("so")], ["rtable"]),
            ("rtable spectral", [binary, "rtable", scene(tmp, "spec", surface=dict(SURFACE, alpha_v={
                "wavelength_nm": [380, 780], "value": [0.1, 0.3]}), outputs={"rtable": {"spectral": True}}),
                "--quiet", "-o", out("spec")], ["rtable", "rtable/spectral"]),
            ("grid 3d", [binary, "grid", scene(tmp, "g3", outputs={"brdf": {"theta_step_deg": 10, "phi_step_deg": 20}}),
                         "--quiet", "-o", out("g3")], ["rtable", "brdf"]),
            ("grid 3d second order", [binary, "grid", scene(tmp, "g3so", outputs={"brdf": {"theta_step_deg": 30,
                                      "phi_step_deg": 60}}, accuracy={"second_order": dict(SO, brdf=True)}),
                                      "--quiet", "-o", out("g3so")], ["rtable", "brdf"]),
            ("grid 4d", [binary, "grid", scene(tmp, "g4", outputs={"brdf": {"theta_step_deg": 15, "phi_step_deg": 30}}),
                         "--4d", "--quiet", "-o", out("g4")], ["rtable", "brdf4d"]),
            ("atlas", [binary, "atlas", atlas_spec(tmp), "--quiet", "-o", out("atlas")], ["atlas"]),
            ("plane", [binary, "plane", "--s", "1", "--n", "1.5", "--theta1", "60", "--step", "30", "--max-paths",
                       "4096", "--quiet", "-o", out("plane")], ["plane"]),
        ]
        for kind, args, groups in jobs:
            p = run(args)
            check(p.returncode == 0, kind + ": exit 0 (" + p.stderr.strip()[:300] + ")")
            check_file(binary, tmp, layout, args[args.index("-o") + 1], kind, groups)
        table = os.path.join(source, "data", "rtables", "R3.csv")
        p = run([binary, "fit", table, "--quiet", "-o", out("fit"), "--rtables-out", out("fit_rtables"),
                 "--scene-alpha", "1", "5"])
        check(p.returncode == 0, "fit: exit 0 (" + p.stderr.strip()[:300] + ")")
        check_file(binary, tmp, layout, out("fit"), "fit", ["fit"])
        check_file(binary, tmp, layout, out("fit_rtables"), "fit rtables", ["rtable"])
    return harness.summary()


if __name__ == "__main__":
    sys.exit(main())
