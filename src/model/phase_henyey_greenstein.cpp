#include "model/phase_henyey_greenstein.h"

#include <algorithm>
#include <cmath>

namespace rb {

namespace {

// 1 + g^2 - 2 g cos T >= (1 - |g|)^2 > 0.
double hg_denominator(double cos_scatter, double g) {
  const double c = std::clamp(cos_scatter, -1.0, 1.0);
  return 1.0 + g * g - 2.0 * g * c;
}

}  // namespace

double phase_henyey_greenstein(double cos_scatter, double g) {
  if (g == 0.0) return 1.0;
  const double d = hg_denominator(cos_scatter, g);
  return (1.0 - g * g) / (d * std::sqrt(d));
}

double phase_henyey_greenstein_dg(double cos_scatter, double g) {
  const double c = std::clamp(cos_scatter, -1.0, 1.0), d = hg_denominator(c, g);
  // d/dg [(1 - g^2) d^(-3/2)] = -2 g d^(-3/2) - (3/2)(1 - g^2) d^(-5/2) (2 g - 2 c).
  return (-2.0 * g * d - 3.0 * (1.0 - g * g) * (g - c)) / (d * d * std::sqrt(d));
}

}  // namespace rb
