// Slope distributions behind rb::SlopeDistribution: every distribution against independent truth (brute-force
// quadrature in slope space and on the hemisphere, closed forms, limits, invariants).
#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "integrate/quadrature.h"
#include "integrate/rho_surf.h"
#include "model/anisotropic_gaussian_slopes.h"
#include "model/embrechts.h"
#include "model/gaussian_slopes.h"
#include "model/geometry.h"
#include "model/mixture_slopes.h"
#include "model/smith_lambda_table.h"
#include "model/student_t_slopes.h"
#include "model/tabulated_slopes.h"

#include "sample_densities.h"

using namespace rb;

namespace {

using DistPtr = std::shared_ptr<const SlopeDistribution>;

std::shared_ptr<const TabulatedSlopes> make_tabulated() { return rbtest::shouldered_tabulated_density(); }

struct Named {
  std::string label;
  DistPtr d;
};

std::vector<Named> all_distributions() {
  return {
      {"gaussian s=0.8", std::make_shared<GaussianSlopes>(0.8)},
      {"anisotropic 0.6/1.7 @30deg", std::make_shared<AnisotropicGaussianSlopes>(0.6, 1.7, deg_to_rad(30.0))},
      {"student_t shape 2 (GGX)", std::make_shared<StudentTSlopes>(0.9, 2.0)},
      {"student_t shape 3.5", std::make_shared<StudentTSlopes>(1.3, 3.5)},
      {"mixture coarse+micro", std::make_shared<MixtureSlopes>(
                                   std::vector<double>{0.7, 0.3},
                                   std::vector<DistPtr>{std::make_shared<GaussianSlopes>(0.5),
                                                        std::make_shared<GaussianSlopes>(3.0)})},
      {"mixture with anisotropic", std::make_shared<MixtureSlopes>(
                                       std::vector<double>{2.0, 1.0},
                                       std::vector<DistPtr>{std::make_shared<AnisotropicGaussianSlopes>(1.0, 2.5, 0.4),
                                                            std::make_shared<StudentTSlopes>(2.0, 3.0)})},
      {"tabulated", make_tabulated()},
  };
}

// Integral over the slope plane of f(gamma) w(gamma) d^2 gamma in polar coordinates (r, psi); `psi_kinks(r)`
// returns azimuths where f is not smooth. Radial pieces: the distribution's breaks, a geometric ladder, up to
// slope_cap(1e-15); 24-point Gauss-Legendre everywhere.
double slope_integral(const SlopeDistribution& d, const std::function<double(double, double)>& f,
                      const std::function<std::vector<double>(double)>& psi_kinks, double r_kink = 0.0) {
  const QuadratureRule& gl = gauss_legendre(24);
  const double cap = d.slope_cap(1e-15);
  std::vector<double> br = {0.0, cap};
  if (r_kink > 0.0 && r_kink < cap) br.push_back(r_kink);  // where the psi-kinks appear
  d.radial_breaks(cap, br);
  for (double g = d.slope_scale() / 64.0; g < cap; g *= 2.0) br.push_back(g);
  for (double g = d.slope_scale() / 4.0; g < 4.0 * d.slope_scale() && g < cap; g += d.slope_scale() / 4.0) br.push_back(g);
  std::sort(br.begin(), br.end());
  double total = 0.0;
  for (size_t k = 0; k + 1 < br.size(); ++k) {
    const double a = br[k], b = br[k + 1];
    if (b <= a) continue;
    for (size_t i = 0; i < gl.nodes.size(); ++i) {
      const double r = 0.5 * (a + b) + 0.5 * (b - a) * gl.nodes[i];
      std::vector<double> ps;
      for (int m = 0; m <= 16; ++m) ps.push_back(2.0 * kPi * m / 16.0);  // oriented densities vary in psi
      for (double p : psi_kinks(r)) ps.push_back(std::fmod(p + 4.0 * kPi, 2.0 * kPi));
      std::sort(ps.begin(), ps.end());
      double inner = 0.0;
      for (size_t m = 0; m + 1 < ps.size(); ++m) {
        const double pa = ps[m], pb = ps[m + 1];
        for (size_t j = 0; j < gl.nodes.size(); ++j) {
          const double psi = 0.5 * (pa + pb) + 0.5 * (pb - pa) * gl.nodes[j];
          const double gx = r * std::cos(psi), gy = r * std::sin(psi);
          inner += 0.5 * (pb - pa) * gl.weights[j] * f(gx, gy) * d.slope_pdf(gx, gy);
        }
      }
      total += 0.5 * (b - a) * gl.weights[i] * inner * r;
    }
  }
  return total;
}

std::vector<double> no_kinks(double) { return {}; }

// Eq. (3) written out independently: Lambda(a) = exp(-a^2) / (2 a sqrt(pi)) - erfc(a) / 2.
double lambda_eq3(double s, double theta) {
  const double a = s / std::tan(theta);
  return std::exp(-a * a) / (2.0 * a * std::sqrt(kPi)) - 0.5 * std::erfc(a);
}

}  // namespace

