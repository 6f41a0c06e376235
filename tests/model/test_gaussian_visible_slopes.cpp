// The visible-slope sampler of the Gaussian surface against its analytic density:
//  - the density over facet normals integrates to one (the projected-area identity behind A(w), both
//    hemispheres), by quadrature;
//  - chi-square tests of the sampled slopes, binned on the unit square after mapping the scaled slopes through
//    the Gaussian cumulative distribution, with bin probabilities integrated from the density formula
//    (independently of the sampler's inversion), for grazing directions and s from 0.1 to 50;
//  - for strongly down-going directions (the whole law in a layer of width ~1/|a| below the cut) a 1D chi-square
//    of the component along the azimuth in the stretched variable 2|a|(a - x).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <vector>

#include "model/geometry.h"
#include "model/shadowing.h"
#include "parallel/counter_rng.h"
#include "model/gaussian_visible_slopes.h"
#include "chi_square.h"
#include "gauss_legendre_reference.h"

using namespace rb;

namespace {

constexpr double kSqrtPi = 1.7724538509055160273;

using rbtest::gauss_legendre;

// Inverse of erf on (-1, 1), by bisection then Newton (test-side, independent of the sampler).
double erf_inverse(double y) {
  double lo = -7, hi = 7;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erf(mid) < y ? lo : hi) = mid;
  }
  double x = 0.5 * (lo + hi);
  for (int i = 0; i < 3; ++i) x -= (std::erf(x) - y) / (2.0 / kSqrtPi * std::exp(-x * x));
  return x;
}

// Chi-square p-value of observed counts against expected probabilities (tests/chi_square.h: bins with expected
// count < 5 pooled); fails the test outright if a bin of zero probability has counts.
double chi_square_p_value(const std::vector<long>& observed, const std::vector<double>& prob, long n) {
  const rbtest::ChiSquareResult r = rbtest::chi_square(observed, prob, n);
  CHECK(r.impossible == 0);
  return r.p_value;
}

// Integral over X in [x0, x1] of max(0, beta - c X) exp(-X^2) (closed form with erf).
double clipped_linear_gaussian(double beta, double c, double x0, double x1) {
  if (c > 0) {
    x1 = std::min(x1, beta / c);
  } else if (c < 0) {
    x0 = std::max(x0, beta / c);
  } else if (beta <= 0) {
    return 0.0;
  }
  if (!(x1 > x0)) return 0.0;
  const double e0 = std::isinf(x0) ? 0.0 : std::exp(-x0 * x0);
  const double e1 = std::isinf(x1) ? 0.0 : std::exp(-x1 * x1);
  return beta * 0.5 * kSqrtPi * (std::erf(x1) - std::erf(x0)) + 0.5 * c * (e1 - e0);
}

// The 2D test: scaled slopes (X, Y) = s (gamma_x, gamma_y), bins of (Phi(sqrt2 X), Phi(sqrt2 Y)) on a
// 20 x 20 grid. Density of (X, Y): max(0, a - X cos phi - Y sin phi) exp(-X^2 - Y^2) / (sqrt(pi) Z), with
// Z = int_{x<a} (a - x) e^{-x^2} dx = a sqrt(pi) (1 + Lambda(a)) from eq. (3).
double visible_slope_chi_square(double theta, double phi, double s, long n_samples, std::uint64_t seed,
                                double* prob_sum) {
  const Vec3 w = direction_from_angles(theta, phi);
  const int nb = 20;
  std::vector<double> edges(nb + 1);
  edges[0] = -INFINITY;
  edges[nb] = INFINITY;
  for (int i = 1; i < nb; ++i) edges[i] = erf_inverse(2.0 * i / nb - 1.0);

  const double sin_t = std::sqrt(w.x * w.x + w.y * w.y);
  const double a = s * w.z / sin_t;
  const double cphi = w.x / sin_t, sphi = w.y / sin_t;
  // Normalisation a sqrt(pi) (1 + Lambda(a)), from eq. (3) (for a < 0: |a| sqrt(pi) Lambda(|a|)).
  const double norm = a >= 0 ? a * kSqrtPi * (1.0 + lambda_bass_fuks(a)) : -a * kSqrtPi * lambda_bass_fuks(-a);

  std::vector<double> gx, gw;
  gauss_legendre(24, gx, gw);
  std::vector<double> prob(nb * nb, 0.0);
  for (int j = 0; j < nb; ++j) {
    // Outer integral over Y in u-space: int f(Y) exp(-Y^2) dY = sqrt(pi)/2 int f(Y(v)) dv, v = erf(Y).
    for (int q = 0; q < 24; ++q) {
      const double v0 = 2.0 * j / nb - 1.0, v1 = 2.0 * (j + 1) / nb - 1.0;
      const double v = 0.5 * (v0 + v1) + 0.5 * (v1 - v0) * gx[q];
      const double y = erf_inverse(v);
      const double wq = 0.5 * (v1 - v0) * gw[q] * 0.5 * kSqrtPi;
      const double beta = a - y * sphi;
      for (int i = 0; i < nb; ++i)
        prob[j * nb + i] += wq * clipped_linear_gaussian(beta, cphi, edges[i], edges[i + 1]);
    }
  }
  double sum = 0;
  for (double& p : prob) {
    p /= kSqrtPi * norm;
    sum += p;
  }
  *prob_sum = sum;

  const CounterRng rng(seed, 1);
  const VisibleSlopeView view = visible_slope_view(w, s);
  std::vector<long> counts(nb * nb, 0);
  for (long k = 0; k < n_samples; ++k) {
    PathRng r = rng.path(k);
    const double u1 = r.uniform(), u2 = r.uniform(), u3 = r.uniform();
    const Slope g = sample_visible_slope(view, u1, u2, u3);
    const double bx = 0.5 * (1.0 + std::erf(s * g.x)), by = 0.5 * (1.0 + std::erf(s * g.y));
    const int ix = std::clamp(static_cast<int>(bx * nb), 0, nb - 1);
    const int iy = std::clamp(static_cast<int>(by * nb), 0, nb - 1);
    ++counts[iy * nb + ix];
  }
  return chi_square_p_value(counts, prob, n_samples);
}

}  // namespace

