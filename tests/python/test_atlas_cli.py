#!/usr/bin/python3
"""roadbrdf atlas and classify (docs/atlas.md), read back with h5py and with xarray.

Usage (ctest): test_atlas_cli.py ROADBRDF_BINARY SOURCE_DIR
(a) bad specs: exit status 2, one message naming the field, no file and no checkpoint;
(b) an atlas over four axes conforms to the layout (the independent checker) and `info` summarises it;
(c) every dimension of every dataset of /atlas carries its dimension scale, labelled; the axes hold the spec's
    values, the CIE grid's scales its 29 x 20 values; xarray (h5netcdf) reads every dataset as a labelled array;
(d) 1 and 2 threads give the same bytes in every dataset;
(e) entries equal, bit for bit, the r-table `roadbrdf rtable` computes for a scene file with the same parameters;
(f) classify --csv gives the classes computed here from S1 = r(0, 2)/r(0, 0) of the stored r-tables with the
    thresholds of docs/conventions.md; classify prints one table per system;
(g) a run stopped by SIGINT (exit 130, no file, a checkpoint) is refused without --resume and completed with it,
    with datasets equal to those of an uninterrupted run; the same after SIGKILL.
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np
import xarray

sys.path.insert(0, os.path.dirname(__file__))
import harness  # noqa: E402
from check_layout import check_layout  # noqa: E402
from harness import check  # noqa: E402

binary, source = harness.arguments()
tmp = tempfile.mkdtemp(prefix="roadbrdf-atlas-")

TAN = [0, 0.25, 0.5, 0.75, 1, 1.25, 1.5, 1.75, 2, 2.5, 3, 3.5, 4, 4.5, 5, 5.5, 6, 6.5, 7, 7.5, 8, 8.5, 9, 9.5, 10,
       10.5, 11, 11.5, 12]
BETA = [0, 2, 5, 10, 15, 20, 25, 30, 35, 40, 45, 60, 75, 90, 105, 120, 135, 150, 165, 180]


def write_json(name, value):
    path = os.path.join(tmp, name)
    with open(path, "w") as stream:
        json.dump(value, stream)
    return path


def datasets(path):
    """{name: raw bytes} of every dataset under /atlas."""
    out = {}
    with h5py.File(path, "r") as f:
        for name, d in f["atlas"].items():
            out[name] = (d.dtype.str, d.shape, d[()].tobytes())
    return out


BASE = {"name": "base", "surface": {"n": 1.5, "s": 0.55, "alpha_v": 0.25}}

# (a) bad input
bad_cases = [
    ({"scene": BASE, "axes": {"n": [0.5, 1.5]}}, "axes.n[0]"),
    ({"scene": BASE, "axes": {"s": {"start": 0.5, "stop": 0.2, "count": 4}}}, "axes.s.stop"),
    ({"scene": BASE, "axes": {"colour": [1, 2]}}, "axes"),
    ({"scene": BASE, "axes": {"n": [1.5]}, "store": ["r"]}, "store"),
    ({"scene": {"surface": {"n": 1.5}}, "axes": {"n": [1.5]}}, "surface.s"),
    ({"scene": BASE, "axes": {"alpha_v": [0.1, float("nan")]}}, "malformed"),
]
for i, (spec, field) in enumerate(bad_cases):
    spec_path = os.path.join(tmp, "bad%d.json" % i)
    with open(spec_path, "w") as stream:
        stream.write(json.dumps(spec))  # NaN is written as NaN: not JSON
    out = os.path.join(tmp, "bad%d.h5" % i)
    p = harness.run([binary, "atlas", spec_path, "-o", out])
    check(p.returncode == 2, "bad spec %d: exit 2 (got %d: %s)" % (i, p.returncode, p.stderr.strip()))
    check(field in p.stderr and len(p.stderr.strip().splitlines()) == 1,
          "bad spec %d: one message naming %s: %r" % (i, field, p.stderr))
    check(not os.path.exists(out) and not os.path.exists(out + ".partial"), "bad spec %d: no file" % i)
p = harness.run([binary, "atlas", os.path.join(tmp, "missing.json"), "-o", os.path.join(tmp, "m.h5")])
check(p.returncode == 2 and "missing.json" in p.stderr, "missing spec: exit 2 naming it")

# (b) an atlas over four axes
spec = {"name": "four axes",
        "scene": BASE,
        "axes": {"s": [0.3, 0.6, 1.0, 1.4], "n": [1.4, 1.6], "alpha_sc_fraction": {"start": 0.5, "stop": 1.0, "count": 2},
                 "observation_angle_deg": [1.0, 2.29]},
        "store": ["rtable", "Q0", "Qd", "S1", "S2", "classes", "rho_surf"]}
spec_path = write_json("four.json", spec)
a1, a2 = os.path.join(tmp, "a1.h5"), os.path.join(tmp, "a2.h5")
p1 = harness.run([binary, "atlas", spec_path, "-o", a1, "--threads", "1", "--quiet"])
check(p1.returncode == 0, "atlas runs: %s" % p1.stderr)
check("32 entries" in p1.stdout, "summary line names the entries: %r" % p1.stdout)
violations = check_layout(a1, harness.load_layout(source))
check(violations == [], "layout: %s" % violations)
p = harness.run([binary, "info", a1])
check(p.returncode == 0 and "atlas 'four axes': 32 entries over 4 axes" in p.stdout, "info: %s%s" % (p.stdout, p.stderr))

# (c) the dimension scales
with h5py.File(a1, "r") as f:
    g = f["atlas"]
    axes = json.loads(g.attrs["axes"])
    check(axes == ["s", "n", "alpha_sc_fraction", "observation_angle_deg"], "axes in the spec's order: %s" % axes)
    check(np.array_equal(g["s"][()], spec["axes"]["s"]), "axis s holds the spec's values")
    check(np.array_equal(g["alpha_sc_fraction"][()], [0.5, 1.0]), "a start/stop/count axis has its ends exactly")
    check(np.array_equal(g["tan_gamma"][()], TAN) and np.array_equal(g["beta_deg"][()], BETA), "CIE grid scales")
    check(np.array_equal(g["theta_deg"][()], np.arange(0, 91, 5)), "rho_surf angles")
    expected_labels = {
        "rtable": axes + ["tan_gamma", "beta_deg"], "rho_surf": axes + ["theta_deg"]}
    for name, d in g.items():
        if h5py.h5ds.is_scale(d.id):
            continue
        labels = expected_labels.get(name, axes)
        check(d.ndim == len(labels), "%s has rank %d" % (name, d.ndim))
        for dim in range(d.ndim):
            scales = list(d.dims[dim].values())
            check(len(scales) == 1 and list(d.dims[dim].keys()) == [labels[dim]],
                  "%s dimension %d has one scale, named %s: %s" % (name, dim, labels[dim], list(d.dims[dim].keys())))
            if scales:
                check(scales[0].name == "/atlas/" + labels[dim], "%s dimension %d scale %s, expected %s"
                      % (name, dim, scales[0].name, labels[dim]))
                check(scales[0].shape == (d.shape[dim],), "%s dimension %d scale length" % (name, dim))
    check(g["rtable"].shape == (4, 2, 2, 2, 29, 20), "rtable shape %s" % (g["rtable"].shape,))
    check(g["class_R"].dtype == np.uint8 and json.loads(g["class_R"].attrs["legend"]) == ["R1", "R2", "R3", "R4"],
          "class_R uint8 with its legend")
    r = g["rtable"][()]
    s1_file = g["S1"][()]
    q0_file = g["Q0"][()]

# (c'') xarray (through h5netcdf, which maps HDF5 dimension scales to named dimensions) reads /atlas as labelled
# arrays: every dataset with its axes by name, the coordinates the axis values, a selection by value the raw entry.
with xarray.open_dataset(a1, engine="h5netcdf", group="atlas") as ds, h5py.File(a1, "r") as f:
    g = f["atlas"]
    for name in ["rtable", "Q0", "Qd", "S1", "S2", "class_R", "class_C", "rho_surf"]:
        labels = expected_labels.get(name, axes)
        check(name in ds and list(ds[name].dims) == labels, "xarray: %s dims %s" % (name, ds[name].dims if name in ds else None))
        if name in ds:
            check(np.array_equal(ds[name].values, g[name][()]), "xarray: %s values equal the raw dataset" % name)
    for axis in axes + ["tan_gamma", "beta_deg", "theta_deg"]:
        check(np.array_equal(ds[axis].values, g[axis][()]), "xarray: coordinate %s holds the axis" % axis)
    picked = ds["S1"].sel(s=1.0, n=1.6, alpha_sc_fraction=0.5, observation_angle_deg=2.29).item()
    check(picked == g["S1"][2, 1, 0, 1], "xarray: S1 selected by axis values is the raw entry")
    r_cell = ds["rtable"].sel(s=0.3, n=1.4, alpha_sc_fraction=1.0, observation_angle_deg=1.0, tan_gamma=2.0,
                              beta_deg=0.0).item()
    check(r_cell == g["rtable"][0, 0, 1, 0, 8, 0], "xarray: an r-table cell selected by tan gamma and beta")

# (c') the layout's 'axes' rule: each defect is found by both checkers (check_layout.py and info's C++ one)
def detach(f):
    d = f["atlas/S1"]
    d.dims[1].detach_scale(f["atlas/n"])


def unsort(f):
    d = f["atlas/s"]
    d[0] = 2.0


def rename(f):
    f["atlas"].attrs["axes"] = json.dumps(["s", "n", "alpha_sc_fraction", "nothing"])


for name, mutate, expected in [("detached", detach, "/atlas/S1"), ("unsorted", unsort, "strictly increasing"),
                               ("renamed", rename, "nothing")]:
    copy = os.path.join(tmp, name + ".h5")
    shutil.copy(a1, copy)
    with h5py.File(copy, "a") as f:
        mutate(f)
    found = check_layout(copy, harness.load_layout(source))
    check(any(expected in v for v in found), "%s: check_layout.py reports %s: %s" % (name, expected, found[:3]))
    p = harness.run([binary, "info", copy])
    check(p.returncode == 2 and expected in p.stderr, "%s: info reports %s: %s" % (name, expected, p.stderr[:300]))

# (d) threads
p2 = harness.run([binary, "atlas", spec_path, "-o", a2, "--threads", "2", "--quiet"])
check(p2.returncode == 0, "atlas on 2 threads: %s" % p2.stderr)
check(datasets(a1) == datasets(a2), "1 and 2 threads: the same bytes in every /atlas dataset")
if shutil.which("h5diff"):
    p = harness.run(["h5diff", "-q", a1, a2, "/atlas", "/atlas"])
    check(p.returncode == 0, "h5diff /atlas: %s" % p.stdout)

# (e) entries against `roadbrdf rtable`
for (i, j, k, l) in [(0, 0, 0, 0), (2, 1, 1, 0), (3, 0, 0, 1)]:
    s, n = spec["axes"]["s"][i], spec["axes"]["n"][j]
    f = [0.5, 1.0][k]
    alpha = spec["axes"]["observation_angle_deg"][l]
    scene = {"name": "entry", "surface": {"n": n, "s": s, "alpha_v": 0.25, "alpha_sc": f * (0.25 * s * s)},
             "outputs": {"rtable": {"observation_angles_deg": [alpha]}}}
    out = os.path.join(tmp, "entry.h5")
    if os.path.exists(out):
        os.remove(out)
    p = harness.run([binary, "rtable", write_json("entry.json", scene), "-o", out, "--quiet"])
    check(p.returncode == 0, "rtable of an entry: %s" % p.stderr)
    with h5py.File(out, "r") as e:
        check(e["rtable/r"][0].tobytes() == r[i, j, k, l].tobytes(),
              "entry (%d, %d, %d, %d): r-table equal bit for bit to roadbrdf rtable's" % (i, j, k, l))
        check(e["rtable/Q0"][0] == q0_file[i, j, k, l] and e["rtable/S1"][0] == s1_file[i, j, k, l],
              "entry (%d, %d, %d, %d): Q0 and S1 equal" % (i, j, k, l))

# (f) classify
p = harness.run([binary, "classify", a1, "--csv"])
check(p.returncode == 0, "classify --csv: %s" % p.stderr)
lines = p.stdout.strip().splitlines()
check(lines[0].startswith("s,n,alpha_sc_fraction,observation_angle_deg,Q0,Qd,S1,S2,class_R"), "csv header: %s" % lines[0])
check(len(lines) == 33, "one line per entry")
flat_r = r.reshape(-1, 29, 20)


def by_s1(s1, limits, letter):
    return letter + str(1 + sum(s1 >= x for x in limits))


mismatches = 0
for entry, line in enumerate(lines[1:]):
    cells = line.split(",")
    s1 = flat_r[entry, 8, 0] / flat_r[entry, 0, 0]  # tan gamma = 2 is row 8
    expected = [by_s1(s1, [0.42, 0.85, 1.35], "R"), by_s1(s1, [0.28, 0.60, 1.30], "N"), by_s1(s1, [0.40], "C")]
    mismatches += cells[-3:] != expected
check(mismatches == 0, "classify's classes = those by S1 from the stored r-tables (%d mismatches)" % mismatches)
p = harness.run([binary, "classify", a1])
check(p.returncode == 0 and "R class over s (rows)" in p.stdout and "C1" in p.stdout, "classify summary: %s" % p.stdout[:400])

# (g) interrupt and resume
big = {"name": "big", "scene": BASE,
       "axes": {"s": {"start": 0.2, "stop": 1.6, "count": 25}, "n": {"start": 1.3, "stop": 1.9, "count": 20}},
       "store": ["rtable", "Q0", "S1"]}
big_path = write_json("big.json", big)
ref, out = os.path.join(tmp, "ref.h5"), os.path.join(tmp, "big.h5")
t0 = time.time()
p = harness.run([binary, "atlas", big_path, "-o", ref, "--quiet"])
ref_seconds = time.time() - t0  # the signals below come at fractions of it (slower under the sanitizers)
check(p.returncode == 0, "uninterrupted big atlas: %s" % p.stderr)
proc = subprocess.Popen([binary, "atlas", big_path, "-o", out, "--threads", "1", "--quiet"],
                        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
deadline = time.time() + 30
while not os.path.exists(out + ".partial") and time.time() < deadline:
    time.sleep(0.05)
time.sleep(max(0.5, 0.4 * ref_seconds))
proc.send_signal(signal.SIGINT)
_, err = proc.communicate(timeout=60)
check(proc.returncode == 130, "SIGINT: exit 130 (got %s: %s)" % (proc.returncode, err))
check("--resume" in err, "says how to resume: %r" % err)
check(not os.path.exists(out) and os.path.exists(out + ".partial"), "no file, a checkpoint")
p = harness.run([binary, "atlas", big_path, "-o", out, "--quiet"])
check(p.returncode == 2 and "--resume" in p.stderr, "without --resume: refused: %s" % p.stderr)
p = harness.run([binary, "atlas", big_path, "-o", out, "--quiet", "--resume", "--threads", "2"])
check(p.returncode == 0 and "resumed" in p.stderr, "--resume completes: %s" % p.stderr)
resumed = int(p.stdout.split("computed, ")[1].split(" resumed")[0]) if "computed, " in p.stdout else 0
check(0 < resumed < 500, "some entries came from the checkpoint (%d)" % resumed)
check(not os.path.exists(out + ".partial"), "the checkpoint is gone")
check(datasets(out) == datasets(ref), "resumed atlas: the same bytes in every dataset as an uninterrupted run")

# ... and after SIGKILL: what was flushed is reused, the result is the same
killed = os.path.join(tmp, "killed.h5")
proc = subprocess.Popen([binary, "atlas", big_path, "-o", killed, "--threads", "1", "--quiet"],
                        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
deadline = time.time() + 30
while not os.path.exists(killed + ".partial") and time.time() < deadline:
    time.sleep(0.05)
time.sleep(max(2.5, 0.8 * ref_seconds))  # past the first flush (every 2 s), before the end (1 thread)
proc.kill()
proc.communicate(timeout=60)
check(not os.path.exists(killed) and os.path.exists(killed + ".partial"), "SIGKILL: no file, a checkpoint")
p = harness.run([binary, "atlas", big_path, "-o", killed, "--quiet", "--resume"])
check(p.returncode == 0, "--resume after SIGKILL completes: %s" % p.stderr)
check(datasets(killed) == datasets(ref), "resumed after SIGKILL: the same bytes as an uninterrupted run")

shutil.rmtree(tmp)
sys.exit(harness.summary())