TEST_CASE("every distribution integrates to 1 over the slope plane") {
  for (const auto& [label, d] : all_distributions()) {
    CAPTURE(label);
    CHECK(slope_integral(*d, [](double, double) { return 1.0; }, no_kinks) == doctest::Approx(1.0).epsilon(1e-9));
  }
}

TEST_CASE("integral of D(m) cos(alpha) over the hemisphere is 1 (normal_pdf, in polar angles of m)") {
  const QuadratureRule& gl = gauss_legendre(30);
  for (const auto& [label, d] : all_distributions()) {
    CAPTURE(label);
    // Polar angle pieces graded towards 0 and pi/2; the tabulated support ends at atan(r_max).
    std::vector<double> br = {0.0, 0.5 * kPi, std::atan(4.0)};
    for (int k = 1; k <= 40; ++k) {
      br.push_back(0.5 * kPi * (1.0 - std::ldexp(1.0, -k)));
      br.push_back(0.5 * kPi * std::ldexp(1.0, -k));
    }
    std::sort(br.begin(), br.end());
    double total = 0.0;
    const int n_phi = 96;  // periodic trapezoid: spectrally accurate for the smooth azimuthal dependence
    for (size_t k = 0; k + 1 < br.size(); ++k) {
      const double a = br[k], b = br[k + 1];
      for (size_t i = 0; i < gl.nodes.size(); ++i) {
        const double al = 0.5 * (a + b) + 0.5 * (b - a) * gl.nodes[i];
        double ring = 0.0;
        for (int j = 0; j < n_phi; ++j) ring += d->normal_pdf(direction_from_angles(al, 2.0 * kPi * j / n_phi));
        total += 0.5 * (b - a) * gl.weights[i] * ring * (2.0 * kPi / n_phi) * std::cos(al) * std::sin(al);
      }
    }
    // The tabulated density is C^1 at its samples, which are not break points here: algebraic convergence.
    CAPTURE(total - 1.0);
    CHECK(total == doctest::Approx(1.0).epsilon(label == "tabulated" ? 1e-6 : 1e-8));
  }
}

TEST_CASE("projected-area identity: integral max(0, w.m) D(m) dm = cos(theta) (1 + Lambda(w))") {
  for (const auto& [label, d] : all_distributions()) {
    for (double theta_deg : {0.0, 20.0, 45.0, 70.0, 85.0, 89.9, 90.0}) {
      for (double phi_deg : {0.0, 37.0, 90.0}) {
        CAPTURE(label);
        CAPTURE(theta_deg);
        CAPTURE(phi_deg);
        const double th = deg_to_rad(theta_deg), ph = deg_to_rad(phi_deg);
        const Vec3 w{theta_deg == 90.0 ? std::cos(ph) : std::sin(th) * std::cos(ph),
                     theta_deg == 90.0 ? std::sin(ph) : std::sin(th) * std::sin(ph), theta_deg == 90.0 ? 0.0 : std::cos(th)};
        const double b = std::hypot(w.x, w.y);
        // (w.m) / cos(alpha) = w.z - gamma . w_xy, in slope space dm D cos(alpha) = w d^2 gamma.
        const double lhs = slope_integral(
            *d, [&](double gx, double gy) { return std::max(0.0, w.z - (gx * w.x + gy * w.y)); },
            [&](double r) -> std::vector<double> {
              if (b == 0.0 || r * b <= w.z) return {};
              const double c = std::acos(w.z / (r * b)), pw = std::atan2(w.y, w.x);
              return {pw - c, pw + c};
            },
            b > 0.0 ? w.z / b : 0.0);
        const Masking m = d->masking(w);
        CHECK(lhs == doctest::Approx(m.cos_theta + m.cos_lambda).epsilon(2e-8));
      }
    }
  }
}

