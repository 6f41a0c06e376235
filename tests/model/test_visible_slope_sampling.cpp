// Visible-slope sampling of every slope distribution (SlopeDistribution::sample_visible_slope) against its own
// density p_w(gamma) = max(0, w_z - gamma . (w_x, w_y)) w(gamma) / A(w), written here from slope_pdf (w) and masking
// (A), independently of the samplers:
//  - chi-square tests, 20 x 20 bins of X = sign(gamma) (1 - (1 + |gamma| / c)^-kappa) per component (c the
//    distribution's slope scale),
//    expected probabilities by Gauss-Legendre quadrature of the density, for directions from the normal to 89 deg
//    and below the mean plane; significance 0.01 over all the tests of the file (Bonferroni);
//  - the expected probabilities sum to 1: the projected-area identity behind A(w);
//  - the prepared sampler of a direction has the same law as the direct one;
//  - anisotropic Gaussian slopes with s_x = s_y sample the isotropic ones' slopes (to rounding);
//  - the tables of the inversions against quadrature and closed forms (Student-t of general shape, tabulated
//    densities).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "chi_square.h"
#include "model/anisotropic_gaussian_slopes.h"
#include "model/gaussian_slopes.h"
#include "model/geometry.h"
#include "model/mixture_slopes.h"
#include "model/polynomial_rules.h"
#include "model/radial_visible_slopes.h"
#include "model/student_t_slopes.h"
#include "model/student_t_visible_slopes.h"
#include "model/tabulated_slopes.h"
#include "parallel/counter_rng.h"

#include "sample_densities.h"

using namespace rb;

