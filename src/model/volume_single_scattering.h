#pragma once
// The angular shape of light scattered once inside a turbid layer: the Lommel-Seeliger BRDF of a semi-infinite
// medium of isotropic single scatterers, (omega / 4 pi) / (cos1 + cos2), as a lobe of the volume term,
//   L(w_i, w_o) = 1 / (2 (cos1 + cos2)),
// scaled so that its directional albedo reaches 1 (at grazing incidence) and no more. Beside the
// Lambertian term of eq. (1) (light scattered many times) it brightens the volume term where the light or the
// observer is grazing: the path through the lit and seen layer is longest there. Contract: reciprocal; > 0;
// directional albedo (1/pi) int L cos2 dw2 = 1 - cos1 ln(1 + 1/cos1) (single_scattering_albedo) <= 1, with
// equality only at grazing incidence, so a volume term with this lobe keeps the energy the surface terms leave, as
// eq. (1)'s does. cos1 + cos2 is floored at kSingleScatteringMinCos (both directions grazing), which keeps L finite
// and can only lower the albedo. Derivation: docs/volume.md, "Single scattering".
#include "model/vec3.h"

namespace rb {

inline constexpr double kSingleScatteringMinCos = 1e-6;

// L(w_i, w_o) for unit directions in the upper hemisphere.
inline double single_scattering_lobe(Vec3 w_i, Vec3 w_o) {
  const double sum = w_i.z + w_o.z;
  return 0.5 / (sum > kSingleScatteringMinCos ? sum : kSingleScatteringMinCos);
}

// Its directional albedo 1 - c ln(1 + 1/c) for c = cos(theta1) in [0, 1] (1 at c = 0, 1 - ln 2 at c = 1).
double single_scattering_albedo(double cos_theta1);

}  // namespace rb
