#pragma once
// /brdf/spectral (outputs.brdf.spectral with a spectral surface.alpha_v): the 3D grid q(lambda, theta_i, theta_o,
// phi) at each wavelength of the alpha_v spectrum, stored exactly and compactly; /brdf4d/spectral likewise for the
// 4D grid q(lambda, theta_i, phi_i, theta_o, phi_o).
//
// Only the volume term depends on alpha_v, and linearly: q_volume(lambda) = alpha_v(lambda) / alpha_v,eff *
// q_volume, with q_volume the photometric /brdf/terms/volume. So one number per wavelength holds the spectral
// grid exactly:
//   q(lambda) = /brdf/q + (volume_scale(lambda) - 1) * /brdf/terms/volume,  volume_scale = alpha_v / alpha_v,eff
// (n_lambda values instead of n_lambda full grids). weight(lambda) are the photometric weights of the
// wavelengths (model/photometry.h, photometric_weights): sum weight * q(lambda) = /brdf/q, because
// sum weight * volume_scale = 1.
#include <string>

#include "io/hdf5.h"
#include "io/scene.h"

namespace rb {

// True if the scene asks for outputs.brdf.spectral and has a spectral alpha_v (a spectral n or k has no 3D grid:
// job and CLI refuse it).
bool wants_spectral_brdf(const Scene& scene);

// Writes /<grid>/spectral under root, grid = "brdf" (the 3D grid) or "brdf4d" (the 4D grid, grids/brdf_grid4d.h:
// its /brdf4d/q and /brdf4d/terms/volume take the places of /brdf/q and /brdf/terms/volume in the formula above).
// The grid's group and its terms/volume must exist. Requires wants_spectral_brdf(scene) and alpha_v,eff > 0
// (otherwise the volume per unit alpha_v is unknown; nothing is written, false returned).
bool write_spectral_brdf(const h5::Group& root, const Scene& scene, const std::string& grid = "brdf");

}  // namespace rb
