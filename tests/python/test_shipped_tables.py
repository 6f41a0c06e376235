#!/usr/bin/python3
"""The shipped tables in tables/ equal a fresh regeneration by scripts/make-tables.sh with this binary.

Text files (grid text per observation angle, scene JSON, fit-quality.md) must be identical byte for byte (the
fits are deterministic); HDF5 files are compared by their numbers: every dataset (NaN where NaN) and every
numeric or string attribute, except the ones that record when and by what the file was made.

By default only R1 and R3 are regenerated (both slope models: ~10 s of fitting) and compared with their shipped
files; set ROADBRDF_FULL_TABLE_TEST=1 to regenerate everything, fit-quality.md and the second-order size table
included (~1 min on 2 cores).

Usage (ctest): test_shipped_tables.py ROADBRDF_BINARY SOURCE_DIR
"""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import harness  # noqa: E402
from harness import check  # noqa: E402

SIZE_TABLE = "second-order-size.csv"  # `roadbrdf plan --write-size-table`, regenerated in the full test only

# Attributes that say when/how a file was made, not what it contains.
VOLATILE = {"created_utc", "git_commit", "tool_version", "wall_time_s", "threads", "scene_json", "source"}
# Datasets that record how long something took (the wall time of each knot count of a learned fit).
VOLATILE_DATASETS = {"fit/knot_candidates/seconds"}
RTOL = 1e-9


def compare_attrs(a, b, where):
    keys = sorted(set(a.attrs) | set(b.attrs))
    for k in keys:
        if k in VOLATILE or k in ("DIMENSION_LIST", "REFERENCE_LIST", "CLASS", "NAME"):
            continue
        if k not in a.attrs or k not in b.attrs:
            check(False, f"{where}: attribute {k} only in one file")
            continue
        va, vb = a.attrs[k], b.attrs[k]
        if isinstance(va, (bytes, str)) or isinstance(vb, (bytes, str)):
            check(va == vb, f"{where}@{k}: {va!r} != {vb!r}")
        else:
            va, vb = np.asarray(va, dtype=float), np.asarray(vb, dtype=float)
            check(va.shape == vb.shape and np.allclose(va, vb, rtol=RTOL, atol=0, equal_nan=True),
                  f"{where}@{k}: {va} != {vb}")


def compare_h5(pa, pb):
    with h5py.File(pa, "r") as fa, h5py.File(pb, "r") as fb:
        names_a, names_b = [], []
        fa.visit(names_a.append)
        fb.visit(names_b.append)
        check(sorted(names_a) == sorted(names_b), f"{pa}: objects differ: {set(names_a) ^ set(names_b)}")
        compare_attrs(fa, fb, f"{pa}:/")
        for name in names_a:
            if name not in fb:
                continue
            oa, ob = fa[name], fb[name]
            compare_attrs(oa, ob, f"{pa}:/{name}")
            if isinstance(oa, h5py.Dataset) and name not in VOLATILE_DATASETS:
                da, db = oa[()], ob[()]
                if np.asarray(da).dtype.kind in "fiu":
                    da, db = np.asarray(da, dtype=float), np.asarray(db, dtype=float)
                    check(da.shape == db.shape and np.allclose(da, db, rtol=RTOL, atol=0, equal_nan=True),
                          f"{pa}:/{name}: values differ (max |diff| "
                          f"{np.nanmax(np.abs(da - db)) if da.shape == db.shape else 'shape'})")
                else:
                    check(np.array_equal(da, db), f"{pa}:/{name}: values differ")


def main():
    binary, source = harness.arguments()
    shipped = os.path.join(source, "tables")
    full = os.environ.get("ROADBRDF_FULL_TABLE_TEST") == "1"
    env = dict(os.environ)
    if not full:
        env["MAKE_TABLES_ONLY"] = "R1 R3"
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([os.path.join(source, "scripts", "make-tables.sh"), binary, tmp], check=True,
                       stdout=subprocess.DEVNULL, env=env)
        if full:
            # The second-order size table has a generator of its own (the Makefile's `tables` target runs both).
            subprocess.run([binary, "plan", "--write-size-table", os.path.join(tmp, SIZE_TABLE)], check=True,
                           stdout=subprocess.DEVNULL)
        fresh = sorted(os.listdir(tmp))
        ship = sorted(os.listdir(shipped))
        if full:
            check(fresh == ship, f"file lists differ: {set(fresh) ^ set(ship)}")
        else:
            check(len(fresh) > 0 and set(fresh) <= set(ship), f"files not shipped: {set(fresh) - set(ship)}")
            expected = {n for n in ship if n.startswith(("R1-", "R3-"))}
            check(set(fresh) == expected, f"R1/R3 file lists differ: {set(fresh) ^ expected}")
        for name in fresh:
            if name not in ship:
                continue
            a, b = os.path.join(shipped, name), os.path.join(tmp, name)
            if name.endswith(".h5"):
                compare_h5(a, b)
            else:
                with open(a, "rb") as fa, open(b, "rb") as fb:
                    check(fa.read() == fb.read(), f"{name}: text differs from a fresh regeneration")
    return harness.summary()


if __name__ == "__main__":
    sys.exit(main())
