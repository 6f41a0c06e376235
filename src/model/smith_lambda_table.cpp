#include "model/smith_lambda_table.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "model/geometry.h"
#include "model/polynomial_rules.h"

namespace rb {

double smith_radial_kernel(double r, double mu) {
  if (!(r > mu)) return 0.0;
  if (mu == 0.0) return 2.0 * r;
  const double rho = std::sqrt((r - mu) * (r + mu));
  const double y = rho / mu;
  if (y < 0.125) {
    // y - atan(y) = y^3/3 - y^5/5 + ... : the difference cancels to (r - mu)^(3/2), so sum the series.
    const double y2 = y * y;
    double term = y * y2, sum = 0.0;
    for (int k = 1; k <= 12; ++k) {
      sum += ((k % 2) ? 1.0 : -1.0) * term / (2 * k + 1);
      term *= y2;
    }
    return 2.0 * mu * sum;
  }
  return 2.0 * (rho - mu * std::atan2(rho, mu));
}

double smith_tail_from_radial(const std::function<double(double)>& w, const std::vector<double>& nodes, double mu) {
  if (nodes.empty() || !(mu < nodes.back())) return 0.0;
  const QuadratureRule& g = gauss_legendre(20);
  const size_t n = g.nodes.size();
  size_t k = std::upper_bound(nodes.begin(), nodes.end(), mu) - nodes.begin();  // first node > mu
  double sum = 0.0;
  {
    // [mu, nodes[k]] with r = mu + L v^2, dr = 2 L v dv: smooth in v.
    const double L = nodes[k] - mu;
    double piece = 0.0;
    for (size_t j = 0; j < n; ++j) {
      const double v = 0.5 * (1.0 + g.nodes[j]);
      const double r = mu + L * v * v;
      piece += g.weights[j] * smith_radial_kernel(r, mu) * w(r) * r * 2.0 * L * v;
    }
    sum += 0.5 * piece;
  }
  for (; k + 1 < nodes.size(); ++k) {
    const double a = nodes[k], b = nodes[k + 1];
    const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
    double piece = 0.0;
    for (size_t j = 0; j < n; ++j) {
      const double r = mid + half * g.nodes[j];
      piece += g.weights[j] * smith_radial_kernel(r, mu) * w(r) * r;
    }
    sum += half * piece;
  }
  return sum;
}

SmithLambdaTable::SmithLambdaTable(const std::function<double(double)>& cos_lambda, double abs_tol,
                                   const std::vector<double>& breaks) {
  const double half_pi = 0.5 * kPi;
  const double tol = abs_tol > 0.0 ? abs_tol : 1e-12 * std::min(1.0, std::max(cos_lambda(half_pi), 1e-300));
  std::vector<double> edges = {0.0, 0.125 * kPi, 0.25 * kPi, 0.375 * kPi, half_pi};
  for (double b : breaks)
    if (b > 0.0 && b < half_pi) edges.push_back(b);
  table_ = ChebyshevPanels(cos_lambda, std::move(edges), tol, 1e-10);
}

double SmithLambdaTable::cos_lambda(double theta) const {
  if (table_.panel_count() == 0) return 0.0;
  return std::max(table_(std::clamp(theta, 0.0, 0.5 * kPi)), 0.0);
}

Masking SmithLambdaTable::masking(double cos_theta) const {
  const double c = std::clamp(cos_theta, 0.0, 1.0);
  if (c == 1.0) return {1.0, 0.0};
  return {c, cos_lambda(c == 0.0 ? 0.5 * kPi : std::acos(c))};
}

}  // namespace rb
