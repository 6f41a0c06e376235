// The vectorised rough-albedo integrand of Gaussian slopes (integrate/rough_albedo_gaussian_kernel.h) against the
// general per-node integrand w(gamma) * EmbrechtsModel::rough_albedo_integrand, node by node, and rough_albedo
// with it against rough_albedo with the general integrand (RoughAlbedoOptions::force_general).
#include <doctest/doctest.h>

#include "test_support.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <tuple>
#include <vector>

#include "integrate/rho_surf.h"
#include "integrate/erfc_vectorisable.h"
#include "integrate/rough_albedo_gaussian_kernel.h"
#include "integrate/vector_exp.h"
#include "model/anisotropic_gaussian_slopes.h"
#include "model/geometry.h"
#include "model/student_t_slopes.h"

using namespace rb;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

EmbrechtsModel make_model(double s_x, double s_y, double orientation, double n, ShadowingCombination c,
                          bool isotropic_class) {
  SurfaceParams p;
  p.ior = {n, 0.0};
  p.shadowing = c;
  p.s = s_x;
  if (isotropic_class) return EmbrechtsModel(p);
  return EmbrechtsModel(p, std::make_shared<AnisotropicGaussianSlopes>(s_x, s_y, orientation));
}

Vec3 incidence(double theta, double phi) {
  const double c = theta == 0.5 * kPi ? 0.0 : std::cos(theta), s = std::sin(theta);
  return {s * std::cos(phi), s * std::sin(phi), c};
}

// The density exponent s_x^2 gamma_u^2 + s_y^2 gamma_v^2.
double exponent(const EmbrechtsModel& model, double gx, double gy) {
  if (const auto* a = dynamic_cast<const AnisotropicGaussianSlopes*>(&model.slopes())) return a->exponent(gx, gy);
  const double s = model.params().s;
  return s * s * (gx * gx + gy * gy);
}

// Largest of |fast - general| / allowed over the slopes g[j] e of one ray; allowed = (1e-13 + conditioning)
// |general| + 1e-300. The conditioning terms are what any two roundings of the same formula differ by: near the
// horizon w_o.z = 2 (w_i.m) m_z - cos1 is a difference with absolute rounding error ~ 2 eps (cos1 + 2 |gamma .
// w_i_xy|) (the rounding of w_i.m |n| = cos1 - gamma . w_i_xy; the integrand is proportional to cos2 there), exp(-e) amplifies the rounding of e by e, the general Fresnel form cancels
// for n -> 1, and eq. (4) amplifies the rounding of K(phi).
double worst_plain = 0.0;
int plain_count = 0;

