#!/usr/bin/python3
"""Spectral output read with h5py (an independent reader): /brdf/spectral and /rtable/spectral weighted with
V(lambda) (read from data/cie here) and illuminant A (Planck's law written here) reproduce the photometric
/brdf/q and /rtable/r; a scene with nothing spectral has no spectral group and no "spectral" effect.

usage: test_spectral_file.py ROADBRDF_BINARY SOURCE_DIR
"""
import json
import os
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import harness  # noqa: E402
from check_layout import check_layout  # noqa: E402
from harness import check  # noqa: E402

harness.FAIL_PREFIX = "FAILED:"

binary, source = harness.arguments()
layout = harness.load_layout(source)
v_table = np.loadtxt(os.path.join(source, "data", "cie", "photopic_v_lambda_5nm.csv"), delimiter=",", skiprows=1)
v_l, v_v = v_table[:, 0], v_table[:, 1]


def planck(lam_nm, t=2856.0):
    return lam_nm ** -5.0 / np.expm1(1.438776877e7 / (lam_nm * t))


w_a = planck(v_l) * v_v
w_a /= w_a.sum()


def photometric(f_of_lambda):
    """sum f S V / sum S V over V's grid for illuminant A."""
    return float(np.sum(f_of_lambda(v_l) * w_a))


def hat_weights(x):
    """Weights of the linear interpolant of samples at x (flat beyond the ends), by interpolating unit vectors."""
    return np.array([photometric(lambda l, j=j: np.interp(l, x, np.eye(len(x))[j])) for j in range(len(x))])


def run(args):
    r = harness.run([binary] + args)
    if r.returncode != 0:
        print(r.stdout, r.stderr)
    return r.returncode


def effects(f):
    return json.loads(f["provenance"].attrs["effects"])


def check_volume_decomposition(f, grid, lam, alpha, label):
    """/GRID/spectral of a spectral alpha_v (GRID "brdf" or "brdf4d"): the wavelength axis is the alpha_v
    spectrum's, volume_scale = alpha_v / alpha_v,eff, the file's weights are the hat weights, and q(lambda) from
    the stored decomposition, weighted photometrically with weights computed here, gives /GRID/q back. `label`
    starts each message. Returns (q, the volume term, q(lambda), alpha_v,eff) for the grid's own checks."""
    g = f[grid + "/spectral"]
    check(np.array_equal(g["wavelength_nm"][...], lam), label + "wavelength axis = the alpha_v spectrum's")
    eff = photometric(lambda l: np.interp(l, lam, alpha))
    scale = g["volume_scale"][...]
    check(np.allclose(scale, np.array(alpha) / eff, rtol=1e-14, atol=0), label + "volume_scale = alpha_v / alpha_v,eff")
    # Weights computed here: interpolate q(lambda) to V's grid, weight by A V.
    w_here = hat_weights(np.array(lam))
    check(np.allclose(g["weight"][...], w_here, rtol=1e-12, atol=1e-15),
          label + "the file's weights are the hat weights")
    q = f[grid + "/q"][...].astype(np.float64)
    vol = f[grid + "/terms/volume"][...].astype(np.float64)
    # q(lambda) per wavelength from the stored decomposition; weighted photometrically it must give q.
    q_lam = q[None] + (scale.reshape((-1,) + (1,) * q.ndim) - 1.0) * vol[None]
    q_phot = np.tensordot(w_here, q_lam, axes=1)
    err = np.max(np.abs(q_phot - q) / np.maximum(np.abs(q), 1e-300))
    check(err <= 1e-12, label + "V-weighted spectral q reproduces /%s/q (max rel err %g)" % (grid, err))
    return q, vol, q_lam, eff


