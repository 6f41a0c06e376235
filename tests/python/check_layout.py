#!/usr/bin/python3
"""Independent (h5py) checker of an HDF5 file against a layout description (schemas/output-layout.json).

Implements the same rules as src/io_in/layout_check.cpp (see the layout's "rules" member) without sharing
code with it, so that the two can check each other.

As a module:  from check_layout import check_layout;  violations = check_layout(h5_path, layout_dict)
As a tool:    check_layout.py FILE LAYOUT.json
              prints one violation per line and a final "N violation(s)" line; exit 0 if the file
              conforms, 1 if not, 2 on bad usage or a malformed layout.
Needs Debian's /usr/bin/python3 with numpy and h5py.
"""
import json
import math
import re
import sys

import h5py
import numpy as np


class LayoutError(ValueError):
    """The layout itself is malformed."""


def _shape_text(shape):
    return "(" + ", ".join(str(int(n)) for n in shape) + ")"


def _number_text(x):
    return "%.12g" % x


def _join(group, name):
    if name.startswith("/"):
        return name
    return "/" + name if group == "/" else group + "/" + name


def _dtype_name(dt):
    """numpy-style element type name, 'string' for any HDF5 string, 'other:...' otherwise."""
    if h5py.check_string_dtype(dt) is not None:
        return "string"
    if dt.kind == "f":
        return "float%d" % (dt.itemsize * 8)
    if dt.kind == "i":
        return "int%d" % (dt.itemsize * 8)
    if dt.kind == "u":
        return "uint%d" % (dt.itemsize * 8)
    if dt.kind == "V" and dt.fields is not None:
        return "other:compound"
    return "other:" + dt.kind


def _is_float(dtype):
    return dtype.startswith("float")


def _is_int(dtype):
    return dtype.startswith("int") or dtype.startswith("uint")