namespace {

using DistPtr = std::shared_ptr<const SlopeDistribution>;

std::shared_ptr<const TabulatedSlopes> make_tabulated() { return rbtest::shouldered_tabulated_density(); }

// A ring: most facets tilted by about 0.7, few flat ones; 25 samples up to 2.4, not 0 at the end (a cut-off).
std::shared_ptr<const TabulatedSlopes> make_ring() {
  std::vector<double> r, w;
  for (int j = 0; j <= 24; ++j) {
    const double x = 0.1 * j;
    r.push_back(x);
    w.push_back(0.05 + x * x * std::exp(-2.0 * x * x) + 0.01);
  }
  return std::make_shared<TabulatedSlopes>(r, w);
}

struct Named {
  std::string label;
  DistPtr d;
  double tail = 1.0;  // kappa of the test's map of the slopes (heavy tails need a small one)
};

std::vector<Named> sampled_distributions() {
  return {
      {"gaussian s=0.5", std::make_shared<GaussianSlopes>(0.5)},
      {"gaussian s=3", std::make_shared<GaussianSlopes>(3.0)},
      {"anisotropic 0.7/1.5 @30deg", std::make_shared<AnisotropicGaussianSlopes>(0.7, 1.5, deg_to_rad(30.0))},
      {"anisotropic 3/0.4 @0deg", std::make_shared<AnisotropicGaussianSlopes>(3.0, 0.4, 0.0)},
      {"GGX s=1", std::make_shared<StudentTSlopes>(1.0, 2.0)},
      {"GGX s=0.3", std::make_shared<StudentTSlopes>(0.3, 2.0)},
      // The visible slopes' survival falls as |gamma|^(3 - 2 nu) = |gamma|^(-0.2): kappa = 0.1 keeps the density
      // of the mapped variable bounded.
      {"student_t shape 1.6", std::make_shared<StudentTSlopes>(1.0, 1.6), 0.1},
      {"student_t shape 3 s=1.3", std::make_shared<StudentTSlopes>(1.3, 3.0)},
      {"student_t shape 200", std::make_shared<StudentTSlopes>(0.8, 200.0)},
      {"mixture gaussian+GGX", std::make_shared<MixtureSlopes>(
                                   std::vector<double>{0.6, 0.4},
                                   std::vector<DistPtr>{std::make_shared<GaussianSlopes>(2.0),
                                                        std::make_shared<StudentTSlopes>(0.7, 2.0)})},
      {"mixture anisotropic+student_t+tabulated",
       std::make_shared<MixtureSlopes>(
           std::vector<double>{2.0, 1.0, 1.0},
           std::vector<DistPtr>{std::make_shared<AnisotropicGaussianSlopes>(1.0, 2.5, 0.4),
                                std::make_shared<StudentTSlopes>(2.0, 3.0), make_ring()})},
      {"tabulated", make_tabulated()},
      {"tabulated ring", make_ring()},
  };
}

const std::vector<double> kThetaDeg = {0.0, 30.0, 60.0, 85.0, 89.0, 100.0, 120.0};
const std::vector<double> kPhi = {0.7, 2.0};
constexpr int kBins = 20;
constexpr long kSamples = 100000;
// Bonferroni: 0.01 over every chi-square test of this file.
const double kAlpha = 0.01 / static_cast<double>(13 * kThetaDeg.size() * kPhi.size());

// p_w(gamma) from slope_pdf and the projected area of masking.
double visible_density(const SlopeDistribution& d, Vec3 w, double area, double gx, double gy) {
  const double facing = w.z - gx * w.x - gy * w.y;
  return facing > 0.0 ? facing * d.slope_pdf(gx, gy) / area : 0.0;
}

// The test's map of a slope component to (-1, 1): X = sign(gamma) (1 - (1 + |gamma| / c)^(-kappa)), and back.
struct SlopeMap {
  double c = 1, kappa = 1;
  double to_x(double g) const { return std::copysign(1.0 - std::pow(1.0 + std::fabs(g) / c, -kappa), g); }
  double from_x(double x) const { return std::copysign(c * (std::pow(1.0 - std::fabs(x), -1.0 / kappa) - 1.0), x); }
  double jacobian(double x) const { return c / kappa * std::pow(1.0 - std::fabs(x), -1.0 / kappa - 1.0); }
};

// Expected probabilities of the bins: composite Gauss-Legendre (5 pieces of 6 points per bin and axis) in X; the
// pieces are small enough for the kinks (the visibility cut) and jumps (a cut-off tabulated density) in a bin.
std::vector<double> expected_probabilities(const SlopeDistribution& d, Vec3 w, const SlopeMap& map) {
  const double area = d.projected_area(w);
  constexpr int kPoints = 6, kPieces = 5;
  const QuadratureRule& g = gauss_legendre(kPoints);
  const int m = kBins * kPieces * kPoints;
  std::vector<double> x(m), jx(m), wx(m);
  std::vector<int> bin(m);
  for (int b = 0; b < kBins; ++b)
    for (int p = 0; p < kPieces; ++p) {
      const double lo = -1.0 + 2.0 * (b * kPieces + p) / (kBins * kPieces), h = 2.0 / (kBins * kPieces);
      for (int k = 0; k < kPoints; ++k) {
        const int i = (b * kPieces + p) * kPoints + k;
        const double X = lo + 0.5 * h * (1.0 + g.nodes[k]);
        x[i] = map.from_x(X);
        jx[i] = map.jacobian(X);
        wx[i] = 0.5 * h * g.weights[k];
        bin[i] = b;
      }
    }
  std::vector<double> prob(kBins * kBins, 0.0);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      prob[bin[j] * kBins + bin[i]] += wx[i] * wx[j] * jx[i] * jx[j] * visible_density(d, w, area, x[i], x[j]);
  return prob;
}

int bin_of(double gamma, const SlopeMap& map) {
  return std::clamp(static_cast<int>((map.to_x(gamma) + 1.0) * 0.5 * kBins), 0, kBins - 1);
}

}  // namespace