TEST_CASE("visible normal density integrates to one over the hemisphere (both hemispheres of w)") {
  std::vector<double> gx, gw;
  gauss_legendre(200, gx, gw);
  for (double s : {0.3, 1.0, 4.0}) {
    for (double theta_deg : {0.0, 40.0, 80.0, 89.0, 95.0, 120.0, 160.0}) {
      // (the quadrature below resolves the thin layer of a << 0 only down to |a| ~ 2)
      if (theta_deg > 90.0 && s * std::fabs(1.0 / std::tan(deg_to_rad(theta_deg))) > 2.0) continue;
      const Vec3 w = direction_from_angles(deg_to_rad(theta_deg), 0.4);
      // Integrate over the slope plane in polar coordinates t = tan(alpha) = r / s mapped to [0, 1).
      double sum = 0;
      for (int i = 0; i < 200; ++i) {
        const double u = 0.5 * (1 + gx[i]);               // in (0, 1)
        const double rr = u / (1 - u) * 3.0;               // scaled slope radius
        const double drr = 3.0 / ((1 - u) * (1 - u)) * 0.5 * gw[i];
        for (int j = 0; j < 200; ++j) {
          const double ph = kPi * (1 + gx[j]);
          const double dph = kPi * gw[j];
          const Slope g{rr * std::cos(ph) / s, rr * std::sin(ph) / s};
          sum += visible_slope_pdf(w, s, g) * rr / (s * s) * drr * dph;
        }
      }
      CAPTURE(s);
      CAPTURE(theta_deg);
      CHECK(sum == doctest::Approx(1.0).epsilon(2e-4));
    }
  }
}

TEST_CASE("visible slope density and visible normal density agree (Jacobian cos^3)") {
  for (double s : {0.5, 2.0}) {
    const Vec3 w = direction_from_angles(deg_to_rad(70.0), 1.1);
    for (Slope g : {Slope{0.1, -0.2}, Slope{0.5, 0.3}, Slope{-0.3, 0.05}}) {
      const Vec3 m = normal_from_slope(g);
      const double cos3 = m.z * m.z * m.z;
      CHECK(visible_normal_pdf(w, s, m) * cos3 == doctest::Approx(visible_slope_pdf(w, s, g)).epsilon(1e-12));
    }
  }
}

TEST_CASE("sampled visible slopes pass a chi-square test against the density (20x20 bins, 1e5 samples)") {
  const long n = 100000;
  std::uint64_t seed = 12345;
  for (double s : {0.1, 1.0, 50.0}) {
    for (double theta_deg : {0.0, 30.0, 60.0, 85.0, 89.9, 95.0, 120.0}) {
      // Strongly down-going directions put the whole law in a corner of the unit square: tested in 1D below.
      if (theta_deg > 90.0 && s * std::fabs(1.0 / std::tan(deg_to_rad(theta_deg))) > 3.0) continue;
      double prob_sum = 0;
      const double theta = theta_deg == 0.0 ? 1e-9 : deg_to_rad(theta_deg);
      const double p = visible_slope_chi_square(theta, 0.7, s, n, seed++, &prob_sum);
      CAPTURE(s);
      CAPTURE(theta_deg);
      CHECK(prob_sum == doctest::Approx(1.0).epsilon(2e-4));
      CHECK(p > 1e-3);
    }
  }
}

