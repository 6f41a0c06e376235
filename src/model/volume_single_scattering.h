#pragma once
// The angular shape of light scattered once inside a turbid layer: the BRDF of a semi-infinite medium of single
// scatterers with the Henyey-Greenstein phase function P (model/phase_henyey_greenstein.h), (omega / 4 pi) P /
// (cos1 + cos2), as a lobe of the volume term,
//   L(w_i, w_o) = P(cos T; g) / (2 (cos1 + cos2)),   cos T = -w_i . w_o,
// scaled so that its directional albedo reaches 1 (at grazing incidence) and no more; g = 0 is the Lommel-Seeliger
// law of isotropic scatterers. Beside the Lambertian term of eq. (1) (light scattered many times) it brightens the
// volume term where the light or the observer is grazing, and with g > 0 towards the forward direction. Contract:
// reciprocal (cos T and cos1 + cos2 are symmetric); > 0; directional albedo (1/pi) int L cos2 dw2 <= 1 for every
// |g| <= kPhaseAsymmetryMax, = 1 - cos1 ln(1 + 1/cos1) at g = 0, so a volume term with this lobe keeps the energy the
// surface terms leave, as eq. (1)'s does. cos1 + cos2 is floored at kSingleScatteringMinCos (both directions
// grazing), which keeps L finite and can only lower the albedo. Derivation: docs/volume.md, "Single scattering".
#include "model/vec3.h"

namespace rb {

inline constexpr double kSingleScatteringMinCos = 1e-6;

// 1 / (2 (cos1 + cos2)), the lobe of isotropic scatterers, for unit directions in the upper hemisphere.
inline double single_scattering_isotropic(Vec3 w_i, Vec3 w_o) {
  const double sum = w_i.z + w_o.z;
  return 0.5 / (sum > kSingleScatteringMinCos ? sum : kSingleScatteringMinCos);
}

// cos T = -w_i . w_o: the light travels along -w_i and leaves along w_o.
inline double single_scattering_cos_angle(Vec3 w_i, Vec3 w_o) { return -dot(w_i, w_o); }

// L(w_i, w_o) with asymmetry g.
double single_scattering_lobe(Vec3 w_i, Vec3 w_o, double g = 0.0);

// Its directional albedo for c = cos(theta1) in [0, 1]: 1 - c ln(1 + 1/c) at g = 0 (1 at c = 0, 1 - ln 2 at
// c = 1); otherwise the azimuth integral in closed form (a complete elliptic integral) and the polar one by
// Gauss-Legendre panels (relative error below 1e-9 for |g| <= kPhaseAsymmetryMax).
double single_scattering_albedo(double cos_theta1, double g = 0.0);

}  // namespace rb
