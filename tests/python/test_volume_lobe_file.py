#!/usr/bin/python3
"""The rough-diffuse volume lobe (surface.volume), alone and with a share of single scattering (isotropic scatterers
and a Henyey-Greenstein phase function), through every path
that writes the volume term, read with h5py and checked against the lobe written here from its definition
(docs/volume.md), not the code's:

- r-tables at two observation angles: /rtable/terms/volume = the Lambertian scene's volume times L per cell;
- a spectral alpha_v: /rtable/spectral/r(lambda) - rough = volume * alpha_v(lambda) / alpha_v,eff with that volume;
- the 3D grid: /brdf/terms/volume = the Lambertian grid's times L per cell (w_i at azimuth 180 deg, w_o at phi);
- the 4D grid: /brdf4d/terms/volume = alpha_v (1 - rho_i) (1 - rho_o) L / pi with the file's own rho_surf;
- /surface records the lobe.

usage: test_volume_lobe_file.py ROADBRDF_BINARY SOURCE_DIR
"""
import json
import math
import os
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import harness  # noqa: E402
from harness import check  # noqa: E402

C = 0.5 - 2.0 / (3.0 * math.pi)


def lobe(wi, wo, sigma, share=0.0, g=0.0):
    """Fujii's form of the Oren-Nayar lobe: (1 + sigma s/t) / (1 + C sigma), s = wi.wo - cos1 cos2, mixed with the
    share `share` of the single-scattering lobe P(cos T) / (2 (cos1 + cos2)), P the Henyey-Greenstein phase
    function (1 - g^2) / (1 + g^2 - 2 g cos T)^1.5 of the scattering angle, cos T = -wi.wo."""
    s = wi[..., 0] * wo[..., 0] + wi[..., 1] * wo[..., 1]
    t = np.where(s > 0, np.maximum(np.maximum(wi[..., 2], wo[..., 2]), 1e-6), 1.0)
    rough = (1.0 + sigma * s / t) / (1.0 + C * sigma)
    cos_t = -(s + wi[..., 2] * wo[..., 2])
    phase = (1.0 - g * g) / (1.0 + g * g - 2.0 * g * cos_t) ** 1.5
    return (1.0 - share) * rough + share * phase * 0.5 / (wi[..., 2] + wo[..., 2])


def direction(theta_deg, phi_deg):
    th, ph = np.radians(theta_deg), np.radians(phi_deg)
    return np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], axis=-1)


def main():
    binary, _ = harness.arguments()
    sigma, alpha_v = 0.6, 0.3
    for share, g in ((0.0, 0.0), (0.35, 0.0), (0.35, 0.7)):
        lobe_and_paths(binary, sigma, alpha_v, share, g)
    return harness.summary()