TEST_CASE("visible slopes from strongly down-going directions: chi-square in the layer below the cut") {
  // For a < 0, y = a - x_par >= 0 has density propto y exp(-(y + |a|)^2), i.e. in t = 2|a| y:
  // propto t exp(-t - t^2/(4 a^2)) -- a Gamma(2) law tempered by a Gaussian factor. Bins: 40 of equal
  // Gamma(2) probability; expected probabilities by Gauss-Legendre quadrature of the exact density.
  std::vector<double> gx, gw;
  gauss_legendre(32, gx, gw);
  const int nb = 40;
  const long n = 100000;
  for (double a : {-0.3, -2.0, -8.8, -50.0, -600.0}) {
    const double b = -a;
    // Edges: Gamma(2) cdf 1 - (1 + t) e^{-t} = k/nb, by bisection.
    std::vector<double> edges(nb + 1);
    edges[0] = 0;
    edges[nb] = INFINITY;
    for (int k = 1; k < nb; ++k) {
      double lo = 0, hi = 100;
      for (int i = 0; i < 200; ++i) {
        const double mid = 0.5 * (lo + hi);
        ((1.0 - (1.0 + mid) * std::exp(-mid)) < double(k) / nb ? lo : hi) = mid;
      }
      edges[k] = 0.5 * (lo + hi);
    }
    auto density = [&](double t) { return t * std::exp(-t - t * t / (4.0 * b * b)); };
    std::vector<double> prob(nb, 0.0);
    double total = 0;
    for (int k = 0; k < nb; ++k) {
      const double t0 = edges[k];
      const double t1 = std::isinf(edges[k + 1]) ? t0 + 60.0 : edges[k + 1];
      // Composite rule, 8 panels of 32 points each.
      for (int panel = 0; panel < 8; ++panel) {
        const double p0 = t0 + (t1 - t0) * panel / 8.0, p1 = t0 + (t1 - t0) * (panel + 1) / 8.0;
        for (int q = 0; q < 32; ++q) {
          const double t = 0.5 * (p0 + p1) + 0.5 * (p1 - p0) * gx[q];
          prob[k] += 0.5 * (p1 - p0) * gw[q] * density(t);
        }
      }
      total += prob[k];
    }
    for (double& p : prob) p /= total;

    std::vector<long> counts(nb, 0);
    const CounterRng rng(777, static_cast<std::uint64_t>(b * 1000));
    for (long i = 0; i < n; ++i) {
      PathRng r = rng.path(i);
      const double x = sample_visible_slope_1d(a, r.uniform());
      REQUIRE(x < a);
      const double t = 2.0 * b * (a - x);
      const int k = static_cast<int>(std::upper_bound(edges.begin(), edges.end(), t) - edges.begin()) - 1;
      ++counts[std::clamp(k, 0, nb - 1)];
    }
    CAPTURE(a);
    CHECK(chi_square_p_value(counts, prob, n) > 1e-3);
  }
}

TEST_CASE("1D visible-slope quantile is monotone and inverts the closed-form cumulative distribution") {
  for (double a : {0.0, 1e-4, 0.3, 1.0, 2.5, 10.0, 1e3, double(INFINITY), -0.2, -1.5}) {
    double prev = -INFINITY;
    for (int i = 1; i < 1000; ++i) {
      const double u = i / 1000.0;
      const double x = sample_visible_slope_1d(a, u);
      CHECK(x > prev);
      prev = x;
      if (i % 50 == 0) {
        CAPTURE(a);
        CAPTURE(u);
        CHECK(visible_slope_1d_cdf(a, x) == doctest::Approx(u).epsilon(1e-9));
      }
    }
  }
}

TEST_CASE("the tabulated quantile agrees with the direct inversion") {
  for (double a : {0.0, 0.05, 0.7, 1.0, 2.0, 8.0, 1e4, double(INFINITY), -0.4, -3.0, -40.0}) {
    const VisibleSlopeQuantileTable table(visible_slope_law(a));
    const CounterRng rng(5, 6);
    double worst = 0;
    for (long i = 0; i < 20000; ++i) {
      PathRng r = rng.path(i);
      const double u = r.uniform();
      const double x_direct = sample_visible_slope_1d(a, u), x_table = table.sample(u);
      worst = std::max(worst, std::fabs(x_direct - x_table) / (1.0 + std::fabs(x_direct)));
    }
    CAPTURE(a);
    CHECK(worst < 1e-12);
  }
}
