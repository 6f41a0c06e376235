#!/usr/bin/python3
"""Distributed runs (the MPI build, docs/scaling.md) against the serial build, bit for bit.

Usage: test_mpi_runs.py SERIAL_ROADBRDF MPI_ROADBRDF SOURCE_DIR   (tests/mpi/run.sh; CI runs it after `make mpi`)
(a) a second-order r-table, 3D grids with and without second order, a 4D grid of anisotropic slopes and a 4D grid
    with second order, each with mpirun -np 1, 2 and 3 (the last also 2 ranks x 2 threads): every dataset and every attribute but
    the timing ones equal to the serial run's (h5py, raw bytes), and h5diff finds no difference in the grids;
(b) faults: SIGTERM to mpirun while the 4D grid's planes are computed leaves a checkpoint, `--resume` with another
    number of ranks completes it; SIGKILL to one rank (not rank 0) the same; the resumed files equal the serial one;
    and an atlas (roadbrdf atlas) likewise;
(c) bad input with 2 ranks: one message (from rank 0), exit status 2, no file; a checkpoint refused by rank 0
    likewise.
The serial run is the independent reference: it shares no code path of the distribution (parallel/ranks.h).
"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import harness  # noqa: E402
from harness import check  # noqa: E402
from h5_contents import TIMING_ATTRIBUTES, same_results  # noqa: E402

serial, distributed, source = sys.argv[1], sys.argv[2], sys.argv[3]
MPIRUN = ["mpirun", "--oversubscribe"]
if os.geteuid() == 0 and not os.environ.get("OMPI_ALLOW_RUN_AS_ROOT"):
    print("running as root: OpenMPI needs OMPI_ALLOW_RUN_AS_ROOT=1 and OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 (CI sets them)")
    sys.exit(1)


def mpirun(n, args, **kwargs):
    return harness.run(MPIRUN + ["-np", str(n), distributed] + args, **kwargs)


def h5diff_same(a, b, group):
    """h5diff of every dataset under `group` (with its attributes) but those that carry a timing attribute
    (TIMING_ATTRIBUTES: same_results compares their data and other attributes)."""
    r = harness.run([sys.executable, "-c", "import h5py,sys\nwith h5py.File(sys.argv[1],'r') as f:\n"
                     " f[sys.argv[2]].visititems(lambda n,o: print(sys.argv[2]+'/'+n) if isinstance(o,h5py.Dataset) "
                     "else None)", a, group])
    timed = {path for path, _ in TIMING_ATTRIBUTES}
    datasets = [d for d in r.stdout.split() if d not in timed]
    return bool(datasets) and all(harness.run(["h5diff", a, b, d, d]).returncode == 0 for d in datasets)


def write_scene(tmp, name, scene):
    path = os.path.join(tmp, name + ".json")
    with open(path, "w") as f:
        json.dump(scene, f)
    return path


CASES = [
    # (name, command, scene, the group h5diff compares)
    ("second-order r-table", "rtable",
     {"surface": {"n": 1.5, "s": 0.5, "alpha_v": 0.3},
      "accuracy": {"second_order": {"relative": 0.01, "absolute": 1e-6}}, "seed": 3}, "/rtable"),
    ("3D grid, first order", "grid",
     {"surface": {"n": 1.5, "s": 0.5, "alpha_v": 0.2}, "outputs": {"brdf": {"theta_step_deg": 2.0, "phi_step_deg": 2.0}}},
     "/brdf"),
    ("3D grid with second order", "grid",
     {"surface": {"n": 1.5, "s": 0.5, "alpha_v": 0.2},
      "accuracy": {"second_order": {"enabled": True, "relative": 0.05, "absolute": 1e-4}},
      "outputs": {"brdf": {"theta_step_deg": 10.0, "phi_step_deg": 15.0}}, "seed": 5}, "/brdf"),
    ("4D grid, anisotropic slopes", "grid",
     {"surface": {"n": 1.5, "s": 1.0, "slopes": {"type": "anisotropic_gaussian", "s_x": 0.7, "s_y": 2.0,
                                                   "orientation_deg": 25}},
      "outputs": {"brdf": {"theta_step_deg": 3.0, "phi_step_deg": 3.0}}}, "/brdf4d"),
    ("4D grid with second order", "grid",
     {"surface": {"n": 1.5, "s": 0.4, "alpha_v": 0.2,
                  "slopes": {"type": "anisotropic_gaussian", "s_x": 0.3, "s_y": 0.5, "orientation_deg": 0}},
      "accuracy": {"second_order": {"enabled": True, "relative": 0.05, "absolute": 1e-4}},
      "outputs": {"brdf": {"theta_step_deg": 6.0, "phi_step_deg": 10.0}}, "seed": 9}, "/brdf4d"),
]


ATLAS = ("atlas of 2 x 3 x 4 surfaces", "atlas",
         {"scene": {"surface": {"n": 1.5, "s": 0.5, "alpha_v": 0.2}},
          "axes": {"n": [1.4, 1.6], "s": {"start": 0.2, "stop": 1.2, "count": 3}, "alpha_v": [0.05, 0.1, 0.2, 0.3]},
          "store": ["rtable", "Q0", "Qd", "S1", "S2", "classes", "rho_surf"]}, "/atlas")


def case_runs(tmp):
    for name, command, scene, group in CASES + [ATLAS]:
        sp = write_scene(tmp, name.replace(" ", "_").replace(",", ""), scene)
        refs = {}
        for threads in ((1, 2) if name == "4D grid with second order" else (1,)):  # threads: in /provenance/scene_json
            refs[threads] = os.path.join(tmp, "ref-%d.h5" % threads)
            t0 = time.time()
            r = harness.run([serial, command, sp, "--quiet", "--threads", str(threads), "-o", refs[threads]],
                            timeout=600)
            check(r.returncode == 0, "%s: the serial run works (%s)" % (name, r.stderr.strip()[-300:]))
            print("%s: serial, %d thread(s) %.1f s" % (name, threads, time.time() - t0))
        configurations = ((1, 1), (2, 1), (3, 1), (2, 2)) if name == "4D grid with second order" else ((1, 1), (2, 1), (3, 1))
        for n, threads in configurations:
            ref = refs[threads]
            out = os.path.join(tmp, "out-%d-%d.h5" % (n, threads))
            t0 = time.time()
            r = mpirun(n, [command, sp, "--quiet", "--threads", str(threads), "-o", out], timeout=600)
            what = "%s, %d rank%s x %d thread%s" % (name, n, "s" if n > 1 else "", threads, "s" if threads > 1 else "")
            print("  %s: %.1f s" % (what, time.time() - t0))
            check(r.returncode == 0, what + ": runs (%s)" % r.stderr.strip()[-300:])
            if r.returncode != 0:
                continue
            check(not os.path.exists(out + ".partial"), what + ": no checkpoint left")
            same_results(out, ref, what)
            check(h5diff_same(out, ref, group), what + ": h5diff finds %s identical" % group)
            if group != "/atlas":
                check(h5diff_same(out, ref, "/rtable"), what + ": h5diff finds /rtable identical")
            os.remove(out)


def recorded_planes(partial):
    r = harness.run([sys.executable, "-c",
                     "import h5py,sys\nwith h5py.File(sys.argv[1],'r') as f: d=f['checkpoint/brdf4d/planes_done'][()];"
                     "print(int(d.sum()), d.size)", partial], env=dict(os.environ, HDF5_USE_FILE_LOCKING="FALSE"))
    if r.returncode != 0:
        return 0, 0
    done, total = r.stdout.split()
    return int(done), int(total)


def rank_pids(mpirun_pid):
    """The processes mpirun started (its children running roadbrdf)."""
    r = harness.run(["ps", "-o", "pid=,args=", "--ppid", str(mpirun_pid)])
    return [int(line.split()[0]) for line in r.stdout.splitlines() if distributed in line]


# Waits (in a process of its own, so that reading a file another process writes cannot harm the test) until the
# checkpoint records a plane, looking every 20 ms: h5py is imported once, so the signal follows within a plane.
WATCHER = """import os, sys, time
os.environ["HDF5_USE_FILE_LOCKING"] = "FALSE"
import h5py
while True:
    try:
        with h5py.File(sys.argv[1], "r") as f:
            if f["checkpoint/brdf4d/planes_done"][()].sum() > 0:
                sys.exit(0)
    except Exception:
        pass
    time.sleep(0.02)