with tempfile.TemporaryDirectory() as tmp:
    # 1. alpha_v(lambda) with a 3D grid: q(lambda) stored as one volume scale per wavelength.
    lam = [400.0, 470.0, 560.0, 650.0, 720.0]
    alpha = [0.05, 0.12, 0.3, 0.22, 0.4]
    scene = {"surface": {"n": 1.5, "s": 0.7, "alpha_v": {"wavelength_nm": lam, "value": alpha}},
             "outputs": {"rtable": {"observation_angles_deg": [1, 4], "spectral": True},
                         "brdf": {"theta_step_deg": 10, "phi_step_deg": 30, "spectral": True}}}
    path = os.path.join(tmp, "alpha.json")
    json.dump(scene, open(path, "w"))
    out = os.path.join(tmp, "alpha.h5")
    check(run(["grid", path, "-o", out, "--quiet"]) == 0, "grid with spectral alpha_v runs")
    with h5py.File(out, "r") as f:
        check(check_layout(out, layout) == [], "layout of the alpha_v spectral file: %s" % check_layout(out, layout))
        q, vol, q_lam, eff = check_volume_decomposition(f, "brdf", lam, alpha, "")
        g = f["brdf/spectral"]
        check(h5py.h5ds.is_scale(g["wavelength_nm"].id), "wavelength_nm is a dimension scale")
        check(g["volume_scale"].dims[0][0].name == "/brdf/spectral/wavelength_nm", "volume_scale's scale attached")
        check(abs(f["surface"].attrs["alpha_v"] - eff) <= 1e-13 * eff, "alpha_v,eff = sum alpha S V / sum S V")
        # The volume term per wavelength is alpha_v(lambda) times one angular function: independent of the writer.
        vol_unit = vol / eff
        check(np.allclose(q_lam[2] - (q - vol), alpha[2] * vol_unit, rtol=1e-12, atol=1e-300), "q_volume(560 nm)")
        r_spec = f["rtable/spectral/r"][...]
        r = f["rtable/r"][...]
        r_phot = np.tensordot(f["rtable/spectral/weight"][...], r_spec, axes=1)
        check(np.allclose(r_phot, r, rtol=1e-12, atol=1e-15), "sum weight r(lambda) = /rtable/r")
        check("spectral" in effects(f), "effects list 'spectral'")

    # 1b. alpha_v(lambda) with anisotropic slopes: the 4D grid gets /brdf4d/spectral, the same decomposition.
    scene = {"surface": {"n": 1.5, "alpha_v": {"wavelength_nm": lam, "value": alpha},
                         "slopes": {"type": "anisotropic_gaussian", "s_x": 0.7, "s_y": 2.0, "orientation_deg": 20}},
             "accuracy": {"tolerance": 1e-4},
             "outputs": {"brdf": {"theta_step_deg": 15, "phi_step_deg": 30, "spectral": True}}}
    path = os.path.join(tmp, "alpha4d.json")
    json.dump(scene, open(path, "w"))
    out = os.path.join(tmp, "alpha4d.h5")
    check(run(["grid", path, "-o", out, "--quiet"]) == 0, "4D grid with spectral alpha_v runs")
    with h5py.File(out, "r") as f:
        check(check_layout(out, layout) == [], "layout of the 4D spectral file: %s" % check_layout(out, layout))
        check("brdf/spectral" not in f and "brdf4d/spectral" in f, "the 4D grid's spectral group is /brdf4d/spectral")
        check_volume_decomposition(f, "brdf4d", lam, alpha, "4D: ")
        check("/brdf4d/" in f["brdf4d/spectral"].attrs["reconstruction"], "4D: the reconstruction names /brdf4d")

    # 2. n(lambda), k(lambda): r per evaluated wavelength; the weights are those of the evaluated grid.
    scene = {"surface": {"n": {"wavelength_nm": [380, 500, 650, 780], "value": [1.0, 1.1, 1.3, 1.5]},
                         "k": {"wavelength_nm": [380, 500, 650, 780], "value": [6.0, 6.5, 7.8, 8.9]},
                         "s": 0.7, "alpha_v": 0.1},
             "accuracy": {"tolerance": 1e-3},
             "outputs": {"rtable": {"observation_angles_deg": [1], "spectral": True}}}
    path = os.path.join(tmp, "metal.json")
    json.dump(scene, open(path, "w"))
    out = os.path.join(tmp, "metal.h5")
    check(run(["rtable", path, "-o", out, "--quiet"]) == 0, "rtable with spectral n, k runs")
    with h5py.File(out, "r") as f:
        check(check_layout(out, layout) == [], "layout of the n(lambda) file: %s" % check_layout(out, layout))
        g = f["rtable/spectral"]
        x = g["wavelength_nm"][...]
        check(np.all(np.diff(x) > 0) and x[0] == 380 and x[-1] == 780, "evaluated wavelengths span 380..780 nm")
        check(np.allclose(g["n"][...], np.interp(x, [380, 500, 650, 780], [1.0, 1.1, 1.3, 1.5]), rtol=1e-14),
              "n at the evaluated wavelengths")
        check(np.allclose(g["weight"][...], hat_weights(x), rtol=1e-12, atol=1e-15), "weights = hat weights on the grid")
        r_phot = np.tensordot(g["weight"][...], g["r"][...], axes=1)
        check(np.allclose(r_phot, f["rtable/r"][...], rtol=1e-12, atol=1e-15), "sum weight r(lambda) = /rtable/r")
        check(np.all(np.isfinite(g["r"][...])) and np.all(g["r"][...] >= 0), "spectral r finite, >= 0")
        check("spectral" in effects(f), "effects list 'spectral'")

    # 2b. BRDF grids are refused for a spectral n or k, with a message naming the cause (exit 2: bad input).
    for extra in ([], ["--4d"]):
        r = harness.run([binary, "grid", path, "-o", os.path.join(tmp, "refused.h5")] + extra)
        check(r.returncode == 2 and "spectral surface.n" in r.stderr, "grid %s refused: %d %s" % (extra, r.returncode, r.stderr))
        check(not os.path.exists(os.path.join(tmp, "refused.h5")), "no file left by the refused grid")

    # 3. Nothing spectral: no spectral group, no "spectral" effect, even when spectral output is asked for.
    scene = {"surface": {"n": 1.5, "s": 0.7, "alpha_v": 0.2},
             "outputs": {"rtable": {"observation_angles_deg": [1], "spectral": True},
                         "brdf": {"theta_step_deg": 15, "phi_step_deg": 45, "spectral": True}}}
    path = os.path.join(tmp, "plain.json")
    json.dump(scene, open(path, "w"))
    for cmd in ("grid", "rtable"):
        out = os.path.join(tmp, "plain_%s.h5" % cmd)
        check(run([cmd, path, "-o", out, "--quiet"]) == 0, "%s of a non-spectral scene runs" % cmd)
        with h5py.File(out, "r") as f:
            names = []
            f.visit(names.append)
            check(not any("spectral" in n for n in names), "%s: no spectral group (%s)" % (cmd, names))
            check("spectral" not in effects(f), "%s: effects %s without 'spectral'" % (cmd, effects(f)))

sys.exit(harness.summary())