TEST_CASE("C(theta) of the Gaussian is eq. (3), also through the anisotropic class and the numeric Lambda") {
  const double s = 0.7;
  GaussianSlopes g(s);
  AnisotropicGaussianSlopes a(s, s, 1.1);
  const double cap = 12.0 / s;
  std::vector<double> nodes;
  for (int j = 0; j <= 120; ++j) nodes.push_back(cap * j / 120.0);
  for (double deg : {5.0, 30.0, 60.0, 80.0, 89.0}) {
    CAPTURE(deg);
    const double th = deg_to_rad(deg);
    const double c_eq3 = 1.0 / (1.0 + lambda_eq3(s, th));
    CHECK(g.masking({std::sin(th), 0.0, std::cos(th)}).shadowing() == doctest::Approx(c_eq3).epsilon(1e-13));
    CHECK(a.masking(direction_from_angles(th, 0.3)).shadowing() == doctest::Approx(c_eq3).epsilon(1e-13));
    // (T-radial) with the Gaussian radial density.
    const double mu = 1.0 / std::tan(th);
    const double t = smith_tail_from_radial([&](double r) { return g.slope_pdf(r, 0.0); }, nodes, mu);
    CHECK(t / mu == doctest::Approx(lambda_eq3(s, th)).epsilon(1e-11));
  }
}

TEST_CASE("anisotropic Gaussian with s_x = s_y is the isotropic Gaussian (q and Lambda to 1e-12)") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (double s : {0.3, 1.0, 4.0}) {
    SurfaceParams p;
    p.s = s;
    const EmbrechtsModel iso(p);
    for (double orient : {0.0, 0.7, 2.0}) {
      const EmbrechtsModel an(p, std::make_shared<AnisotropicGaussianSlopes>(s, s, orient));
      CHECK(an.alpha_sc() == doctest::Approx(iso.alpha_sc()).epsilon(1e-15));
      for (int k = 0; k < 200; ++k) {
        const Vec3 wi = direction_from_angles(0.5 * kPi * u(rng), 2 * kPi * u(rng));
        const Vec3 wo = direction_from_angles(0.5 * kPi * u(rng), 2 * kPi * u(rng));
        const double qi = iso.rough(wi, wo), qa = an.rough(wi, wo);
        CHECK(std::abs(qa - qi) <= 1e-12 * qi);
        const double li = iso.slopes().lambda(wi), la = an.slopes().lambda(wi);
        CHECK(std::abs(la - li) <= 1e-12 * li + 1e-300);
      }
    }
  }
}

TEST_CASE("Student-t: shape 2 is GGX of width 1/s; numeric Lambda matches the closed form; table error") {
  const double s = 1.4, al = 1.0 / s;
  StudentTSlopes t(s, 2.0);
  REQUIRE(t.lambda_is_closed_form());
  for (double deg : {0.0, 10.0, 40.0, 70.0, 85.0, 89.99, 90.0}) {
    CAPTURE(deg);
    const double th = deg_to_rad(deg);
    const double tn = std::tan(th), c = std::cos(th);
    // GGX normal distribution and Lambda = (-1 + sqrt(1 + alpha^2 tan^2)) / 2.
    if (deg < 90.0) {
      const double d_ggx = al * al / (kPi * std::pow(c, 4) * std::pow(al * al + tn * tn, 2));
      CHECK(t.normal_pdf(direction_from_angles(th, 0.4)) == doctest::Approx(d_ggx).epsilon(1e-13));
      const double l_ggx = 0.5 * (-1.0 + std::sqrt(1.0 + al * al * tn * tn));
      CHECK(t.masking({std::sin(th), 0, c}).cos_lambda == doctest::Approx(c * l_ggx).epsilon(1e-12));
    }
    CHECK(t.cos_lambda_by_quadrature(th) == doctest::Approx(t.masking({std::sin(th), 0, c}).cos_lambda).epsilon(1e-11));
  }
  // Heavy (shape 1.7) and light (shape 6) tails: the table against its own quadrature at off-node angles.
  for (double shape : {1.7, 6.0}) {
    StudentTSlopes h(0.8, shape);
    for (int k = 1; k < 50; ++k) {
      const double th = 0.5 * kPi * (k + 0.37) / 51.0;
      CHECK(h.masking({std::sin(th), 0, std::cos(th)}).cos_lambda ==
            doctest::Approx(h.cos_lambda_by_quadrature(th)).epsilon(1e-11));
    }
  }
}

