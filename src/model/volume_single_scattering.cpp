#include "model/volume_single_scattering.h"

#include <algorithm>
#include <cmath>

namespace rb {

double single_scattering_albedo(double cos_theta1) {
  const double c = std::clamp(cos_theta1, 0.0, 1.0);
  if (c == 0.0) return 1.0;
  // (1/pi) int 1/(2 (c + mu)) mu dw = int_0^1 mu / (c + mu) dmu = 1 - c ln(1 + 1/c); log1p keeps it exact for
  // large 1/c, and c ln(1 + 1/c) -> 0 as c -> 0.
  return 1.0 - c * std::log1p(1.0 / c);
}

}  // namespace rb
