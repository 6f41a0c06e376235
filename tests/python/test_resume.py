#!/usr/bin/python3
"""Interrupted runs resume from their checkpoint with a result identical to an uninterrupted run (docs/checkpoints.md).

Usage (ctest): test_resume.py ROADBRDF_BINARY SOURCE_DIR
(a) a second-order r-table is stopped by SIGINT: exit status 130, no OUT, an OUT.partial; without --resume the
    next run is refused (exit 2, naming --resume and --restart); --resume completes it and every dataset (and every
    attribute but the timing ones) equals that of an uninterrupted run, bit for bit;
(b) the same after SIGKILL (whatever was flushed is reused; an unreadable checkpoint would be started over);
(c) the same for a 4D grid of an anisotropic scene stopped by SIGTERM (exit status 143);
(d) --resume with a changed scene is refused (exit 2) and leaves the checkpoint as it was; --restart then runs it.
The reference is an independent run of the same command; equality is checked on the raw bytes of every dataset.
"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import harness  # noqa: E402
from harness import check  # noqa: E402

binary, source = harness.arguments()

from h5_contents import same_results  # noqa: E402


def run(args, timeout=120):
    return harness.run([binary] + args, timeout=timeout)


def recorded_units(partial):
    """(units recorded, units in all) of a checkpoint: second-order cells or 4D planes; (0, 0) if h5py cannot read
    it (possible after SIGKILL, docs/checkpoints.md: the resume then starts over)."""
    try:
        return read_recorded_units(partial)
    except (OSError, KeyError) as e:
        print("  checkpoint unreadable:", str(e)[:100])
        return 0, 0


def read_recorded_units(partial):
    with h5py.File(partial, "r") as f:
        st = f["checkpoint"]
        if "brdf4d" in st:
            flags = st["brdf4d/planes_done"][()]
            return int(np.sum(flags)), flags.size
        flags = [g["done"][()] for g in st["second_order"].values()]
        return int(sum(np.sum(d) for d in flags)), int(sum(d.size for d in flags))


PLANES_AT = ("import h5py, sys\n"
             "with h5py.File(sys.argv[1], 'r') as f:\n"
             "    d = f['checkpoint/brdf4d/planes_done']\n"
             "    print(d.id.get_offset(), d.size)\n")


def planes_record(partial, proc):
    """(file offset, length) of /checkpoint/brdf4d/planes_done, a contiguous uint8 dataset that the 4D job writes
    whole at set-up and then changes in place; None if the run ended first. Read by a separate Python (with HDF5's
    file locking off) while roadbrdf computes its r-tables, retried until the set-up is on disk."""
    env = dict(os.environ, HDF5_USE_FILE_LOCKING="FALSE")
    while proc.poll() is None:
        r = subprocess.run([sys.executable, "-c", PLANES_AT, partial], capture_output=True, text=True, env=env)
        if r.returncode == 0 and r.stdout.split()[0] != "None":
            offset, size = r.stdout.split()
            return int(offset), int(size)
        time.sleep(0.02)
    return None


def interrupt_4d(args, out, sig):
    """Starts a 4D grid run and sends `sig` as soon as its checkpoint records a plane (the flags are polled in the
    file), so that the signal comes while the planes are computed whatever the speed of the machine (under the
    sanitizers the set-up takes 90 % of the run, and another test running beside it changes its speed).
    Returns (status, stderr)."""
    partial = out + ".partial"
    status, err = None, "the run always finished before the signal"
    for attempt in range(5):
        for p in (out, partial):
            if os.path.exists(p):
                os.remove(p)
        proc = subprocess.Popen([binary] + args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        while not os.path.exists(partial) and proc.poll() is None:
            time.sleep(0.005)
        where = planes_record(partial, proc)
        while where is not None and proc.poll() is None:
            try:
                with open(partial, "rb") as f:
                    f.seek(where[0])
                    flags = f.read(where[1])
            except FileNotFoundError:
                # Renamed to the target between the poll and the open: the run has just completed.
                time.sleep(0.01)
                continue
            if 0 < sum(flags) < where[1]:
                break
            time.sleep(0.002)
        if proc.poll() is not None:
            proc.communicate()
            print("  signal %d: the run completed first (attempt %d)" % (sig, attempt))
            continue
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=120)
        status = proc.returncode
        done, total = recorded_units(partial) if os.path.exists(partial) else (0, 0)
        print("  signal %d after the first plane: %d of %d units recorded" % (sig, done, total))
        return status, err
    return status, err


def interrupt(args, out, sig, delay):
    """Starts the run and sends `sig` `delay` s after its checkpoint appears. Retries until the signal came while
    the units were being computed (for SIGKILL, which loses the last batch, any checkpoint is accepted after three
    tries: what matters is the resume). The delay is searched by bisection between the longest one known to be too
    early (no unit recorded yet) and the shortest one known to be too late (the run completed first): under the
    sanitizers the set-up takes most of the run and the units only its last tenth. Returns (status, stderr)."""
    partial = out + ".partial"
    status, err = None, "the run always finished before the signal"
    early, late = 0.0, None
    for attempt in range(10):
        for p in (out, partial):
            if os.path.exists(p):
                os.remove(p)
        proc = subprocess.Popen([binary] + args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        t0 = time.time()
        while not os.path.exists(partial) and proc.poll() is None and time.time() - t0 < 30:
            time.sleep(0.005)
        time.sleep(delay)
        if proc.poll() is not None:
            proc.communicate()
            print("  signal %d after %.2f s: the run had completed" % (sig, delay))
            late = delay if late is None else min(late, delay)
        else:
            proc.send_signal(sig)
            _, err = proc.communicate(timeout=120)
            status = proc.returncode
            if not os.path.exists(partial):  # the signal came after the last unit: the run completed
                print("  signal %d after %.2f s: the run completed (status %s)" % (sig, delay, status))
                late = delay if late is None else min(late, delay)
            else:
                done, total = recorded_units(partial)
                print("  signal %d after %.2f s: %d of %d units recorded" % (sig, delay, done, total))
                if (0 < done < total) or sig == signal.SIGKILL and attempt >= 2:
                    return status, err
                if done == 0:
                    early = max(early, delay)
                else:
                    late = delay if late is None else min(late, delay)
        delay = 0.5 * (early + late) if late is not None else 1.6 * delay
    return status, err


with tempfile.TemporaryDirectory() as tmp:
    # ---- (a), (b): second-order r-table ------------------------------------------------------------------------
    scene = {"surface": {"n": 1.5, "s": 0.5, "alpha_v": 0.3},
             "accuracy": {"second_order": {"relative": 0.004, "absolute": 1e-7}}, "seed": 3}
    sp = os.path.join(tmp, "scene.json")
    json.dump(scene, open(sp, "w"))
    ref = os.path.join(tmp, "ref.h5")
    t0 = time.time()
    r = run(["rtable", sp, "--quiet", "--threads", "2", "-o", ref])
    ref_seconds = time.time() - t0
    check(r.returncode == 0, "uninterrupted second-order r-table runs (%s)" % r.stderr.strip())
    check(not os.path.exists(ref + ".partial"), "a completed run leaves no checkpoint")
    print("uninterrupted second-order r-table: %.1f s" % ref_seconds)

    out = os.path.join(tmp, "out.h5")
    args = ["rtable", sp, "--quiet", "--threads", "2", "-o", out]
    status, err = interrupt(args, out, signal.SIGINT, ref_seconds / 2)
    check(status == 130, "SIGINT: exit status 130 (got %s: %s)" % (status, err.strip()))
    check("interrupted; resume with:" in err and "--resume" in err, "SIGINT: the message tells how to resume")
    check(not os.path.exists(out), "SIGINT: the target does not exist")
    check(os.path.exists(out + ".partial"), "SIGINT: the checkpoint exists")
    done, total = recorded_units(out + ".partial")
    check(0 < done < total, "SIGINT: the checkpoint holds some but not all cells (%d of %d)" % (done, total))
    r = run(args)
    check(r.returncode == 2 and "--resume" in r.stderr and "--restart" in r.stderr,
          "an existing checkpoint without --resume is refused with exit 2 (%s)" % r.stderr.strip())
    check(os.path.exists(out + ".partial") and not os.path.exists(out), "the refused run changed nothing")
    r = run(args + ["--resume"])
    check(r.returncode == 0, "resume after SIGINT completes (%s)" % r.stderr.strip())
    check("resumed" in r.stderr, "resume says how many cells it reused")
    check(os.path.exists(out) and not os.path.exists(out + ".partial"), "resume renames the checkpoint to the target")
    same_results(out, ref, "second order after SIGINT")

    status, err = interrupt(args, out, signal.SIGKILL, ref_seconds / 2)
    check(status == -signal.SIGKILL, "SIGKILL: the run was killed (%s)" % status)
    check(not os.path.exists(out) and os.path.exists(out + ".partial"), "SIGKILL: no target, a checkpoint")
    r = run(args + ["--resume"])
    check(r.returncode == 0, "resume after SIGKILL completes (%s)" % r.stderr.strip())
    same_results(out, ref, "second order after SIGKILL")

    # An unreadable checkpoint (a kill in the middle of HDF5's metadata writes) is reported and started over.
    open(out + ".partial", "wb").write(b"\x89HDF\r\n\x1a\n" + b"\0" * 100)
    r = run(args + ["--resume"])
    check(r.returncode == 0 and "not usable" in r.stderr and "starting over" in r.stderr,
          "resume of an unreadable checkpoint starts over (%s)" % r.stderr.strip())
    same_results(out, ref, "second order after an unreadable checkpoint")

    # ---- (d): a changed scene is refused -----------------------------------------------------------------------
    status, err = interrupt(args, out, signal.SIGTERM, ref_seconds / 2)
    check(status == 143, "SIGTERM: exit status 143 (got %s)" % status)
    before = open(out + ".partial", "rb").read()
    changed = json.loads(json.dumps(scene))
    changed["surface"]["n"] = 1.6
    json.dump(changed, open(sp, "w"))
    r = run(args + ["--resume"])
    check(r.returncode == 2 and "--restart" in r.stderr,
          "resume with a changed scene: exit 2 naming --restart (%d: %s)" % (r.returncode, r.stderr.strip()))
    check(open(out + ".partial", "rb").read() == before and not os.path.exists(out),
          "the refused resume left the checkpoint untouched and wrote no target")
    r = run(args + ["--resume", "--restart"])
    check(r.returncode == 2, "--resume with --restart is bad input")
    json.dump(scene, open(sp, "w"))
    r = run(args + ["--restart"])
    check(r.returncode == 0 and not os.path.exists(out + ".partial"), "--restart discards the checkpoint and runs")
    same_results(out, ref, "second order after --restart")

    # ---- (c): 4D grid of an anisotropic scene ----------------------------------------------------------------
    slopes = {"type": "anisotropic_gaussian", "s_x": 0.7, "s_y": 2.0, "orientation_deg": 25}
    grid_scene = {"surface": {"n": 1.5, "s": 1.0, "slopes": slopes},
                  "outputs": {"brdf": {"theta_step_deg": 3.0, "phi_step_deg": 3.0}}}
    gp = os.path.join(tmp, "grid.json")
    json.dump(grid_scene, open(gp, "w"))
    gref = os.path.join(tmp, "gref.h5")
    t0 = time.time()
    r = run(["grid", gp, "--quiet", "--threads", "2", "-o", gref])
    grid_seconds = time.time() - t0
    check(r.returncode == 0, "uninterrupted 4D grid runs (%s)" % r.stderr.strip())
    print("uninterrupted 4D grid: %.1f s" % grid_seconds)
    gout = os.path.join(tmp, "gout.h5")
    gargs = ["grid", gp, "--quiet", "--threads", "2", "-o", gout]
    status, err = interrupt_4d(gargs, gout, signal.SIGTERM)
    check(status == 143, "4D SIGTERM: exit status 143 (got %s: %s)" % (status, err.strip()))
    check(not os.path.exists(gout) and os.path.exists(gout + ".partial"), "4D SIGTERM: no target, a checkpoint")
    done, total = recorded_units(gout + ".partial")
    check(0 < done < total, "4D SIGTERM: some but not all planes recorded (%d of %d)" % (done, total))
    r = run(gargs + ["--resume"])
    check(r.returncode == 0, "4D resume completes (%s)" % r.stderr.strip())
    same_results(gout, gref, "4D grid after SIGTERM")
    status, err = interrupt_4d(gargs, gout, signal.SIGKILL)
    check(status == -signal.SIGKILL, "4D SIGKILL: the run was killed (%s)" % status)
    r = run(gargs + ["--resume"])
    check(r.returncode == 0, "4D resume after SIGKILL completes (%s)" % r.stderr.strip())
    same_results(gout, gref, "4D grid after SIGKILL")
    r = run(["grid", gp, "--quiet", "--threads", "2", "-o", os.path.join(tmp, "fresh.h5"), "--resume"])
    check(r.returncode == 0, "--resume without a checkpoint simply runs")

sys.exit(harness.summary())