double worst_ray(const EmbrechtsModel& model, Vec3 w_i, double psi, const std::vector<double>& g, int& nonzero,
                 int& grazing) {
  const auto kernel = gaussian_albedo_kernel(model, w_i);
  REQUIRE(kernel.has_value());
  const double ex = std::cos(psi), ey = std::sin(psi);
  std::vector<double> out(g.size());
  gaussian_albedo_integrand(*kernel, ex, ey, g.data(), g.size(), out.data());
  const Masking m_i = model.slopes().masking(w_i);
  double worst = 0.0;
  for (size_t j = 0; j < g.size(); ++j) {
    const double gx = g[j] * ex, gy = g[j] * ey;
    const double ref = model.slopes().slope_pdf(gx, gy) * model.rough_albedo_integrand(w_i, m_i, gx, gy);
    const double inv_len = 1.0 / std::sqrt(1.0 + gx * gx + gy * gy);
    const Vec3 w_o = reflect(w_i, {-gx * inv_len, -gy * inv_len, inv_len});
    double cond = 1e-13;
    if (w_o.z > 0.0) cond += 8.0 * kEps * (w_i.z + 2.0 * std::abs(gx * w_i.x + gy * w_i.y)) / w_o.z;
    // exp(-e) turns a rounding of the exponent e into a relative error e eps.
    cond += 4.0 * kEps * exponent(model, gx, gy);
    // The general Fresnel form's cancellation for n -> 1 (the kernel's form has none).
    const double c = std::clamp((w_i.z - gx * w_i.x - gy * w_i.y) * inv_len, 0.0, 1.0), nn = model.params().ior.n;
    const double w = std::sqrt((nn - 1.0) * (nn + 1.0) + c * c), big_a = c + w, big_b = nn * nn * c + w;
    const double rs = (c - w) / big_a, rp = (nn * nn * c - w) / big_b;
    if (c > 0.0) cond += 8.0 * kEps * (std::abs(c - w) / big_a + std::abs(nn * nn * c - w) / big_b) / (rs * rs + rp * rp);
    // Eq. (4) is K / (d1 d2) + (1 - K) min_term: a rounding of K (~ eps near K = 1, where cos(phi) is 1 to
    // rounding) is amplified by |min_term - 1 / (d1 d2)| / G, up to cos1 / cos2 or its inverse at grazing.
    if (w_o.z > 0.0 && model.params().shadowing == ShadowingCombination::embrechts_eq4) {
      const Masking m_o = model.slopes().masking({w_o.x, w_o.y, std::min(w_o.z, 1.0)});
      const double d1 = m_i.cos_theta + m_i.cos_lambda, d2 = m_o.cos_theta + m_o.cos_lambda;
      const double prod = 1.0 / (d1 * d2), min_term = 1.0 / std::max(d1 * m_o.cos_theta, d2 * m_i.cos_theta);
      const double k = k_factor_eq4(model_cos_phi(w_i, w_o));
      cond += 8.0 * kEps * std::abs(min_term - prod) / (k * prod + (1.0 - k) * min_term);
    }
    // Whatever else the general form is sensitive to (e.g. the texture-frame components of a grazing w_o, whose
    // masking at c2 -> 0 is its horizontal azimuth's): its spread over 16-ulp perturbations of the slope and of
    // the incidence azimuth (the kernel rotates w_i and gamma into the texture frame, one more rounding).
    double spread = 0.0;
    for (double d : {-16.0 * kEps, 16.0 * kEps}) {
      const double cr = std::cos(d), sr = std::sin(d);
      const Vec3 w_r{cr * w_i.x - sr * w_i.y, sr * w_i.x + cr * w_i.y, w_i.z};
      const Masking m_r = model.slopes().masking(w_r);
      for (const auto& [px, py, wv, mv] : {std::tuple{gx * (1.0 + d), gy, w_i, m_i}, std::tuple{gx, gy * (1.0 + d), w_i, m_i},
                                          std::tuple{gx, gy, w_r, m_r}}) {
        const double v = model.slopes().slope_pdf(px, py) * model.rough_albedo_integrand(wv, mv, px, py);
        spread = std::max(spread, std::abs(v - ref));
      }
    }
    const double allowed = cond * std::abs(ref) + 2.0 * spread + 1e-300;
    if (ref != 0.0) ++nonzero;
    if (w_o.z > 0.0 && w_o.z < 1e-3) ++grazing;
    // Away from the ill-conditioned corners (both directions above 0.6 deg from the horizon, n >= 1.001, density
    // above e^-50, K not rounding from 1) the plain relative difference itself must be <= 1e-13.
    if (ref != 0.0 && w_o.z > 0.01 && w_i.z > 0.01 && model.params().ior.n >= 1.001 && exponent(model, gx, gy) < 50.0) {
      const double plain = std::abs(out[j] - ref) / std::abs(ref);
      worst_plain = std::max(worst_plain, plain);
      ++plain_count;
      CHECK(plain <= 1e-13);
    }
    const double err = std::abs(out[j] - ref) / allowed;
    if (err > worst) {
      worst = err;
      INFO("g " << g[j] << " psi " << psi << " fast " << out[j] << " general " << ref << " w_o.z " << w_o.z);
      CHECK(err <= 1.0);
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("erfc_vectorisable agrees with std::erfc to 2e-15 relative on [0, 26]") {
  // A dense grid (step 1e-5) plus the edges and points next to them; std::erfc is glibc's (< 1 ulp).
  std::vector<double> xs = {0.0, std::numeric_limits<double>::denorm_min(), 1e-300, 1e-17, 1e-8, 0.5, 1.0, 4.0,
                            std::nextafter(26.0, 0.0), 26.0};
  // Under the sanitizers (which look for memory and undefined-behaviour errors, not for accuracy) a step of 1e-4.
  const int per_unit = rbtest::sanitizer_build() ? 10000 : 100000;
  for (int i = 0; i <= 26 * per_unit; ++i) xs.push_back(i / static_cast<double>(per_unit));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 26.0);
  for (int i = 0; i < 100000; ++i) xs.push_back(u(rng));
  double worst = 0.0, worst_x = 0.0, worst_x_erfcx = 0.0;
  for (double x : xs) {
    const double ref = std::erfc(x);
    const double rel = std::abs(erfc_vectorisable(x) - ref) / ref;
    if (rel > worst) {
      worst = rel;
      worst_x = x;
    }
    // erfcx where exp(x^2) is exact enough to compare (x^2 representable: x a multiple of 2^-20 below 26).
    const double xr = std::ldexp(std::round(std::ldexp(x, 20)), -20);
    if (xr <= 5.0) {
      const double ref_x = std::exp(xr * xr) * std::erfc(xr);
      worst_x_erfcx = std::max(worst_x_erfcx, std::abs(erfcx_vectorisable(xr) - ref_x) / ref_x);
    }
  }
  MESSAGE("erfc_vectorisable: max relative difference " << worst << " at x = " << worst_x
                                                        << "; erfcx on [0, 5]: " << worst_x_erfcx);
  CHECK(worst <= 2e-15);
  CHECK(worst_x_erfcx <= 2e-15);
}

TEST_CASE("exp_short_latency and exp_vectorisable are within 2 ulp of std::exp on [-708, 0]") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-708.0, 0.0);
  double worst = 0.0, worst_horner = 0.0;
  const int n = rbtest::sanitizer_build() ? 200000 : 2000000;  // under the sanitizers: a tenth, same range
  for (int i = 0; i < n; ++i) {
    const double x = i % 2 ? u(rng) : -1e-6 * i * (2000000.0 / n);
    const double ref = std::exp(x);
    const double ulp = std::nextafter(ref, 2.0 * ref) - ref;
    worst = std::max(worst, std::abs(exp_short_latency(x) - ref) / ulp);
    worst_horner = std::max(worst_horner, std::abs(exp_vectorisable(x) - ref) / ulp);
  }
  MESSAGE("exp_short_latency: max difference " << worst << " ulp; exp_vectorisable: " << worst_horner << " ulp");
  CHECK(worst <= 2.0);
  CHECK(worst_horner <= 2.0);
}

