// Energy: the directional albedo of all terms is <= 1 for every incidence, and the rough term alone (alpha_sc =
// s^2/4, n -> infinity) matches a brute-force quadrature over the hemisphere of outgoing directions.
#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <tuple>
#include <utility>

#include "integrate/rho_surf.h"
#include "model/embrechts.h"
#include "model/geometry.h"

using namespace rb;

namespace {
// Independent of the slope-space integrator: midpoint rule in (cos theta2, phi) over the whole hemisphere.
double brute_force_albedo(const std::function<double(Vec3, Vec3)>& q, double theta1, int n) {
  const Vec3 w_i = direction_from_angles(theta1, kPi);
  double sum = 0.0;
  for (int a = 0; a < n; ++a) {
    const double mu = (a + 0.5) / n, st = std::sqrt(1 - mu * mu);
    for (int b = 0; b < 2 * n; ++b) {
      const double phi = (b + 0.5) * kPi / n;
      sum += q(w_i, {st * std::cos(phi), st * std::sin(phi), mu}) * mu;
    }
  }
  return sum * (1.0 / n) * (kPi / n);
}
}  // namespace

TEST_CASE("Rough albedo with alpha_sc = s^2/4 and a perfect mirror facet (n -> infinity) matches brute force") {
  for (double s : {0.3, 1.0, 2.5}) {
    SurfaceParams p;
    p.ior = {1e8, 0.0};  // rho_s -> 1 for every facet
    p.s = s;
    const EmbrechtsModel m(p);
    CHECK(m.rough_amplitude() == doctest::Approx(1.0));
    for (double theta_deg : {0.0, 30.0, 60.0, 80.0}) {
      const double theta = deg_to_rad(theta_deg);
      const double slope_space = rough_albedo(m, theta, {1e-9});
      const double brute = brute_force_albedo([&](Vec3 a, Vec3 b) { return m.rough(a, b); }, theta, 1200);
      INFO("s = " << s << ", theta = " << theta_deg);
      CHECK(slope_space == doctest::Approx(brute).epsilon(2e-4));
      CHECK(slope_space <= 1.0);
      CHECK(slope_space > 0.0);
    }
  }
}

TEST_CASE("Directional albedo of all terms together is <= 1 for every incidence angle") {
  // total(theta1) = alpha_s rho_s(theta1) + rough albedo(theta1)            [= rho_surf(theta1)]
  //               + alpha_v (1 - rho_surf(theta1)) 2 int_0^{pi/2} (1 - rho_surf(theta2)) cos sin d(theta2)
  // (the volume term is separable, so its hemisphere integral is one-dimensional).
  for (double s : {0.1, 0.55, 2.0, 20.0, 50.0})
    for (double alpha_s : {0.0, 0.3}) {
      SurfaceParams p;
      p.ior = {1.8, 0.0};
      p.s = s;
      p.alpha_s = alpha_s;  // alpha_sc defaults to (1 - alpha_s) s^2/4: the energy bound is tight
      p.alpha_v = 1.0;
      const EmbrechtsModel m(p);
      const RhoSurfTable rho(m, 1e-6);
      const int n = 2000;
      double diffuse = 0.0;
      for (int k = 0; k < n; ++k) {
        const double t = (k + 0.5) * (0.5 * kPi / n);
        diffuse += 2.0 * (1.0 - rho(t)) * std::cos(t) * std::sin(t) * (0.5 * kPi / n);
      }
      for (double theta_deg = 0.0; theta_deg <= 90.0; theta_deg += 2.5) {
        const double theta = deg_to_rad(theta_deg);
        const double surface = rho(theta);
        const double total = surface + p.alpha_v * (1.0 - surface) * diffuse;
        INFO("s = " << s << ", alpha_s = " << alpha_s << ", theta = " << theta_deg << ", total = " << total);
        CHECK(surface >= 0.0);
        CHECK(surface <= 1.0);
        CHECK(total <= 1.0 + 1e-12);
      }
    }
}

TEST_CASE("Directional albedo of all terms is <= 1 with the rough-diffuse and single-scattering volume lobes") {
  // total(theta1) = rho_surf(theta1) + alpha_v (1 - rho_surf(theta1)) (1/pi) int (1 - rho_surf(theta2)) L cos2 dw2,
  // the lobe integral by the midpoint rule over the hemisphere; t = 1 is the single-scattering lobe alone, g its
  // phase function's asymmetry.
  using Lobe = std::tuple<double, double, double>;  // sigma, t, g
  for (double s : {0.3, 1.0, 5.0})
    for (auto [sigma, t, g] : {Lobe{0.3, 0.0, 0.0}, Lobe{1.0, 0.0, 0.0}, Lobe{0.5, 0.4, 0.0}, Lobe{0.0, 1.0, 0.0},
                               Lobe{0.5, 0.4, 0.8}, Lobe{0.0, 1.0, -0.9}, Lobe{0.0, 1.0, 0.6}}) {
      SurfaceParams p;
      p.ior = {1.6, 0.0};
      p.s = s;
      p.alpha_v = 1.0;
      p.volume = {VolumeLobeType::rough_diffuse, sigma, t, g};
      const EmbrechtsModel m(p);
      const RhoSurfTable rho(m, 1e-6);
      for (double theta_deg : {0.0, 30.0, 60.0, 80.0, 89.0, 90.0}) {
        const Vec3 w_i = direction_from_angles(deg_to_rad(theta_deg), kPi);
        const int n = 300;
        double sum = 0.0;
        for (int a = 0; a < n; ++a) {
          const double mu = (a + 0.5) / n, st = std::sqrt(1 - mu * mu);
          const double rho_o = rho(std::acos(mu));
          for (int b = 0; b < 2 * n; ++b) {
            const double phi = (b + 0.5) * kPi / n;
            sum += m.volume(w_i, {st * std::cos(phi), st * std::sin(phi), mu}, rho(deg_to_rad(theta_deg)), rho_o) * mu;
          }
        }
        const double volume = sum * (1.0 / n) * (kPi / n);
        const double total = rho(deg_to_rad(theta_deg)) + volume;
        INFO("s = " << s << ", sigma = " << sigma << ", t = " << t << ", g = " << g << ", theta = " << theta_deg
                     << ", total = " << total);
        CHECK(volume <= (1.0 - rho(deg_to_rad(theta_deg))) * (1.0 + 1e-3));
        CHECK(total <= 1.0 + 1e-3);
      }
    }
}
