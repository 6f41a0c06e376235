#!/usr/bin/env python3
"""Kills a 4D grid run with SIGKILL at a random moment, resumes it, and checks the result, many times over.

    /usr/bin/python3 tests/python/stress_resume.py build/roadbrdf 300

Not part of ctest (minutes long, and random by design): it measures how often a resume after SIGKILL fails
(exit status != 0) or gives a file that differs from the uninterrupted run (docs/checkpoints.md). The kill lands
uniformly between 30 % and 95 % of the uninterrupted run's wall time. Prints one line per failure and a summary.
"""
import hashlib
import json
import os
import random
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

exe, count = sys.argv[1], int(sys.argv[2])
seed = int(sys.argv[3]) if len(sys.argv) > 3 else 1
random.seed(seed)
DATASETS = ["brdf4d/q", "brdf4d/terms/rough", "brdf4d/terms/volume", "brdf4d/specular_albedo", "brdf4d/rho_surf",
            "rtable/r"]


def digest(path):
    h = hashlib.sha256()
    with h5py.File(path, "r") as f:
        for name in DATASETS:
            h.update(np.ascontiguousarray(f[name][...]).tobytes())
    return h.hexdigest()


with tempfile.TemporaryDirectory() as tmp:
    scene = {"surface": {"n": 1.5, "s": 1.0, "slopes": {"type": "anisotropic_gaussian", "s_x": 0.7, "s_y": 2.0,
                                                         "orientation_deg": 25}},
             "outputs": {"brdf": {"theta_step_deg": 4.5, "phi_step_deg": 4.0}}}
    scene_path = os.path.join(tmp, "grid.json")
    json.dump(scene, open(scene_path, "w"))
    out = os.path.join(tmp, "out.h5")
    args = [exe, "grid", scene_path, "--quiet", "--threads", "2", "-o", out]
    t0 = time.time()
    subprocess.run(args, check=True, stderr=subprocess.DEVNULL)
    full = time.time() - t0
    reference = digest(out)
    failed = wrong = started_over = 0
    for i in range(count):
        for f in (out, out + ".partial"):
            if os.path.exists(f):
                os.remove(f)
        p = subprocess.Popen(args, stderr=subprocess.DEVNULL)
        time.sleep(random.uniform(0.3, 0.95) * full)
        p.kill()
        p.wait()
        r = subprocess.run(args + ["--resume"], stderr=subprocess.PIPE, text=True)
        started_over += "starting over" in r.stderr
        if r.returncode != 0:
            failed += 1
            print("FAILED %d: %s" % (i, r.stderr.strip()[:400]))
        elif digest(out) != reference:
            wrong += 1
            print("DIFFERENT %d" % i)
    print("uninterrupted run %.2f s; %d kills: %d resumes failed, %d gave a different file, %d started over "
          "(killed before the set-up was on disk, or an unusable checkpoint)" % (full, count, failed, wrong,
                                                                                 started_over))
    sys.exit(1 if failed or wrong else 0)
