// The Henyey-Greenstein phase function (model/phase_henyey_greenstein.h) against independent truth: its
// normalisation over the sphere and its mean cosine g by quadrature in cos T, isotropy at g = 0 exactly, its peak
// value, and its derivative in g against central differences.
#include <doctest/doctest.h>

#include <cmath>
#include <initializer_list>

#include "model/geometry.h"
#include "model/phase_henyey_greenstein.h"

using namespace rb;

namespace {

// (1/2) int_-1^1 f(x) dx by the midpoint rule in x, refined near x = +-1 where |g| -> 1 puts the peak: the
// substitution x = sin(pi u / 2) puts more points there.
template <class F>
double half_integral(const F& f, int n) {
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = -1.0 + (i + 0.5) * 2.0 / n;
    const double x = std::sin(0.5 * kPi * u), dx = 0.5 * kPi * std::cos(0.5 * kPi * u);
    sum += f(x) * dx;
  }
  return 0.5 * sum * 2.0 / n;
}

}  // namespace

TEST_CASE("Henyey-Greenstein: normalised over the sphere, mean cosine g") {
  for (double g : {-0.95, -0.6, -0.2, 0.0, 0.3, 0.7, 0.9, 0.95}) {
    INFO("g = " << g);
    // (1/4pi) int P dw = (1/2) int_-1^1 P(x) dx: the azimuth gives 2 pi.
    const double norm = half_integral([&](double x) { return phase_henyey_greenstein(x, g); }, 400000);
    const double mean = half_integral([&](double x) { return x * phase_henyey_greenstein(x, g); }, 400000);
    CHECK(norm == doctest::Approx(1.0).epsilon(1e-7));
    CHECK(mean == doctest::Approx(g).epsilon(1e-7).scale(1.0));
  }
}

TEST_CASE("Henyey-Greenstein: isotropic at g = 0 exactly, peak (1 + |g|)/(1 - |g|)^2, > 0 and finite") {
  for (double x : {-1.0, -0.3, 0.0, 0.5, 1.0}) CHECK(phase_henyey_greenstein(x, 0.0) == 1.0);
  for (double g : {-0.95, -0.5, 0.5, 0.95}) {
    const double peak = g > 0 ? phase_henyey_greenstein(1.0, g) : phase_henyey_greenstein(-1.0, g);
    const double a = std::abs(g);
    CHECK(peak == doctest::Approx((1.0 + a) / ((1.0 - a) * (1.0 - a))).epsilon(1e-12));
    for (double x = -1.0; x <= 1.0; x += 0.01) {
      const double v = phase_henyey_greenstein(x, g);
      if (!(v > 0.0 && v <= peak * (1.0 + 1e-14))) {
        CHECK(v > 0.0);
        CHECK(v <= peak);
        break;
      }
    }
  }
  // Out-of-range cosines (rounding in a dot product) are clamped.
  CHECK(phase_henyey_greenstein(1.0 + 1e-15, 0.9) == phase_henyey_greenstein(1.0, 0.9));
  CHECK(kPhaseAsymmetryMax == 0.95);
}

TEST_CASE("Henyey-Greenstein: dP/dg equals central differences") {
  for (double g : {-0.9, -0.4, 0.0, 0.2, 0.6, 0.93})
    for (double x : {-1.0, -0.7, 0.0, 0.4, 0.95, 1.0}) {
      const double h = 1e-6;
      const double fd = (phase_henyey_greenstein(x, g + h) - phase_henyey_greenstein(x, g - h)) / (2 * h);
      INFO("g = " << g << ", cos T = " << x);
      CHECK(phase_henyey_greenstein_dg(x, g) == doctest::Approx(fd).epsilon(1e-6).scale(1.0));
    }
}