TEST_CASE("The Gaussian kernel applies exactly where it should") {
  const auto eq4 = ShadowingCombination::embrechts_eq4;
  const Vec3 w_i = incidence(0.5, 0.2);
  CHECK(gaussian_albedo_kernel(make_model(1.0, 1.0, 0.0, 1.5, eq4, true), w_i).has_value());
  CHECK(gaussian_albedo_kernel(make_model(0.7, 2.0, 0.3, 1.5, eq4, false), w_i).has_value());
  CHECK(gaussian_albedo_kernel(make_model(0.7, 2.0, 0.3, 1.5, ShadowingCombination::smith_uncorrelated, false), w_i)
            .has_value());
  CHECK_FALSE(gaussian_albedo_kernel(make_model(0.7, 2.0, 0.3, 1.5, ShadowingCombination::smith_height_correlated,
                                                false),
                                     w_i)
                  .has_value());
  CHECK_FALSE(gaussian_albedo_kernel(make_model(0.7, 2.0, 0.3, 1.0, eq4, false), w_i).has_value());
  SurfaceParams p;
  p.ior = {1.5, 0.1};
  CHECK_FALSE(gaussian_albedo_kernel(EmbrechtsModel(p), w_i).has_value());
  p.ior = {1.5, 0.0};
  CHECK_FALSE(gaussian_albedo_kernel(EmbrechtsModel(p, std::make_shared<StudentTSlopes>(1.0, 3.0)), w_i).has_value());
}

