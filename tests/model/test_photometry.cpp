// Photometric weighting: V(lambda) compiled in equals the shipped CSV; illuminant A from Planck matches the CIE's
// published relative values; a flat alpha_v(lambda) gives exactly the scalar; linearity.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "model/photometry.h"

using namespace rb;

TEST_CASE("V(lambda) compiled in equals data/cie/photopic_v_lambda_5nm.csv and peaks at 555 nm") {
  const auto src = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path();
  std::ifstream in(src / "data/cie/photopic_v_lambda_5nm.csv");
  REQUIRE(in);
  std::string line;
  std::getline(in, line);
  const Spectrum& v = photopic_v_lambda();
  size_t k = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string a, b;
    std::getline(ss, a, ',');
    std::getline(ss, b, ',');
    REQUIRE(k < v.value.size());
    CHECK(v.wavelength_nm[k] == std::stod(a));
    CHECK(v.value[k] == std::stod(b));
    ++k;
  }
  CHECK(k == 81);
  CHECK(v.at(555.0) == 1.0);
}

TEST_CASE("Illuminant A from Planck at 2856 K matches the CIE table (100 at 560 nm) within 1 %") {
  // CIE 015 / ISO 11664-2 illuminant A: 9.7951 at 380 nm, 241.675 at 780 nm.
  CHECK(planck_relative(560.0, 2856.0) == doctest::Approx(100.0).epsilon(1e-12));
  CHECK(planck_relative(380.0, 2856.0) == doctest::Approx(9.7951).epsilon(0.01));
  CHECK(planck_relative(780.0, 2856.0) == doctest::Approx(241.675).epsilon(0.01));
}

TEST_CASE("A flat alpha_v(lambda) gives exactly the scalar; the weighting is linear and a convex combination") {
  const Spectrum a = cie_illuminant_a();
  const Spectrum flat{{400.0, 700.0}, {0.3, 0.3}};
  CHECK(photometric_average(flat, a) == 0.3);
  const Spectrum led{{380, 450, 550, 650, 780}, {0.0, 1.0, 0.6, 0.3, 0.0}};
  const Spectrum x{{380, 500, 600, 780}, {0.1, 0.2, 0.4, 0.5}}, y{{380, 780}, {0.05, 0.45}};
  Spectrum sum = x;
  for (size_t k = 0; k < sum.value.size(); ++k) sum.value[k] = 2.0 * x.value[k] + 3.0 * y.at(x.wavelength_nm[k]);
  // y is linear, so 2x + 3y sampled at x's wavelengths is exactly 2x + 3y everywhere.
  CHECK(photometric_average(sum, led) == doctest::Approx(2.0 * photometric_average(x, led) + 3.0 * photometric_average(y, led)).epsilon(1e-12));
  const double m = photometric_average(x, a);
  CHECK(m > 0.1);
  CHECK(m < 0.5);
  // Under A (red-rich) a red-rising alpha_v weighs more than under a blue LED.
  CHECK(photometric_average(x, a) > photometric_average(x, led));
}

TEST_CASE("photometric_weights: the V grid itself gives S V / sum S V; a linear quantity is weighted exactly") {
  const Spectrum a = cie_illuminant_a();
  const Spectrum& v = photopic_v_lambda();
  const std::vector<double> w = photometric_weights(v.wavelength_nm, a);
  double den = 0, sum = 0;
  for (size_t k = 0; k < v.value.size(); ++k) den += a.value[k] * v.value[k];
  for (size_t k = 0; k < v.value.size(); ++k) {
    CHECK(w[k] == doctest::Approx(a.value[k] * v.value[k] / den).epsilon(1e-14));
    sum += w[k];
  }
  CHECK(sum == doctest::Approx(1.0).epsilon(1e-14));
  // Coarse, irregular samples of a function linear in lambda (its interpolant is the function itself on
  // [first, last], and it is constant beyond where we make it constant): the weights must reproduce the sum.
  const std::vector<double> x{380, 433, 500, 512.5, 640, 780};
  auto f = [](double l) { return 2.0 - 0.003 * l; };
  std::vector<double> fx;
  for (double l : x) fx.push_back(f(l));
  const std::vector<double> wx = photometric_weights(x, a);
  double weighted = 0;
  for (size_t j = 0; j < x.size(); ++j) {
    CHECK(wx[j] >= 0.0);
    weighted += wx[j] * fx[j];
  }
  Spectrum fs{{380, 780}, {f(380), f(780)}};
  CHECK(weighted == doctest::Approx(photometric_average(fs, a)).epsilon(1e-13));
}
