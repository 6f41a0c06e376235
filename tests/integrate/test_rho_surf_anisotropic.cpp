// rho_surf(theta, phi) of anisotropic Gaussian slopes: the direct integral converges (the kinks of min(C1, C2)
// are placed exactly, so a higher radial order changes nothing), and the 2D cache (RhoSurfTable) meets its
// tolerance against direct adaptive integration at 1e-10 at random directions, grazing ones included, for
// moderate and strong (s_x / s_y = 10) anisotropy, rotated texture axes and a tighter tolerance.
#include <doctest/doctest.h>

#include "test_support.h"

#include <cmath>
#include <memory>
#include <random>
#include <tuple>
#include <vector>

#include "integrate/rho_surf.h"
#include "model/anisotropic_gaussian_slopes.h"
#include "model/geometry.h"

using namespace rb;

namespace {

EmbrechtsModel anisotropic_model(double s_x, double s_y, double orientation_deg) {
  SurfaceParams p;
  p.ior = {1.5, 0.0};
  p.alpha_v = 0.3;
  return EmbrechtsModel(p, std::make_shared<AnisotropicGaussianSlopes>(s_x, s_y, deg_to_rad(orientation_deg)));
}

double direct_rough(const EmbrechtsModel& m, double theta, double phi) {
  RoughAlbedoOptions ref;
  ref.tolerance = 1e-10;
  ref.psi_order = -1;
  return rough_albedo(m, theta, phi, ref);
}

// Largest |cache - direct| / max(rho_surf, 1e-3) over n random directions (theta uniform in cos^2, i.e. denser
// towards grazing) plus theta = 90 deg and 89.9 deg.
double worst_cache_error(const EmbrechtsModel& m, const RhoSurfTable& table, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0.0;
  for (int k = 0; k < n + 4; ++k) {
    double theta = std::acos(std::sqrt(u(rng)));
    const double phi = 2.0 * kPi * u(rng);
    if (k >= n) theta = (k - n) % 2 ? 0.5 * kPi : deg_to_rad(89.9);
    const double direct = direct_rough(m, theta, phi);
    const double cached = table(theta, phi) - (table(theta) - table.rough(theta));  // rough part
    const double rho = table(theta, phi);
    worst = std::max(worst, std::abs(cached - direct) / std::max(rho, 1e-3));
  }
  return worst;
}

}  // namespace

TEST_CASE("The anisotropic rough albedo converges: radial order 12 and 20 agree, fixed and adaptive azimuth rules too") {
  // Under the sanitizers (10x slower; they look for memory and undefined-behaviour errors, which the first surface
  // exercises as well as all three) only the first surface.
  const std::vector<std::tuple<double, double, double>> surfaces = {{0.7, 2.0, 0.0}, {3.0, 0.3, 35.0}, {0.15, 1.5, 0.0}};
  for (auto [sx, sy, phi0] : std::vector(surfaces.begin(), surfaces.begin() + (rbtest::sanitizer_build() ? 1 : 3))) {
    const EmbrechtsModel m = anisotropic_model(sx, sy, phi0);
    for (double theta_deg : {30.0, 60.0, 85.0, 89.5}) {
      for (double phi_deg : {0.0, 22.5, 47.0, 90.0, 133.0}) {
        RoughAlbedoOptions lo, hi;
        lo.tolerance = hi.tolerance = 1e-10;
        lo.psi_order = hi.psi_order = -1;
        lo.radial_order = 12;
        hi.radial_order = 20;
        const double a = rough_albedo(m, deg_to_rad(theta_deg), deg_to_rad(phi_deg), lo);
        const double b = rough_albedo(m, deg_to_rad(theta_deg), deg_to_rad(phi_deg), hi);
        INFO("s_x " << sx << " s_y " << sy << " theta " << theta_deg << " phi " << phi_deg);
        CHECK(std::abs(a - b) <= 1e-9 * b);
        // The default rule at tolerance 1e-6 is within it.
        const double d = rough_albedo(m, deg_to_rad(theta_deg), deg_to_rad(phi_deg), RoughAlbedoOptions{1e-6});
        CHECK(std::abs(d - b) <= 1e-6 * b);
      }
    }
  }
}

TEST_CASE("The anisotropic rho_surf cache meets its tolerance (s_x = 0.7, s_y = 2, orientation 20 deg)") {
  const EmbrechtsModel m = anisotropic_model(0.7, 2.0, 20.0);
  const double tol = rbtest::sanitizer_build() ? 1e-5 : 1e-6;  // under the sanitizers: fewer panels, same checks
  const RhoSurfTable table(m, tol);
  INFO("azimuths " << table.azimuth_count() << ", evaluations " << table.evaluations() << ", azimuth error "
                   << table.azimuth_error());
  CHECK(table.azimuth_error() <= 0.5 * tol);
  CHECK(worst_cache_error(m, table, 40, 1) <= tol);
  // Symmetries the cache must respect: period pi and the mirror about the texture axis.
  for (double theta : {0.4, 1.2, 1.55}) {
    const double a = deg_to_rad(20.0 + 33.0), b = deg_to_rad(20.0 - 33.0);
    CHECK(table(theta, a) == doctest::Approx(table(theta, b)).epsilon(1e-12));
    CHECK(table(theta, a) == doctest::Approx(table(theta, a + kPi)).epsilon(1e-12));
  }
}

TEST_CASE("The anisotropic rho_surf cache meets its tolerance for s_x / s_y = 10, rotated by 35 deg") {
  const EmbrechtsModel m = anisotropic_model(3.0, 0.3, 35.0);
  // Under the sanitizers (10x slower) the same check at a looser tolerance: a table with fewer panels.
  const double tol = rbtest::sanitizer_build() ? 1e-5 : 1e-6;
  const RhoSurfTable table(m, tol);
  INFO("azimuths " << table.azimuth_count() << ", evaluations " << table.evaluations() << ", azimuth error "
                   << table.azimuth_error());
  CHECK(table.azimuth_error() <= 0.5 * tol);
  CHECK(worst_cache_error(m, table, 30, 2) <= tol);
}

TEST_CASE("The anisotropic rho_surf cache meets a tighter tolerance (1e-7)") {
  // Not under the sanitizers: it runs the code of the cases above with more panels, and took two minutes there
  // (measured: the three cases above 13 s in all).
  if (rbtest::sanitizer_build()) return;
  const EmbrechtsModel m = anisotropic_model(0.7, 2.0, -50.0);
  const double tol = 1e-7;
  const RhoSurfTable table(m, tol);
  INFO("azimuths " << table.azimuth_count() << ", evaluations " << table.evaluations() << ", azimuth error "
                   << table.azimuth_error());
  CHECK(table.azimuth_error() <= 0.5 * tol);
  CHECK(worst_cache_error(m, table, 30, 3) <= tol);
}