TEST_CASE("The Gaussian kernel equals the general integrand node by node") {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int nonzero = 0, grazing = 0, rays = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 400; ++trial) {
    // Roughness 0.1 .. 50 (log-uniform), anisotropy ratio up to 10, n from 1.000001 to 10.
    const double s_x = 0.1 * std::pow(500.0, u(rng));
    const double ratio = std::pow(10.0, u(rng) * 2.0 - 1.0);
    const double s_y = std::clamp(s_x * ratio, 0.1, 50.0);
    const double n = trial % 7 == 0 ? 1.000001 : 1.0 + std::pow(9.0, u(rng));
    const auto comb = trial % 2 ? ShadowingCombination::smith_uncorrelated : ShadowingCombination::embrechts_eq4;
    const bool iso_class = trial % 5 == 0;
    const EmbrechtsModel model = make_model(s_x, s_y, 2.0 * kPi * u(rng), n, comb, iso_class);
    const double theta_deg = trial % 10 == 0 ? 0.0 : trial % 10 == 1 ? 90.0 : trial % 10 == 2 ? 89.9 : 90.0 * u(rng);
    const Vec3 w_i = incidence(deg_to_rad(theta_deg), 2.0 * kPi * u(rng));
    INFO("s_x " << s_x << " s_y " << s_y << " n " << n << " theta " << theta_deg << " iso " << iso_class
                << " eq4 " << (comb == ShadowingCombination::embrechts_eq4));
    for (int r = 0; r < 6; ++r) {
      const double psi = 2.0 * kPi * u(rng);
      const double ex = std::cos(psi), ey = std::sin(psi);
      // Slopes on the ray: typical ones (scale of the roughness), steep ones (w.m <= 0 or w_o below the horizon),
      // and ones just inside and outside the horizon, g_plus (1 -+ 10^-k) (grazing w_o).
      std::vector<double> g;
      const double scale = 1.0 / std::min(s_x, s_y);
      for (int k = 0; k < 24; ++k) g.push_back(3.0 * scale * u(rng));
      for (int k = 0; k < 6; ++k) g.push_back(20.0 * scale * u(rng));
      g.push_back(0.0);
      const double p = ex * w_i.x + ey * w_i.y, c1 = w_i.z;
      double g_plus = std::numeric_limits<double>::infinity();
      if (p > 0.0) g_plus = c1 / (std::sqrt(p * p + c1 * c1) + p);
      else if (c1 > 0.0) g_plus = (std::sqrt(p * p + c1 * c1) - p) / c1;
      if (std::isfinite(g_plus) && g_plus > 0.0)
        for (int k = 1; k <= 12; ++k) {
          g.push_back(g_plus * (1.0 - std::pow(10.0, -k)));
          g.push_back(g_plus * (1.0 + std::pow(10.0, -k)));
        }
      // The facet that sends w_o to the zenith lies on the ray psi = phi1 + pi.
      worst = std::max(worst, worst_ray(model, w_i, psi, g, nonzero, grazing));
      ++rays;
    }
    if (w_i.z < 1.0) {
      const double phi1 = std::atan2(w_i.y, w_i.x);
      const double g_zenith = std::sqrt(w_i.x * w_i.x + w_i.y * w_i.y) / (1.0 + w_i.z);
      worst = std::max(worst, worst_ray(model, w_i, phi1 + kPi, {g_zenith, g_zenith * (1.0 + 1e-9)}, nonzero, grazing));
    }
  }
  MESSAGE("rays " << rays << ", nonzero nodes " << nonzero << ", grazing (cos2 < 1e-3) " << grazing
                  << ", worst |fast - general| / allowed " << worst << "; plain relative difference over "
                  << plain_count << " well-conditioned nodes: " << worst_plain);
  CHECK(nonzero > 20000);
  CHECK(grazing > 1000);
  CHECK(worst <= 1.0);
}

TEST_CASE("The AVX2 and the portable variant of the kernel agree bit for bit") {
  if (!gaussian_albedo_avx2_available()) {
    MESSAGE("no AVX2 on this processor: nothing to compare");
    return;
  }
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  long compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const double s_x = 0.1 * std::pow(500.0, u(rng)), s_y = 0.1 * std::pow(500.0, u(rng));
    const auto comb = trial % 2 ? ShadowingCombination::smith_uncorrelated : ShadowingCombination::embrechts_eq4;
    const EmbrechtsModel model = make_model(s_x, s_y, 2.0 * kPi * u(rng), 1.0 + 3.0 * u(rng), comb, trial % 5 == 0);
    const Vec3 w_i = incidence(trial % 10 == 1 ? 0.5 * kPi : 0.5 * kPi * u(rng), 2.0 * kPi * u(rng));
    const auto kernel = gaussian_albedo_kernel(model, w_i);
    REQUIRE(kernel.has_value());
    // Odd counts exercise the remainder lanes of both.
    std::vector<double> g(37 + trial % 7);
    for (double& x : g) x = 4.0 * u(rng) / std::min(s_x, s_y);
    const double psi = 2.0 * kPi * u(rng);
    std::vector<double> a(g.size()), b(g.size());
    gaussian_albedo_integrand_portable(*kernel, std::cos(psi), std::sin(psi), g.data(), g.size(), a.data());
    gaussian_albedo_integrand_avx2(*kernel, std::cos(psi), std::sin(psi), g.data(), g.size(), b.data());
    for (size_t j = 0; j < g.size(); ++j) {
      CHECK(std::memcmp(&a[j], &b[j], sizeof(double)) == 0);
      ++compared;
    }
  }
  MESSAGE(compared << " nodes compared");
}