def lobe_and_paths(binary, sigma, alpha_v, share, asymmetry):
    lobe_of = lambda wi, wo: lobe(wi, wo, sigma, share, asymmetry)  # noqa: E731
    volume_json = {"type": "rough_diffuse", "roughness": sigma}
    if share:
        volume_json["single_scattering"] = share
    if asymmetry:
        volume_json["phase_asymmetry"] = asymmetry
    print("-- lobe %s" % json.dumps(volume_json))
    with tempfile.TemporaryDirectory() as tmp:
        def scene(name, volume, extra=None):
            s = {"name": name, "surface": {"n": 1.55, "s": 1.4, "alpha_v": alpha_v},
                 "outputs": {"rtable": {"observation_angles_deg": [1.0, 5.0]},
                             "brdf": {"theta_step_deg": 10, "phi_step_deg": 30}}}
            if volume:
                s["surface"]["volume"] = dict(volume_json)
            if extra:
                extra(s)
            path = os.path.join(tmp, name + ".json")
            json.dump(s, open(path, "w"))
            return path

        def run(args):
            p = harness.run([binary] + args)
            check(p.returncode == 0, " ".join(args[:2]) + ": exit 0 (" + p.stderr.strip()[:300] + ")")

        lam, rd = os.path.join(tmp, "lam.h5"), os.path.join(tmp, "rd.h5")
        run(["grid", scene("lam", False), "-o", lam, "--quiet"])
        run(["grid", scene("rd", True), "-o", rd, "--quiet"])
        with h5py.File(lam, "r") as a, h5py.File(rd, "r") as b:
            check(json.loads(b["surface"].attrs["volume"]) == volume_json, "/surface volume attribute")
            # r-tables: observer on -x at elevation alpha, luminaire at (gamma, beta).
            t, beta = b["rtable/tan_gamma"][...], b["rtable/beta_deg"][...]
            for ia, alpha in enumerate(b["rtable/observation_angle_deg"][...]):
                g = np.degrees(np.arctan(t))[:, None] * np.ones((1, len(beta)))
                wi = direction(g, np.ones_like(g) * beta[None, :])
                wo = np.array([-math.cos(math.radians(alpha)), 0.0, math.sin(math.radians(alpha))])
                expected = a["rtable/terms/volume"][ia] * lobe_of(wi, wo[None, None, :])
                got = b["rtable/terms/volume"][ia]
                err = np.max(np.abs(got - expected) / np.maximum(expected, 1e-300))
                check(err < 1e-12, "r-table at %g deg: volume = Lambertian volume x L (max rel err %g)" % (alpha, err))
                rough = b["rtable/terms/rough"][ia]
                check(np.allclose(b["rtable/r"][ia], rough + got, rtol=1e-14, atol=0), "r = rough + volume")
            # 3D grid: w_i at azimuth 180 deg (its mirror at 0), w_o at the model azimuth phi.
            ti, to, ph = b["brdf/theta_i_deg"][...], b["brdf/theta_o_deg"][...], b["brdf/phi_deg"][...]
            wi = direction(ti, 180.0)[:, None, None, :]
            wo = direction(to[:, None] * np.ones((1, len(ph))), np.ones((len(to), 1)) * ph[None, :])[None, :, :, :]
            expected = a["brdf/terms/volume"][...] * lobe_of(wi, wo)
            got = b["brdf/terms/volume"][...]
            err = np.max(np.abs(got - expected) / np.maximum(expected, 1e-300))
            check(err < 1e-12, "3D grid: volume = Lambertian volume x L (max rel err %g)" % err)
            check(np.allclose(b["brdf/q"][...], b["brdf/terms/rough"][...] + got, rtol=1e-14, atol=1e-300), "q = rough + volume")

        # The 4D grid, against its own rho_surf.
        g4 = os.path.join(tmp, "rd4.h5")
        run(["grid", scene("rd4", True, lambda s: s["outputs"].update({"brdf": {"theta_step_deg": 15, "phi_step_deg": 45}})),
             "-o", g4, "--4d", "--quiet"])
        with h5py.File(g4, "r") as f:
            th, ph = f["brdf4d/theta_i_deg"][...], f["brdf4d/phi_i_deg"][...]
            rho = f["brdf4d/rho_surf"][...]
            d = direction(th[:, None] * np.ones((1, len(ph))), np.ones((len(th), 1)) * ph[None, :])
            wi, wo = d[:, :, None, None, :], d[None, None, :, :, :]
            expected = alpha_v * (1 - rho)[:, :, None, None] * (1 - rho)[None, None, :, :] * lobe_of(wi, wo) / math.pi
            got = f["brdf4d/terms/volume"][...].astype(np.float64)
            err = np.max(np.abs(got - expected) / np.maximum(expected, 1e-30))
            check(err < 2e-6, "4D grid: volume = alpha_v (1 - rho_i)(1 - rho_o) L / pi (float32; max rel err %g)" % err)

        # A spectral alpha_v: the spectral tables scale the lobe's volume term.
        spec = os.path.join(tmp, "spec.h5")
        lam_nm, values = [400.0, 550.0, 700.0], [0.1, 0.3, 0.5]

        def spectral(s):
            s["surface"]["alpha_v"] = {"wavelength_nm": lam_nm, "value": values}
            s["outputs"] = {"rtable": {"observation_angles_deg": [1.0], "spectral": True}}
        run(["rtable", scene("spec", True, spectral), "-o", spec, "--quiet"])
        with h5py.File(spec, "r") as f:
            rough, vol = f["rtable/terms/rough"][0], f["rtable/terms/volume"][0]
            eff = f["surface"].attrs["alpha_v"]
            r_l = f["rtable/spectral/r"][...]
            for k, v in enumerate(values):
                err = np.max(np.abs(r_l[k, 0] - (rough + vol * v / eff)) / (rough + vol * v / eff))
                check(err < 1e-12, "spectral r(%g nm) = rough + volume alpha_v / alpha_v,eff (%g)" % (lam_nm[k], err))
            # The volume term's beta dependence is the lobe's: volume / L is constant along every row.
            t, beta = f["rtable/tan_gamma"][...], f["rtable/beta_deg"][...]
            g = np.degrees(np.arctan(t))[:, None] * np.ones((1, len(beta)))
            wi = direction(g, np.ones_like(g) * beta[None, :])
            wo = np.array([-math.cos(math.radians(1.0)), 0.0, math.sin(math.radians(1.0))])
            ratio = vol / lobe_of(wi, wo[None, None, :])
            spread = np.max(np.abs(ratio / ratio[:, :1] - 1))
            check(spread < 1e-12, "spectral scene: volume / L constant along each row (%g)" % spread)


if __name__ == "__main__":
    sys.exit(main())