TEST_CASE("visible slopes of every distribution pass chi-square tests against their own density") {
  std::uint64_t stream = 0;
  for (const Named& n : sampled_distributions()) {
    const SlopeMap map{n.d->slope_scale(), n.tail};
    for (double theta_deg : kThetaDeg)
      for (double phi : kPhi) {
        const Vec3 w = direction_from_angles(deg_to_rad(theta_deg), phi);
        const std::vector<double> prob = expected_probabilities(*n.d, w, map);
        double total = 0;
        for (double p : prob) total += p;
        std::vector<long> counts(kBins * kBins, 0);
        const CounterRng rng(4711, stream++);
        long non_finite = 0;
        for (long i = 0; i < kSamples; ++i) {
          PathRng r = rng.path(static_cast<std::uint64_t>(i));
          const double u1 = r.uniform(), u2 = r.uniform(), u3 = r.uniform();
          const Slope g = n.d->sample_visible_slope(w, u1, u2, u3);
          if (!std::isfinite(g.x) || !std::isfinite(g.y)) {
            ++non_finite;
            continue;
          }
          ++counts[bin_of(g.y, map) * kBins + bin_of(g.x, map)];
        }
        const rbtest::ChiSquareResult c = rbtest::chi_square(counts, prob, kSamples);
        CAPTURE(n.label);
        CAPTURE(theta_deg);
        CAPTURE(phi);
        CAPTURE(c.chi2);
        CAPTURE(c.dof);
        CHECK(non_finite == 0);
        CHECK(total == doctest::Approx(1.0).epsilon(2e-3));  // the projected-area identity, by quadrature
        CHECK(c.impossible == 0);
        CHECK(c.p_value > kAlpha);
      }
  }
}

TEST_CASE("a direction's prepared sampler has the law of the direct one") {
  for (const Named& n : sampled_distributions()) {
    for (double theta_deg : {0.0, 45.0, 88.0, 110.0}) {
      const Vec3 w = direction_from_angles(deg_to_rad(theta_deg), 0.3);
      const auto prepared = n.d->visible_slope_sampler(w);
      const CounterRng rng(99, 1);
      double worst = 0;
      for (long i = 0; i < 2000; ++i) {
        PathRng r = rng.path(static_cast<std::uint64_t>(i));
        const double u1 = r.uniform(), u2 = r.uniform(), u3 = r.uniform();
        const Slope a = n.d->sample_visible_slope(w, u1, u2, u3), b = prepared->sample(u1, u2, u3);
        worst = std::max(worst, std::hypot(a.x - b.x, a.y - b.y) / (1.0 + std::hypot(a.x, a.y)));
      }
      CAPTURE(n.label);
      CAPTURE(theta_deg);
      CHECK(worst < 1e-11);  // the Gaussians' quantile tables agree with the direct inversion to ~1e-15
    }
  }
}

TEST_CASE("anisotropic Gaussian slopes with s_x = s_y sample the isotropic Gaussian's visible slopes") {
  for (double s : {0.4, 1.0, 5.0})
    for (double orientation_deg : {0.0, 37.0}) {
      const GaussianSlopes iso(s);
      const AnisotropicGaussianSlopes aniso(s, s, deg_to_rad(orientation_deg));
      const CounterRng rng(5, 5);
      double worst = 0;
      for (double theta_deg : {0.0, 20.0, 70.0, 89.5, 95.0, 150.0}) {
        const Vec3 w = direction_from_angles(deg_to_rad(theta_deg), 1.2);
        for (long i = 0; i < 2000; ++i) {
          PathRng r = rng.path(static_cast<std::uint64_t>(i));
          const double u1 = r.uniform(), u2 = r.uniform(), u3 = r.uniform();
          const Slope a = iso.sample_visible_slope(w, u1, u2, u3), b = aniso.sample_visible_slope(w, u1, u2, u3);
          worst = std::max(worst, std::hypot(a.x - b.x, a.y - b.y) / (1.0 + s * std::hypot(a.x, a.y)));
        }
      }
      CAPTURE(s);
      CAPTURE(orientation_deg);
      CHECK(worst < 1e-12);
    }
}

