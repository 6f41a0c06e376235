#!/usr/bin/env python3
"""The scaling model of docs/scaling.md, fitted to bench/scaling.json (bench/run_scaling.py), and its projection
to 16, 64 and 256 ranks of one thread each. usage: scaling_model.py [bench/scaling.json] (prints Markdown).

Model of a 4D grid run on P ranks (one thread each), stage by stage from rank 0's summary lines:
  T(P) = launch + sum over stages s in (r-tables, field) of (u_s + v_s / P) + planes(P) + finish
  planes(P) = max(ceil(n_planes / P) * t_plane, bytes / writer_rate) + c_receive * bytes * (P - 1) / P
(whole planes are dealt; one writer). u_s (what every rank repeats or waits for) and v_s (what is shared) are
solved from the 1 x 1 and 2 x 1 runs; t_plane is the 1 x 1 planes phase per plane; writer_rate the bytes rank 0's
writer thread stored per second of its time; c_receive, rank 0's time per byte received from the other ranks
(transfer, parsing, queueing, waiting), is what the 2 x 1 planes phase takes beyond the rest, so the model meets
the 2-rank measurement; launch is the wall time outside rank 0's own total (mpirun, MPI_Init, MPI_Finalize). The
atlas: entries are small and many, so T(P) = u + v / P, solved the same way."""
import json
import math
import sys

PROJECTED = (16, 64, 256)


def fit(t1, t2):
    """u + v / P through (1, t1) and (2, t2): v = 2 (t1 - t2), u = t1 - v (clamped at 0)."""
    v = max(0.0, 2.0 * (t1 - t2))
    return max(0.0, t1 - v), v


def grid_model(m, n_planes=45):
    one, two = m["1 x 1"], m["2 x 1"]
    launch = max(0.0, two["wall_s"] - two["total_s"])
    stages = {}
    for key in ("rtables_s", "field_s"):
        stages[key] = fit(one[key], two[key])
    planes_1 = one["total_s"] - one["rtables_s"] - one["field_s"]
    t_plane = planes_1 / n_planes
    writer_rate = two["stored_mb"] / two["store_s"] if two["store_s"] > 0 else float("inf")  # MB/s
    finish = max(0.0, two["total_s"] - two["rtables_s"] - two["grid_s"])
    bytes_mb = two["stored_mb"]
    planes_2 = two["total_s"] - two["rtables_s"] - two["field_s"] - finish
    base_2 = max(math.ceil(n_planes / 2) * t_plane, bytes_mb / writer_rate)
    c_receive = max(0.0, planes_2 - base_2) / (bytes_mb * 0.5)  # s per MB

    def predict(p):
        t = launch + finish + sum(u + v / p for u, v in stages.values())
        compute = math.ceil(n_planes / p) * t_plane
        writer = bytes_mb / writer_rate + c_receive * bytes_mb * (p - 1) / p
        return t + max(compute, bytes_mb / writer_rate) + c_receive * bytes_mb * (p - 1) / p, compute, writer

    return launch, stages, t_plane, writer_rate, finish, c_receive, predict


def atlas_model(m):
    one, two = m["1 x 1"], m["2 x 1"]
    u, v = fit(one["wall_s"], two["wall_s"])
    return u, v, lambda p: u + v / p


def main():
    rows = json.load(open(sys.argv[1] if len(sys.argv) > 1 else "bench/scaling.json"))
    out = ["## Model and projection (bench/scaling_model.py)", ""]
    for name, row in rows.items():
        m = row["medians"]
        if "field_s" in m["1 x 1"]:
            launch, stages, t_plane, rate, finish, c_receive, predict = grid_model(m)
            t1 = m["1 x 1"]["wall_s"]
            out += ["### " + name, "",
                    "Fitted: launch %.2f s; r-tables u = %.2f s, v = %.2f s; field u = %.2f s, v = %.2f s; "
                    "a plane %.3f s on one thread (45 planes); rank 0's writer thread %.0f MB/s of its time; rank 0 %.2f ms per MB "
                    "received; finish %.2f s." % (
                        launch, stages["rtables_s"][0], stages["rtables_s"][1], stages["field_s"][0],
                        stages["field_s"][1], t_plane, rate, 1e3 * c_receive, finish), "",
                    "| ranks | predicted wall | speed-up vs 1 x 1 | efficiency | planes: computing / rank 0 receiving + writing | first limit |",
                    "|---|---|---|---|---|---|"]
            for p in (2,) + PROJECTED:
                t, compute, writer = predict(p)
                serial = launch + finish + sum(u for u, _ in stages.values())
                limit = ("the writer (rank 0 receives and stores every chunk)" if writer > compute else
                         "whole planes: %d planes for %d ranks" % (45, p) if p > 45 else
                         "what every rank repeats (u: %.2f s)" % serial)
                out.append("| %d | %.2f s%s | %.1fx | %.0f %% | %.2f / %.2f s | %s |" % (
                    p, t, " (measured %.2f s)" % m["2 x 1"]["wall_s"] if p == 2 else "", t1 / t, 100 * t1 / t / p,
                    compute, writer, limit))
        else:
            u, v, predict = atlas_model(m)
            t1 = m["1 x 1"]["wall_s"]
            out += ["### " + name, "", "Fitted: u = %.2f s (launch, spec, writing the file), v = %.2f s shared." % (u, v), "",
                    "| ranks | predicted wall | speed-up vs 1 x 1 | efficiency |", "|---|---|---|---|"]
            for p in (2,) + PROJECTED:
                t = predict(p)
                out.append("| %d | %.2f s | %.1fx | %.0f %% |" % (p, t, t1 / t, 100 * t1 / t / p))
        out.append("")
    print("\n".join(out))
    return "\n".join(out)


if __name__ == "__main__":
    main()
