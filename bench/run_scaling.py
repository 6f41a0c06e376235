#!/usr/bin/env python3
"""Scaling on this machine (docs/scaling.md): 1 rank x 1 thread, 1 rank x 2 threads and 2 ranks x 1 thread, run
in rotating order so that drifts of the machine fall on every configuration; medians over the runs. Writes
bench/scaling.md and bench/scaling.json (the figures the model of docs/scaling.md is fitted to).

usage: run_scaling.py SERIAL_BUILD MPI_BUILD [--quick]
Needs mpirun (OpenMPI); as root also OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1."""
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time

serial = os.path.join(sys.argv[1], "roadbrdf")
distributed = os.path.join(sys.argv[2], "roadbrdf")
quick = "--quick" in sys.argv
runs = 2 if quick else 3
CONFIGS = [("1 x 1", 1, 1), ("1 x 2", 1, 2), ("2 x 1", 2, 1)]  # (label, ranks, threads per rank)


def command(ranks, threads, args):
    if ranks == 1:
        return [serial] + args + ["--threads", str(threads)]
    return ["mpirun", "-np", str(ranks), "--bind-to", "core", distributed] + args + ["--threads", str(threads)]


def timed(cmd):
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise RuntimeError("%s failed: %s" % (" ".join(cmd), r.stderr[-500:]))
    return wall, r.stdout


def number(pattern, text, default=0.0):
    m = re.search(pattern, text)
    return float(m.group(1)) if m else default


def grid_figures(text):
    """The stages of a 4D run from its summary lines (cli/cmd_grid.cpp)."""
    return {
        "rtables_s": number(r"r-tables ([0-9.]+) s", text),
        "field_s": number(r"paths in ([0-9.]+) s\)", text),
        "kernel_s": number(r"compute ([0-9.]+) s", text),
        "sink_s": number(r"compress\+write ([0-9.]+) s", text),
        "grid_s": number(r"grid ([0-9.]+) s \(", text),
        "total_s": number(r"total ([0-9.]+) s", text),
        "encode_s": number(r"encode ([0-9.]+) s", text),
        "exchange_s": number(r"exchange ([0-9.]+) s", text),
        "store_s": number(r"storing ([0-9.]+) s on the writer", text),
        "received_mb": number(r"\(([0-9.]+) MB received", text),
        "stored_mb": number(r"([0-9.]+) MB stored of", text),
    }


def scale(name, args, out, figures=None):
    results = {label: [] for label, _, _ in CONFIGS}
    for k in range(runs):
        order = CONFIGS[k % 3:] + CONFIGS[:k % 3]
        for label, ranks, threads in order:
            if os.path.exists(out):
                os.remove(out)
            wall, text = timed(command(ranks, threads, args + ["-o", out]))
            entry = {"wall_s": wall}
            if figures:
                entry.update(figures(text))
            results[label].append(entry)
            print("  %s %s: %.2f s" % (name, label, wall), flush=True)
    if os.path.exists(out):
        os.remove(out)
    medians = {}
    for label, entries in results.items():
        medians[label] = {key: statistics.median(e[key] for e in entries) for key in entries[0]}
        medians[label]["wall_runs"] = sorted(e["wall_s"] for e in entries)
    return medians


def main():
    tmp = tempfile.mkdtemp()
    rows = {}
    scene = os.path.join(tmp, "grid2.json")
    json.dump({"surface": {"n": 1.5, "alpha_v": 0.1,
                           "slopes": {"type": "anisotropic_gaussian", "s_x": 0.7, "s_y": 1.5}},
               "accuracy": {"second_order": {"enabled": True, "relative": 0.01}},
               "outputs": {"brdf": {"theta_step_deg": 2, "phi_step_deg": 2}}}, open(scene, "w"))
    rows["4D grid 2 deg with second order to 1 %"] = {
        "command": "roadbrdf grid grid2.json -o g.h5 (anisotropic 0.7/1.5, alpha_v = 0.1)",
        "medians": scale("4D grid 2 deg + second order", ["grid", scene, "--quiet"], os.path.join(tmp, "g.h5"),
                         grid_figures)}
    atlas_spec = os.path.join(os.path.dirname(os.path.abspath(__file__)), "atlas-1000.json")
    if os.path.exists(atlas_spec) and "atlas" in subprocess.run([serial, "--help"], capture_output=True,
                                                                text=True).stdout:
        rows["atlas of 1,000 r-tables"] = {
            "command": "roadbrdf atlas bench/atlas-1000.json -o atlas.h5",
            "medians": scale("atlas 1000", ["atlas", atlas_spec, "--quiet"], os.path.join(tmp, "atlas.h5"))}
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    load = os.getloadavg()
    lines = ["# Scaling on this machine", "",
             "Written by `make bench` (bench/run_scaling.py): ranks x threads per rank, medians of %d runs each in "
             "rotating order, with the range. The model of docs/scaling.md is fitted to these figures." % runs, "",
             "- machine: %s, %d cores, %s" % (platform.processor() or platform.machine(), os.cpu_count(),
                                             platform.platform()),
             "- date: %s UTC, commit %s" % (time.strftime("%Y-%m-%d %H:%M", time.gmtime()), commit),
             "- load average when finished: %.2f %.2f %.2f" % load, ""]
    for name, row in rows.items():
        m = row["medians"]
        lines += ["## " + name, "", "`%s`" % row["command"], "",
                  "| ranks x threads | wall (median) | range | vs 1 x 1 | 2 x 1 against 1 x 2 |", "|---|---|---|---|---|"]
        for label, _, _ in CONFIGS:
            w = m[label]["wall_s"]
            lines.append("| %s | %.2f s | %.2f - %.2f s | %.2fx | %s |" % (
                label, w, m[label]["wall_runs"][0], m[label]["wall_runs"][-1], m["1 x 1"]["wall_s"] / w,
                "%+.1f %%" % (100 * (w / m["1 x 2"]["wall_s"] - 1)) if label == "2 x 1" else ""))
        if "field_s" in m["1 x 1"]:
            lines += ["", "Stages (rank 0's summary lines, medians): r-tables (rho_surf table, second-order curve and "
                      "cells), the second-order field, the kernel, then the planes' sink: encoding, the exchanges "
                      "(transfers and waiting for the slowest rank) and the writer thread's storing (beside the "
                      "computation).", "",
                      "| ranks x threads | total | r-tables | field | kernel | sink | encode | exchange | store | received |",
                      "|---|---|---|---|---|---|---|---|---|---|"]
            for label, _, _ in CONFIGS:
                f = m[label]
                lines.append("| %s | %.2f | %.2f | %.2f | %.2f | %.2f | %s | %s | %s | %s |" % (
                    label, f["total_s"], f["rtables_s"], f["field_s"], f["kernel_s"], f["sink_s"],
                    "%.2f" % f["encode_s"] if f["encode_s"] else "-", "%.2f" % f["exchange_s"] if f["exchange_s"] else "-",
                    "%.2f" % f["store_s"], "%.0f MB" % f["received_mb"] if f["received_mb"] else "-"))
        lines.append("")
    os.makedirs("bench", exist_ok=True)
    json.dump(rows, open("bench/scaling.json", "w"), indent=1)
    model = subprocess.run([sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)), "scaling_model.py"),
                            "bench/scaling.json"], capture_output=True, text=True).stdout
    open("bench/scaling.md", "w").write("\n".join(lines) + "\n" + model)
    print("\n".join(lines) + "\n" + model)


main()