TEST_CASE("Student-t tables: the incomplete integrals of sin^k against closed forms and quadrature") {
  // k = 1: integral sin = 1 - cos t; k = 2: t/2 - sin(2t)/4. J = (k + 1) integral / sin^(k+1).
  // (1 - cos t = 2 sin^2(t/2) without cancellation; the k = 2 form cancels for small t and is checked above 0.3.)
  for (double t : {1e-6, 0.01, 0.4, 1.0, 1.5, 0.5 * kPi}) {
    const double s = std::sin(t), h = std::sin(0.5 * t);
    CHECK(std::exp(log_incomplete_sine_power_ratio(t, 1.0)) == doctest::Approx(4.0 * h * h / (s * s)).epsilon(1e-13));
    if (t > 0.3)
      CHECK(std::exp(log_incomplete_sine_power_ratio(t, 2.0)) ==
            doctest::Approx(3.0 * (0.5 * t - 0.25 * std::sin(2.0 * t)) / (s * s * s)).epsilon(1e-13));
  }
  // The tables against their quadrature at points between their nodes, for small, GGX-like and large exponents.
  for (double k : {0.2, 1.0, 3.7, 17.0, 400.0}) {
    const ChebyshevPanels table = incomplete_sine_power_table(k);
    double worst = 0;
    for (int i = 0; i <= 997; ++i) {
      const double t = 0.5 * kPi * i / 997.0;
      worst = std::max(worst, std::fabs(table(t) - log_incomplete_sine_power_ratio(t, k)));
    }
    CAPTURE(k);
    CHECK(worst < 1e-12);
  }
  // The perpendicular law of shape 1.6 (density cos^1.2) against a quadrature of the test's own.
  const StudentTVisibleSlopes v(1.0, 1.6);
  const QuadratureRule& g = gauss_legendre(40);
  for (double x : {-1.5, -0.7, 0.0, 0.3, 1.2}) {
    auto integral = [&](double a, double b) {
      double sum = 0;
      // x = a + (b - a) y^2 resolves the power edge at -pi/2.
      for (size_t j = 0; j < g.nodes.size(); ++j) {
        const double y = 0.5 * (1 + g.nodes[j]), u = a + (b - a) * y * y;
        sum += 0.5 * g.weights[j] * std::pow(std::cos(u), 1.2) * 2.0 * (b - a) * y;
      }
      return sum;
    };
    const double total = integral(-0.5 * kPi, 0.0) * 2.0;
    const double below = x <= 0 ? integral(-0.5 * kPi, x) : total - integral(-0.5 * kPi, -x);
    CAPTURE(x);
    CHECK(v.x_cdf(x) == doctest::Approx(below / total).epsilon(1e-9));
  }
}

TEST_CASE("tabulated densities: the conditional table of the perpendicular slope and the law along w") {
  for (const auto& t : {make_tabulated(), make_ring()}) {
    const RadialVisibleSlopes& v = t->visible();
    CHECK(v.conditional_error() <= 1e-5);
    const double r_max = t->slope_samples().back();
    const CounterRng rng(3, 3);
    double worst = 0;
    for (long i = 0; i < 300; ++i) {
      PathRng r = rng.path(static_cast<std::uint64_t>(i));
      const double q = r_max * r.uniform(), x = r.uniform();
      worst = std::max(worst, std::fabs(v.conditional_cdf(q, x) - v.conditional_cdf_by_quadrature(q, x)));
    }
    CHECK(worst <= 1e-5);
    // The law along w's azimuth against a quadrature of the visible density over the strip gamma_par <= x.
    for (double theta_deg : {20.0, 75.0, 110.0}) {
      const Vec3 w = direction_from_angles(deg_to_rad(theta_deg), 0.0);  // azimuth 0: gamma_par = gamma_x
      const double area = t->projected_area(w);
      const QuadratureRule& g = gauss_legendre(24);
      for (double x : {-1.0, -0.2, 0.3}) {
        // 2D Gauss-Legendre on 48 x 48 pieces of [-R, x] x [-R, R].
        double sum = 0;
        constexpr int kP = 48;
        for (int a = 0; a < kP; ++a)
          for (int b = 0; b < kP; ++b) {
            const double x0 = -r_max + (x + r_max) * a / kP, x1 = -r_max + (x + r_max) * (a + 1) / kP;
            const double y0 = -r_max + 2 * r_max * b / kP, y1 = -r_max + 2 * r_max * (b + 1) / kP;
            for (size_t i = 0; i < g.nodes.size(); ++i)
              for (size_t j = 0; j < g.nodes.size(); ++j) {
                const double gx = 0.5 * (x0 + x1) + 0.5 * (x1 - x0) * g.nodes[i];
                const double gy = 0.5 * (y0 + y1) + 0.5 * (y1 - y0) * g.nodes[j];
                sum += 0.25 * (x1 - x0) * (y1 - y0) * g.weights[i] * g.weights[j] *
                       visible_density(*t, w, area, gx, gy);
              }
          }
        CAPTURE(theta_deg);
        CAPTURE(x);
        CHECK(v.q_cdf(w, x) == doctest::Approx(sum).epsilon(1e-4));
      }
    }
  }
}