TEST_CASE("rough_albedo with the Gaussian kernel equals the general path to 1e-12") {
  struct Case {
    double s_x, s_y, orientation_deg;
    bool iso_class;
  };
  const Case cases[] = {{1.0, 1.0, 0.0, true},    {0.15, 0.15, 0.0, true}, {8.0, 8.0, 0.0, true},
                        {0.7, 2.0, 20.0, false}, {3.0, 0.3, 35.0, false}, {0.15, 1.5, -50.0, false},
                        {2.0, 2.0, 10.0, false}};
  double worst = 0.0, worst_near_one = 0.0;
  for (const Case& c : cases) {
    for (auto comb : {ShadowingCombination::embrechts_eq4, ShadowingCombination::smith_uncorrelated}) {
      for (double n : {1.5, 1.000001, 4.0}) {
        if (n != 1.5 && comb != ShadowingCombination::embrechts_eq4) continue;
        const EmbrechtsModel model = make_model(c.s_x, c.s_y, deg_to_rad(c.orientation_deg), n, comb, c.iso_class);
        for (double theta_deg : {0.0, 20.0, 55.0, 80.0, 89.0, 89.9, 90.0}) {
          for (double phi_deg : {0.0, 37.0, 101.0}) {
            if (model.slopes().is_isotropic() && phi_deg != 0.0) continue;
            RoughAlbedoOptions fast, general;
            fast.tolerance = general.tolerance = 3e-7;
            general.force_general = true;
            const double theta = deg_to_rad(theta_deg), phi = deg_to_rad(phi_deg);
            const double a = rough_albedo(model, theta, phi, fast), b = rough_albedo(model, theta, phi, general);
            INFO("s_x " << c.s_x << " s_y " << c.s_y << " n " << n << " theta " << theta_deg << " phi " << phi_deg);
            CHECK(b > 0.0);
            // n = 1.000001: the general Fresnel form is itself only good to ~ eps 2 c^2 / (n^2 - 1) ~ 1e-10 per
            // node (c - n cos_t cancels); the kernel's form does not cancel.
            const bool near_one = n < 1.001;
            CHECK(std::abs(a - b) <= (near_one ? 1e-9 : 1e-12) * b);
            (near_one ? worst_near_one : worst) = std::max(near_one ? worst_near_one : worst, std::abs(a - b) / b);
          }
        }
      }
    }
  }
  MESSAGE("worst relative difference fast / general: " << worst << " (n = 1.000001: " << worst_near_one << ")");
}

TEST_CASE("The 2D rho_surf table is the same with the Gaussian kernel (anisotropic, s_x = 0.7, s_y = 2)") {
  // The table's adaptive choices (panels, azimuth count) follow values that agree to rounding, so the tables agree
  // to far below their tolerance; compare at a few directions.
  SurfaceParams p;
  p.ior = {1.5, 0.0};
  const EmbrechtsModel model(p, std::make_shared<AnisotropicGaussianSlopes>(0.7, 2.0, deg_to_rad(20.0)));
  RoughAlbedoOptions general;
  general.tolerance = 3e-7;
  general.force_general = true;
  const RhoSurfTable table(model, 1e-6);
  for (double theta_deg : {10.0, 70.0, 88.0})
    for (double phi_deg : {5.0, 60.0}) {
      const double theta = deg_to_rad(theta_deg), phi = deg_to_rad(phi_deg);
      const double direct = rough_albedo(model, theta, phi, general);
      CHECK(std::abs(table(theta, phi) - table(theta) + table.rough(theta) - direct) <= 1e-6 * std::max(direct, 1e-3));
    }
}
