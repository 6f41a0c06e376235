#include "model/volume_single_scattering.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "model/geometry.h"
#include "model/phase_henyey_greenstein.h"
#include "model/polynomial_rules.h"

namespace rb {

double single_scattering_lobe(Vec3 w_i, Vec3 w_o, double g) {
  // The phase factor is exactly 1 at g = 0, so that lobe is the isotropic one bit for bit.
  return phase_henyey_greenstein(single_scattering_cos_angle(w_i, w_o), g) * single_scattering_isotropic(w_i, w_o);
}

namespace {

// (1/2pi) int_0^2pi P dphi at (mu0, mu): cos T = -mu0 mu - s0 s cos(phi), so 1 + g^2 - 2 g cos T = a + c cos(phi)
// with a = 1 + g^2 + 2 g mu0 mu, c = 2 g s0 s, and int_0^2pi (a - |c| cos phi)^(-3/2) dphi
// = 4 E(k) / ((a - |c|) sqrt(a + |c|)), k^2 = 2 |c| / (a + |c|) (a - |c| >= (1 - |g|)^2 > 0).
double azimuth_mean_phase(double mu0, double mu, double g) {
  const double s0 = std::sqrt(std::max(0.0, 1.0 - mu0 * mu0)), s = std::sqrt(std::max(0.0, 1.0 - mu * mu));
  const double a = 1.0 + g * g + 2.0 * g * mu0 * mu, c = std::abs(2.0 * g * s0 * s);
  const double k = std::sqrt(std::min(1.0, 2.0 * c / (a + c)));
  return (1.0 - g * g) * 4.0 * std::comp_ellint_2(k) / ((a - c) * std::sqrt(a + c)) / (2.0 * kPi);
}

// The polar panels: graded towards mu = 0 (the forward peak at grazing and mu / (mu0 + mu)) and around mu0 (the
// backward peak, w_o = w_i).
std::vector<double> polar_breaks(double mu0) {
  std::vector<double> b{0.0, 1e-4, 1e-3, 3e-3, 0.01, 0.03, 0.06, 0.1, 0.2, 0.35, 0.5, 0.7, 1.0};
  for (double d : {-0.08, -0.02, -0.005, 0.0, 0.005, 0.02, 0.08})
    if (mu0 + d > 0.0 && mu0 + d < 1.0) b.push_back(mu0 + d);
  std::sort(b.begin(), b.end());
  b.erase(std::unique(b.begin(), b.end()), b.end());
  return b;
}

}  // namespace

double single_scattering_albedo(double cos_theta1, double g) {
  const double c = std::clamp(cos_theta1, 0.0, 1.0);
  if (g == 0.0) {
    if (c == 0.0) return 1.0;
    // (1/pi) int 1/(2 (c + mu)) mu dw = int_0^1 mu / (c + mu) dmu = 1 - c ln(1 + 1/c); log1p keeps it exact for
    // large 1/c, and c ln(1 + 1/c) -> 0 as c -> 0.
    return 1.0 - c * std::log1p(1.0 / c);
  }
  // (1/pi) int L cos2 dw2 = int_0^1 mu / (c + mu) (1/2pi) int_0^2pi P dphi dmu.
  const QuadratureRule& rule = gauss_legendre(24);
  const std::vector<double> b = polar_breaks(c);
  double sum = 0.0;
  for (std::size_t p = 0; p + 1 < b.size(); ++p) {
    const double mid = 0.5 * (b[p] + b[p + 1]), half = 0.5 * (b[p + 1] - b[p]);
    for (std::size_t q = 0; q < rule.nodes.size(); ++q) {
      const double mu = mid + half * rule.nodes[q];
      sum += half * rule.weights[q] * mu / std::max(c + mu, kSingleScatteringMinCos) * azimuth_mean_phase(c, mu, g);
    }
  }
  return sum;
}

}  // namespace rb