TEST_CASE("Student-t tends to the Gaussian as shape -> infinity") {
  const double s = 0.9;
  SurfaceParams p;
  p.s = s;
  const EmbrechtsModel gauss(p);
  double prev = 1e300;
  double moderate = 0.0;  // the largest shape, directions up to 60 deg (the far tail converges non-uniformly)
  for (double shape : {30.0, 300.0, 3000.0}) {
    const EmbrechtsModel st(p, std::make_shared<StudentTSlopes>(s, shape));
    double worst = 0.0;
    moderate = 0.0;
    for (double t1 : {10.0, 45.0, 80.0})
      for (double t2 : {0.0, 30.0, 60.0, 85.0})
        for (double ph : {0.0, 90.0, 180.0}) {
          const auto d = directions_from_model_angles(deg_to_rad(t1), deg_to_rad(t2), deg_to_rad(ph));
          const double qg = gauss.rough(d.w_i, d.w_o);
          worst = std::max(worst, std::abs(st.rough(d.w_i, d.w_o) - qg) / qg);
          const double lg = gauss.slopes().lambda(d.w_i);
          worst = std::max(worst, std::abs(st.slopes().lambda(d.w_i) - lg) / lg);
          if (t1 <= 60.0 && t2 <= 60.0) moderate = std::max(moderate, std::abs(st.rough(d.w_i, d.w_o) - qg) / qg);
        }
    CAPTURE(shape);
    CHECK(worst < 0.6 * prev);  // converges (error ~ 1/shape)
    prev = worst;
  }
  CHECK(moderate < 1e-3);
}

TEST_CASE("tabulated: normalised, and densely sampled Gaussian samples reproduce the Gaussian") {
  const double s = 1.2;
  std::vector<double> r, w;
  for (int j = 0; j <= 400; ++j) {
    r.push_back(0.02 * j);
    w.push_back(std::exp(-s * s * r.back() * r.back()));  // unnormalised
  }
  TabulatedSlopes t(r, w);
  GaussianSlopes g(s);
  CHECK(t.normalisation() == doctest::Approx(s * s / kPi).epsilon(1e-6));
  CHECK(t.energy_consistent_alpha_sc() == doctest::Approx(g.energy_consistent_alpha_sc()).epsilon(1e-6));
  for (double deg : {10.0, 40.0, 70.0, 88.0, 90.0}) {
    CAPTURE(deg);
    const double th = deg_to_rad(deg);
    const Vec3 v{std::sin(th), 0.0, deg == 90.0 ? 0.0 : std::cos(th)};
    CHECK(t.masking(v).cos_lambda == doctest::Approx(g.masking(v).cos_lambda).epsilon(1e-6));
    CHECK(t.masking(v).cos_lambda == doctest::Approx(t.cos_lambda_by_quadrature(th)).epsilon(1e-10));
    if (deg < 80.0) CHECK(t.normal_pdf(direction_from_angles(th, 1.0)) == doctest::Approx(g.normal_pdf(direction_from_angles(th, 1.0))).epsilon(1e-5));
  }
  CHECK(TabulatedSlopes::validate({0.0, 1.0}, {1.0}) != "");
  CHECK(TabulatedSlopes::validate({0.1, 1.0}, {1.0, 0.0}) != "");
  CHECK(TabulatedSlopes::validate({0.0, 1.0, 0.5}, {1.0, 1.0, 0.0}) != "");
  CHECK(TabulatedSlopes::validate({0.0, 1.0}, {0.0, 1.0}) != "");
  CHECK(TabulatedSlopes::validate({0.0, 1.0}, {1.0, 0.0}) == "");
}