"""


def interrupt_distributed(args, out, n, kill_one_rank):
    """Starts `mpirun -np n roadbrdf args` and, once the checkpoint records a plane, sends SIGTERM to mpirun or
    SIGKILL to its last rank. Returns (status, stderr, (planes recorded, planes))."""
    partial = out + ".partial"
    for attempt in range(5):
        for p in (out, partial):
            if os.path.exists(p):
                os.remove(p)
        proc = subprocess.Popen(MPIRUN + ["-np", str(n), distributed] + args, stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE, text=True)
        watcher = subprocess.Popen([sys.executable, "-c", WATCHER, partial])
        while proc.poll() is None and watcher.poll() is None:
            time.sleep(0.01)
        if watcher.poll() is None:
            watcher.kill()
        watcher.wait()
        if proc.poll() is not None:
            proc.communicate()
            print("  the run completed before the signal (attempt %d)" % attempt)
            continue
        if kill_one_rank:
            pids = rank_pids(proc.pid)
            os.kill(max(pids), signal.SIGKILL)
        else:
            proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=300)
        if os.path.exists(out) and not os.path.exists(partial):
            os.remove(out)
            print("  the run completed before the signal took effect (attempt %d)" % attempt)
            continue
        return proc.returncode, err, recorded_planes(partial) if os.path.exists(partial) else (0, 0)
    return None, "always completed first", (0, 0)


def faults(tmp):
    name, command, scene, group = CASES[3]
    scene = json.loads(json.dumps(scene))
    # 45 planes at zlib level 9, about 0.2 s a plane on 2 ranks here: mpirun passes a SIGTERM on to its ranks only
    # about a second later (sent to the ranks themselves, it stops them within a plane), so the run must last well
    # beyond that for the signal to come while planes are still to be computed
    scene["outputs"]["brdf"] = {"theta_step_deg": 2.0, "phi_step_deg": 2.0}
    sp = write_scene(tmp, "faults", scene)
    ref = os.path.join(tmp, "faults-ref.h5")
    r = harness.run([serial, "grid", sp, "--quiet", "--threads", "1", "--deflate", "9", "-o", ref], timeout=900)
    check(r.returncode == 0, "faults: the serial reference runs (%s)" % r.stderr.strip()[-300:])
    out = os.path.join(tmp, "faults.h5")
    args = ["grid", sp, "--quiet", "--threads", "1", "--deflate", "9", "-o", out]
    for kill_one, first, then in ((False, 2, 3), (True, 3, 1)):
        what = "SIGKILL to one of %d ranks" % first if kill_one else "SIGTERM to mpirun -np %d" % first
        status, err, (done, total) = interrupt_distributed(args, out, first, kill_one)
        print("  %s: status %s, %d of %d planes recorded" % (what, status, done, total))
        check(status is not None and status != 0, what + ": the job ends with a failure status (%s)" % status)
        check(not os.path.exists(out) and os.path.exists(out + ".partial"),
              what + ": no file, a checkpoint (file %s, checkpoint %s; %r)" % (os.path.exists(out),
                                                                           os.path.exists(out + ".partial"),
                                                                           err.strip()[-400:]))
        check(0 < done < total, what + ": some but not all planes recorded (%d of %d)" % (done, total))
        r = mpirun(then, args, timeout=900)
        check(r.returncode == 2 and "--resume" in r.stderr, what + ": without --resume the run is refused (exit 2)")
        check(r.stderr.count("--resume") == r.stderr.count("roadbrdf:") and r.stderr.count("roadbrdf:") == 1,
              what + ": the refusal is reported once (%r)" % r.stderr.strip()[-400:])
        r = mpirun(then, args + ["--resume"], timeout=900)
        check(r.returncode == 0, what + ": --resume with %d rank(s) completes (%s)" % (then, r.stderr.strip()[-300:]))
        if r.returncode == 0:
            same_results(out, ref, what + ", resumed with %d rank(s)" % then)
            check(h5diff_same(out, ref, "/brdf4d"), what + ": h5diff finds /brdf4d identical after the resume")
            os.remove(out)


def bad_input(tmp):
    bad = write_scene(tmp, "bad", {"surface": {"n": 0.5, "s": 0.3}})
    out = os.path.join(tmp, "bad.h5")
    r = mpirun(2, ["grid", bad, "--4d", "-o", out], timeout=120)
    check(r.returncode == 2, "bad input with 2 ranks: exit status 2 (got %d)" % r.returncode)
    check(r.stderr.count("surface.n") == 1, "bad input: one message naming surface.n (%r)" % r.stderr.strip()[-400:])
    check(not os.path.exists(out) and not os.path.exists(out + ".partial"), "bad input: no file")
    r = mpirun(3, ["rtable", os.path.join(tmp, "missing.json"), "-o", out], timeout=120)
    check(r.returncode == 2 and r.stderr.count("missing.json") == 1,
          "a missing scene with 3 ranks: exit 2, one message (%d: %r)" % (r.returncode, r.stderr.strip()[-300:]))


with tempfile.TemporaryDirectory() as tmp:
    bad_input(tmp)
    case_runs(tmp)
    faults(tmp)
sys.exit(harness.summary())
