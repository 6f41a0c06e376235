#include "model/photometry.h"

#include <cmath>

namespace rb {

double Spectrum::at(double lambda) const {
  const size_t n = wavelength_nm.size();
  if (lambda <= wavelength_nm.front()) return value.front();
  if (lambda >= wavelength_nm.back()) return value.back();
  size_t k = 1;
  while (wavelength_nm[k] < lambda) ++k;
  const double t = (lambda - wavelength_nm[k - 1]) / (wavelength_nm[k] - wavelength_nm[k - 1]);
  (void)n;
  return value[k - 1] + t * (value[k] - value[k - 1]);
}

std::string Spectrum::problem() const {
  if (wavelength_nm.empty()) return "needs at least one sample";
  if (wavelength_nm.size() != value.size()) return "wavelength_nm and value must have the same length";
  for (size_t k = 0; k < wavelength_nm.size(); ++k) {
    if (!std::isfinite(wavelength_nm[k]) || !std::isfinite(value[k])) return "values must be finite";
    if (k > 0 && !(wavelength_nm[k] > wavelength_nm[k - 1])) return "wavelength_nm must be strictly increasing";
  }
  return {};
}

const Spectrum& photopic_v_lambda() {
  static const Spectrum v = [] {
    static const double table[] = {
#include "model/photometry_table.inc"
    };
    Spectrum s;
    for (size_t k = 0; k < sizeof table / sizeof table[0]; ++k) {
      s.wavelength_nm.push_back(380.0 + 5.0 * static_cast<double>(k));
      s.value.push_back(table[k]);
    }
    return s;
  }();
  return v;
}

double planck_relative(double lambda_nm, double temperature_k) {
  // B(lambda) ~ lambda^-5 / (exp(c2 / (lambda T)) - 1), c2 = h c / k = 1.438777e7 nm K (CODATA 2018).
  constexpr double kC2 = 1.438776877e7;
  auto b = [&](double l) { return std::pow(l, -5.0) / std::expm1(kC2 / (l * temperature_k)); };
  return 100.0 * b(lambda_nm) / b(560.0);
}

Spectrum cie_illuminant_a() {
  Spectrum s;
  s.wavelength_nm = photopic_v_lambda().wavelength_nm;
  for (double l : s.wavelength_nm) s.value.push_back(planck_relative(l, 2856.0));
  return s;
}

double photometric_average(const Spectrum& x, const Spectrum& source) {
  const Spectrum& v = photopic_v_lambda();
  // As x0 + sum (x - x0) w / sum w with x0 = x(380 nm): the same value, and a flat spectrum gives x0 exactly
  // (so a flat alpha_v(lambda) reproduces the scalar result bit for bit).
  const double x0 = x.at(v.wavelength_nm.front());
  double num = 0, den = 0;
  for (size_t k = 0; k < v.wavelength_nm.size(); ++k) {
    const double l = v.wavelength_nm[k], w = source.at(l) * v.value[k];
    num += (x.at(l) - x0) * w;
    den += w;
  }
  return x0 + num / den;
}

std::vector<double> photometric_weights(const std::vector<double>& x, const Spectrum& source) {
  const Spectrum& v = photopic_v_lambda();
  std::vector<double> w(x.size(), 0.0);
  double den = 0;
  for (size_t k = 0; k < v.wavelength_nm.size(); ++k) {
    const double l = v.wavelength_nm[k], sv = source.at(l) * v.value[k];
    den += sv;
    // The hat functions of linear interpolation at l: all weight on one end beyond the samples, else shared by
    // the two samples around l in proportion to the distance (an exact hit gives the sample all of it).
    if (l <= x.front()) {
      w.front() += sv;
    } else if (l >= x.back()) {
      w.back() += sv;
    } else {
      size_t j = 1;
      while (x[j] < l) ++j;
      const double t = (l - x[j - 1]) / (x[j] - x[j - 1]);
      w[j - 1] += (1.0 - t) * sv;
      w[j] += t * sv;
    }
  }
  for (double& wj : w) wj /= den;
  return w;
}

}  // namespace rb