TEST_CASE("mixture: Lambda from the mixture's own marginal; G1 is not the mixture of the G1s") {
  auto a = std::make_shared<GaussianSlopes>(0.5);
  auto b = std::make_shared<GaussianSlopes>(3.0);
  MixtureSlopes mix({3.0, 1.0}, {a, b});
  CHECK(mix.weights()[0] == doctest::Approx(0.75));
  std::vector<double> nodes;
  for (int j = 0; j <= 400; ++j) nodes.push_back(30.0 * j / 400.0);
  for (double deg : {20.0, 50.0, 75.0, 88.0}) {
    CAPTURE(deg);
    const double th = deg_to_rad(deg), mu = 1.0 / std::tan(th);
    const Vec3 v{std::sin(th), 0.0, std::cos(th)};
    // Smith's Lambda of the mixture's radial density, by (T-radial).
    const double lam = smith_tail_from_radial([&](double r) { return mix.slope_pdf(r, 0.0); }, nodes, mu) / mu;
    CHECK(mix.lambda(v) == doctest::Approx(lam).epsilon(1e-10));
    const double g1_mix = 1.0 / (1.0 + mix.lambda(v));
    const double g1_avg = 0.75 / (1.0 + a->lambda(v)) + 0.25 / (1.0 + b->lambda(v));
    if (deg >= 50.0) CHECK(std::abs(g1_mix - g1_avg) > 1e-3);
  }
  CHECK(mix.energy_consistent_alpha_sc() == doctest::Approx(0.75 * 0.25 * 0.25 + 0.25 * 0.25 * 9.0));
}

TEST_CASE("reciprocity and energy of the rough term for every distribution") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const auto& [label, d] : all_distributions()) {
    CAPTURE(label);
    for (auto comb : {ShadowingCombination::embrechts_eq4, ShadowingCombination::smith_uncorrelated,
                      ShadowingCombination::smith_height_correlated}) {
      SurfaceParams p;
      p.ior = {1.5, 0.0};
      p.shadowing = comb;
      const EmbrechtsModel m(p, d);
      for (int k = 0; k < 300; ++k) {
        const Vec3 wi = direction_from_angles(0.5 * kPi * u(rng), 2 * kPi * u(rng));
        const Vec3 wo = direction_from_angles(0.5 * kPi * u(rng), 2 * kPi * u(rng));
        const double a = m.rough(wi, wo), b = m.rough(wo, wi);
        CHECK(std::abs(a - b) <= 1e-12 * std::max(a, b));
      }
    }
    // Energy with a facet reflectance close to 1 (a good conductor) and alpha_sc = alpha_sc_ref.
    SurfaceParams p;
    p.ior = {0.2, 8.0};
    p.ior.n = 1.0;
    p.ior.k = 40.0;
    const EmbrechtsModel m(p, d);
    RoughAlbedoOptions opt;
    opt.tolerance = 1e-6;
    for (int k = 0; k < 6; ++k) {
      const double th = 0.5 * kPi * u(rng), ph = 2 * kPi * u(rng);
      const double albedo = rough_albedo(m, th, ph, opt);
      CAPTURE(th);
      CHECK(albedo > 0.0);
      CHECK(albedo <= 1.0 + 1e-9);
    }
  }
}

