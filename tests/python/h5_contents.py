"""Every dataset and attribute of an HDF5 file, for tests that compare two runs bit for bit (plain h5py).

same_results(path, reference, what) checks (through harness.check) that the two files hold the same groups and
datasets, every dataset with the same raw bytes, and every attribute equal but those that record when and how
fast a run went (TIMING_ATTRIBUTES, docs/checkpoints.md), and that no /checkpoint group is left.
"""
import json

import h5py
import numpy as np

from harness import check

# Attributes that record when and how fast a run went, not what it computed (docs/checkpoints.md).
TIMING_ATTRIBUTES = {("/provenance", "wall_time_s"), ("/provenance", "created_utc"), ("/provenance", "threads"),
                     ("/rtable/terms/second_order", "seconds"), ("/rtable/terms/second_order", "summary_json"),
                     ("/brdf/second_order_field", "seconds"), ("/brdf4d/second_order_field", "seconds"),
                     ("/provenance", "ranks")}


def as_bytes(v):
    """Numbers by their bytes, so that NaN (a bound that is not applicable) equals NaN."""
    return np.asarray(v).tobytes() if isinstance(v, (np.ndarray, np.generic, float)) else v


def contents(path):
    """{object path: (kind, dtype, shape, raw bytes)} and {(object path, attribute): value} of an HDF5 file."""
    objects, attributes = {}, {}

    def visit(name, obj):
        key = "/" + name
        if isinstance(obj, h5py.Dataset):
            data = obj[()]
            raw = data.tobytes() if isinstance(data, np.ndarray) else repr(data).encode()
            objects[key] = ("dataset", str(obj.dtype), obj.shape, raw)
        else:
            objects[key] = ("group",)
        for a, v in obj.attrs.items():
            if a in ("DIMENSION_LIST", "REFERENCE_LIST"):  # object references: file offsets, not values
                continue
            if (key, a) == ("/provenance", "plan"):  # the plan records the wall time of its pilot walk
                plan = json.loads(v)
                plan.pop("pilot_seconds", None)
                v = json.dumps(plan, sort_keys=True)
            attributes[(key, a)] = as_bytes(v)

    with h5py.File(path, "r") as f:
        for a, v in f.attrs.items():
            attributes[("/", a)] = as_bytes(v)
        f.visititems(visit)
    return objects, attributes


def same_results(path, reference, what):
    o1, a1 = contents(path)
    o2, a2 = contents(reference)
    check(sorted(o1) == sorted(o2), what + ": same groups and datasets")
    differing = [k for k in o2 if k in o1 and o1[k] != o2[k]]
    check(not differing, what + ": every dataset bit-identical (differ: %s)" % differing[:5])
    check(any(v[0] == "dataset" for v in o2.values()), what + ": the reference has datasets")
    attr_diff = [k for k in set(a1) | set(a2) if k not in TIMING_ATTRIBUTES and a1.get(k) != a2.get(k)]
    check(not attr_diff, what + ": every attribute but the timing ones equal (differ: %s)" % attr_diff[:5])
    check("checkpoint" not in o1 and "/checkpoint" not in o1, what + ": no /checkpoint group left")