class _Checker:
    def __init__(self, layout):
        if not isinstance(layout, dict) or not isinstance(layout.get("groups"), list):
            raise LayoutError('layout: needs a "groups" array')
        self.layout = layout
        self.dim_min = {name: int(spec.get("min", 1)) for name, spec in layout.get("dims", {}).items()}
        self.dim_value = {}
        self.dim_source = {}
        self.violations = []
        self.axes = []

    def add(self, path, message):
        self.violations.append("%s: %s" % (path, message))

    @staticmethod
    def _kind(f, path):
        try:
            obj = f.get(path)
        except (KeyError, ValueError):
            return None
        if isinstance(obj, h5py.Group):
            return "group"
        if isinstance(obj, h5py.Dataset):
            return "dataset"
        return None if obj is None else "other"

    def run(self, f):
        skipped = []
        for group_spec in self.layout["groups"]:
            path = group_spec["path"]
            if any(path == s or path.startswith(s + "/") for s in skipped):
                continue
            kind = self._kind(f, path)
            if kind != "group":
                if group_spec.get("required", True):
                    self.add(path, "missing group" if kind is None else "exists but is not a group")
                skipped.append(path)
                continue
            group = f[path]
            for attribute_spec in group_spec.get("attributes", []):
                self._guarded(path, self.check_attribute, group, path, attribute_spec)
            self.axes = []
            if "axes" in group_spec:
                self._guarded(path, self.read_axes, f, group, path, group_spec["axes"])
            for dataset_spec in group_spec.get("datasets", []):
                dataset_path = _join(path, dataset_spec["name"])
                self._guarded(dataset_path, self.check_dataset, f, dataset_path, self.with_axes(dataset_spec))
        return self.violations

    def read_axes(self, f, group, path, rule):
        """'axes': the group's string attribute names (JSON list) its axes: 1-D float64 dimension scales of the
        group, finite and strictly increasing."""
        attribute = rule["attribute"]
        max_axes = int(rule.get("max", 8))
        if attribute not in group.attrs or h5py.check_string_dtype(group.attrs.get_id(attribute).dtype) is None:
            self.add(path, "missing string attribute '%s' (the names of its axes)" % attribute)
            return
        value = group.attrs[attribute]
        if isinstance(value, (bytes, np.bytes_)):
            value = bytes(value).decode("utf-8")
        try:
            names = json.loads(str(value))
        except ValueError:
            names = None
        if not isinstance(names, list) or not names or len(names) > max_axes or \
                not all(isinstance(n, str) for n in names):
            self.add(path, "attribute '%s' is not a JSON list of 1 to %d names" % (attribute, max_axes))
            return
        axes = []
        for name in names:
            axis_path = _join(path, name)
            if not name or "/" in name or self._kind(f, axis_path) != "dataset":
                self.add(path, "axis '%s' is not a dataset of the group" % name)
                return
            d = f[axis_path]
            if d.ndim != 1 or _dtype_name(d.dtype) != "float64" or not h5py.h5ds.is_scale(d.id):
                self.add(axis_path, "an axis must be a 1-D float64 dimension scale")
                return
            self.check_dataset(f, axis_path, {"name": name, "dtype": "float64", "shape": [int(d.shape[0])],
                                              "strictly_increasing": True})
            axes.append((name, int(d.shape[0])))
        self.axes = axes

    def with_axes(self, spec):
        """The dataset spec with the entry "*axes" of its shape and dimension_scales replaced by the group's axes."""
        out = dict(spec)
        for key in ("shape", "dimension_scales"):
            if key not in spec:
                continue
            expanded = []
            for entry in spec[key]:
                if entry == "*axes":
                    expanded.extend(length if key == "shape" else name for name, length in self.axes)
                else:
                    expanded.append(entry)
            out[key] = expanded
        return out

    def _guarded(self, path, check, *args):
        try:
            check(*args)
        except (OSError, KeyError, TypeError, RuntimeError) as e:
            self.add(path, "cannot be read: %s" % e)

    def check_shape(self, what, actual, expected):
        if not isinstance(expected, list):
            raise LayoutError("layout: shape of %s must be a list" % what)
        if len(actual) != len(expected):
            self.add(what, "has rank %d (shape %s), expected rank %d" % (len(actual), _shape_text(actual), len(expected)))
            return
        for d, (n, entry) in enumerate(zip(actual, expected)):
            n = int(n)
            if isinstance(entry, bool) or not isinstance(entry, (int, str)):
                raise LayoutError("layout: shape entry of %s is neither int nor name" % what)
            if isinstance(entry, int):
                if n != entry:
                    self.add(what, "dimension %d has length %d, expected %d" % (d, n, entry))
                continue
            if entry not in self.dim_min:
                raise LayoutError("layout: dim '%s' used by %s is not declared" % (entry, what))
            if entry not in self.dim_value:
                self.dim_value[entry] = n
                self.dim_source[entry] = what
                if n < self.dim_min[entry]:
                    self.add(what, "dimension %d (%s) has length %d, below the minimum %d" % (d, entry, n, self.dim_min[entry]))
            elif self.dim_value[entry] != n:
                self.add(what, "dimension %d (%s) has length %d, but %s = %d in %s"
                         % (d, entry, n, entry, self.dim_value[entry], self.dim_source[entry]))

    def check_numbers(self, what, values, spec, is_float):
        """Returns (count of non-finite values, flat index of the first) and reports enum violations."""
        values = np.asarray(values, dtype=np.float64).ravel()
        nonfinite, first = 0, 0
        if is_float and not spec.get("allow_nonfinite", False):
            bad = np.flatnonzero(~np.isfinite(values))
            nonfinite = bad.size
            first = int(bad[0]) if bad.size else 0
        if "enum" in spec:
            allowed = np.array([float(v) for v in spec["enum"] if isinstance(v, (int, float))])
            outside = np.flatnonzero(~np.isin(values, allowed))
            if outside.size:
                i = int(outside[0])
                self.add(what, "value %s at flat index %d is not one of %s"
                         % (_number_text(values[i]), i, json.dumps(spec["enum"], separators=(",", ":"))))
        return nonfinite, first

    def check_attribute(self, obj, obj_path, spec):
        name = spec["name"]
        what = "%s attribute '%s'" % (obj_path, name)
        if name not in obj.attrs:
            if spec.get("required", True):
                self.add(obj_path, "missing attribute '%s'" % name)
            return
        attr_id = obj.attrs.get_id(name)
        expected_dtype = spec["dtype"]
        actual_dtype = _dtype_name(attr_id.dtype)
        if actual_dtype != expected_dtype:
            self.add(what, "has dtype %s, expected %s" % (actual_dtype, expected_dtype))
            return
        before = len(self.violations)
        self.check_shape(what, attr_id.shape, spec.get("shape", []))
        if len(self.violations) != before:
            return
        value = obj.attrs[name]
        if expected_dtype == "string":
            if attr_id.shape != ():
                return
            if isinstance(value, (bytes, np.bytes_)):
                value = bytes(value).decode("utf-8")
            value = str(value)
            if "enum" in spec and value not in [v for v in spec["enum"] if isinstance(v, str)]:
                self.add(what, 'is "%s", not one of %s' % (value, json.dumps(spec["enum"], separators=(",", ":"))))
            if "pattern" in spec and re.search(spec["pattern"], value) is None:
                self.add(what, 'is "%s", which does not match %s' % (value, spec["pattern"]))
            if "content" in spec:
                content = spec["content"]
                if content not in ("json", "json-array"):
                    raise LayoutError("layout: unknown content rule '%s'" % content)
                try:
                    parsed = json.loads(value)
                except ValueError:
                    self.add(what, "is not valid JSON")
                else:
                    if content == "json-array" and not isinstance(parsed, list):
                        self.add(what, "is JSON but not a list")
            return
        if not (_is_float(expected_dtype) or _is_int(expected_dtype)):
            raise LayoutError("layout: unsupported attribute dtype '%s'" % expected_dtype)
        nonfinite, _ = self.check_numbers(what, value, spec, _is_float(expected_dtype))
        if nonfinite:
            self.add(what, "is not finite (NaN or Inf)")

    def check_dataset(self, f, path, spec):
        kind = self._kind(f, path)
        if kind != "dataset":
            if spec.get("required", True):
                self.add(path, "missing dataset" if kind is None else "exists but is not a dataset")
            return
        parent = path.rsplit("/", 1)[0] or "/"
        for other in spec.get("present_with", []):
            other_path = _join(parent, other)
            if self._kind(f, other_path) != "dataset":
                self.add(path, "is present without %s (they must be present together)" % other_path)
        dset = f[path]
        expected_dtype = spec["dtype"]
        actual_dtype = _dtype_name(dset.dtype)
        dtype_ok = actual_dtype == expected_dtype
        if not dtype_ok:
            self.add(path, "dtype is %s, expected %s" % (actual_dtype, expected_dtype))
        before = len(self.violations)
        self.check_shape(path, dset.shape, spec["shape"])
        shape_ok = len(self.violations) == before

        if "units" in spec:
            expected = spec["units"]
            if "units" not in dset.attrs:
                self.add(path, "missing attribute 'units' (expected \"%s\")" % expected)
            elif h5py.check_string_dtype(dset.attrs.get_id("units").dtype) is None:
                self.add(path, "attribute 'units' is not a string")
            else:
                units = dset.attrs["units"]
                if isinstance(units, (bytes, np.bytes_)):
                    units = bytes(units).decode("utf-8")
                if units != expected:
                    self.add(path, 'units are "%s", expected "%s"' % (units, expected))
        if spec.get("chunked", False) and dset.chunks is None:
            self.add(path, "is not chunked")
        if spec.get("compressed", False) and dset.compression != "gzip":
            self.add(path, "is not compressed (no deflate filter)")

        if "dimension_scales" in spec:
            self.check_scales(f, path, dset, spec["dimension_scales"])
        for attribute_spec in spec.get("attributes", []):
            self.check_attribute(dset, path, attribute_spec)

        if dtype_ok and (_is_float(actual_dtype) or _is_int(actual_dtype)):
            self.check_contents(path, dset, shape_ok, spec, _is_float(actual_dtype))

    def check_scales(self, f, path, dset, scales):
        group_path = path[: max(path.rfind("/"), 1)]
        for d, scale_name in enumerate(scales):
            if scale_name is None:
                continue
            scale_path = _join(group_path, scale_name)
            which = "dimension scale %s of dimension %d" % (scale_path, d)
            if self._kind(f, scale_path) != "dataset":
                self.add(path, which + " is missing")
                continue
            scale = f[scale_path]
            if not h5py.h5ds.is_scale(scale.id):
                self.add(path, which + " is not a dimension scale")
                continue
            if d >= dset.ndim:
                continue
            if not h5py.h5ds.is_attached(dset.id, scale.id, d):
                self.add(path, which + " is not attached")
                continue
            if scale.shape != (dset.shape[d],):
                self.add(path, which + " has shape %s, expected (%d)" % (_shape_text(scale.shape), dset.shape[d]))

    def check_contents(self, path, dset, shape_ok, spec, is_float):
        # Blocks of whole rows of the first dimension, about 4 M elements each.
        nonfinite, first = 0, 0
        need_all = "values" in spec or spec.get("strictly_increasing", False)
        pieces = []
        if dset.ndim == 0 or dset.size == 0:
            data = np.asarray(dset[()], dtype=np.float64).ravel()
            nonfinite, first = self.check_numbers(path, data, spec, is_float)
            pieces.append(data)
        else:
            row = dset.size // max(dset.shape[0], 1)
            rows_per_block = max(1, (1 << 22) // max(row, 1))
            enum_reported = False
            for start in range(0, dset.shape[0], rows_per_block):
                block = np.asarray(dset[start:start + rows_per_block], dtype=np.float64).ravel()
                before = len(self.violations)
                sub_spec = spec if not enum_reported else {k: v for k, v in spec.items() if k != "enum"}
                n_bad, first_bad = self.check_numbers(path, block, sub_spec, is_float)
                if len(self.violations) != before:
                    enum_reported = True
                    # report the flat index in the whole dataset, as the C++ checker does
                    self.violations[-1] = re.sub(r"at flat index (\d+)",
                                                 lambda m: "at flat index %d" % (int(m.group(1)) + start * row),
                                                 self.violations[-1])
                if n_bad and nonfinite == 0:
                    first = first_bad + start * row
                nonfinite += n_bad
                if need_all:
                    pieces.append(block)
        if nonfinite:
            self.add(path, "%d non-finite value(s) (NaN or Inf), first at flat index %d" % (nonfinite, first))
        data = np.concatenate(pieces) if pieces else np.zeros(0)
        if "values" in spec and shape_ok:
            expected = np.asarray(spec["values"], dtype=np.float64)
            if expected.size != data.size:
                self.add(path, "has %d values, expected %d" % (data.size, expected.size))
            else:
                bad = np.flatnonzero(~(np.abs(data - expected) <= 1e-9 * np.maximum(1.0, np.abs(expected))))
                if bad.size:
                    i = int(bad[0])
                    self.add(path, "value at index %d is %s, expected %s" % (i, _number_text(data[i]), _number_text(expected[i])))
        if spec.get("strictly_increasing", False) and data.size > 1:
            bad = np.flatnonzero(~(data[1:] > data[:-1]))
            if bad.size:
                self.add(path, "is not strictly increasing (index %d)" % (int(bad[0]) + 1))


def check_layout(h5_path, layout):
    """Returns the list of violations of `layout` (a dict) in the HDF5 file `h5_path`; [] = conforms.

    Raises LayoutError for a malformed layout; an unreadable file is the single violation
    "<path>: cannot open: ...".
    """
    checker = _Checker(layout)
    try:
        f = h5py.File(h5_path, "r")
    except OSError as e:
        return ["%s: cannot open: %s" % (h5_path, e)]
    with f:
        return checker.run(f)


def main(argv):
    if len(argv) != 3:
        print("usage: check_layout.py FILE LAYOUT.json", file=sys.stderr)
        return 2
    try:
        with open(argv[2]) as stream:
            layout = json.load(stream)
        violations = check_layout(argv[1], layout)
    except (OSError, ValueError) as e:  # LayoutError is a ValueError, as is bad JSON
        print("check_layout.py: %s" % e, file=sys.stderr)
        return 2
    for v in violations:
        print(v)
    print("%d violation(s)" % len(violations))
    return 0 if not violations else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