TEST_CASE("rough albedo of an anisotropic surface: slope-space rule over 2 pi against a hemisphere brute force") {
  SurfaceParams p;
  p.ior = {1.5, 0.0};
  const EmbrechtsModel m(p, std::make_shared<AnisotropicGaussianSlopes>(0.8, 2.0, deg_to_rad(25.0)));
  const QuadratureRule& gl = gauss_legendre(48);
  for (auto [th_deg, ph_deg] : {std::pair{30.0, 0.0}, std::pair{60.0, 70.0}, std::pair{75.0, 200.0}}) {
    CAPTURE(th_deg);
    CAPTURE(ph_deg);
    const Vec3 wi = direction_from_angles(deg_to_rad(th_deg), deg_to_rad(ph_deg));
    // Hemisphere of w_o: cos(theta_o) in 16 pieces x 48 points, azimuth 64 pieces x 48 points.
    double brute = 0.0;
    const int nc = 16, np = 64;
    for (int a = 0; a < nc; ++a)
      for (size_t i = 0; i < gl.nodes.size(); ++i) {
        const double c = (a + 0.5 + 0.5 * gl.nodes[i]) / nc;
        const double st = std::sqrt(1.0 - c * c);
        for (int b = 0; b < np; ++b)
          for (size_t j = 0; j < gl.nodes.size(); ++j) {
            const double ph = 2 * kPi * (b + 0.5 + 0.5 * gl.nodes[j]) / np;
            const Vec3 wo{st * std::cos(ph), st * std::sin(ph), c};
            brute += gl.weights[i] * gl.weights[j] * 0.25 / (nc * np) * m.rough(wi, wo) * c;
          }
      }
    brute *= 2.0 * kPi;
    RoughAlbedoOptions opt;
    opt.tolerance = 1e-8;
    CHECK(rough_albedo(m, wi, opt) == doctest::Approx(brute).epsilon(2e-5));
  }
  // ... and it depends on the incidence azimuth, with the symmetry of the texture axes.
  RoughAlbedoOptions opt;
  const double a0 = rough_albedo(m, deg_to_rad(70.0), deg_to_rad(25.0), opt);
  const double a90 = rough_albedo(m, deg_to_rad(70.0), deg_to_rad(115.0), opt);
  CHECK(std::abs(a0 - a90) > 1e-3 * a0);
  CHECK(rough_albedo(m, deg_to_rad(70.0), deg_to_rad(25.0 + 40.0), opt) ==
        doctest::Approx(rough_albedo(m, deg_to_rad(70.0), deg_to_rad(25.0 - 40.0), opt)).epsilon(1e-6));
  CHECK(rough_albedo(m, deg_to_rad(70.0), deg_to_rad(65.0), opt) ==
        doctest::Approx(rough_albedo(m, deg_to_rad(70.0), deg_to_rad(65.0 + 180.0), opt)).epsilon(1e-6));
}

TEST_CASE("hard cases give finite non-negative values for every distribution") {
  const double eps_deg = 89.999;
  for (const auto& [label, d] : all_distributions()) {
    CAPTURE(label);
    for (auto comb : {ShadowingCombination::embrechts_eq4, ShadowingCombination::smith_uncorrelated,
                      ShadowingCombination::smith_height_correlated}) {
      SurfaceParams p;
      p.shadowing = comb;
      const EmbrechtsModel m(p, d);
      for (double t1 : {0.0, 45.0, eps_deg, 90.0})
        for (double t2 : {0.0, 45.0, eps_deg, 90.0})
          for (double ph : {0.0, 90.0, 180.0}) {
            DirectionPair dp = directions_from_model_angles(deg_to_rad(t1), deg_to_rad(t2), deg_to_rad(ph));
            if (t1 == 90.0) dp.w_i = {-1.0, 0.0, 0.0};
            if (t2 == 90.0) dp.w_o = {std::cos(deg_to_rad(ph)), std::sin(deg_to_rad(ph)), 0.0};
            const double q = m.rough(dp.w_i, dp.w_o);
            CAPTURE(t1);
            CAPTURE(t2);
            CAPTURE(ph);
            CHECK(std::isfinite(q));
            CHECK(q >= 0.0);
            const double q_same = m.rough(dp.w_i, dp.w_i);  // w_i = w_o
            CHECK(std::isfinite(q_same));
            CHECK(q_same >= 0.0);
          }
      for (double t : {0.0, eps_deg, 90.0}) {
        const Vec3 w = t == 90.0 ? Vec3{0.6, 0.8, 0.0} : direction_from_angles(deg_to_rad(t), 0.9);
        const Masking mk = d->masking(w);
        CHECK(std::isfinite(mk.cos_lambda));
        CHECK(mk.cos_lambda >= 0.0);
        CHECK(mk.shadowing() >= 0.0);
        CHECK(mk.shadowing() <= 1.0);
        // Below the mean plane: Lambda(w) + Lambda(w reflected) = -1.
        if (t > 0.0 && t < 90.0) CHECK(d->lambda({w.x, w.y, -w.z}) == doctest::Approx(-1.0 - d->lambda(w)).epsilon(1e-14));
      }
      RoughAlbedoOptions opt;
      opt.tolerance = 1e-5;
      for (double t : {0.0, eps_deg, 90.0}) {
        const double a = rough_albedo(m, deg_to_rad(t), 0.0, opt);
        CHECK(std::isfinite(a));
        CHECK(a >= 0.0);
      }
    }
  }
}
