#include "model/chebyshev_panels.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "model/geometry.h"
#include "model/polynomial_rules.h"

namespace rb {

ChebyshevPanels::ChebyshevPanels(const std::function<double(double)>& f, std::vector<double> edges, double abs_tol,
                                 double min_width)
    : abs_tol_(abs_tol) {
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  if (!(min_width > 0.0)) min_width = 1e-12 * (edges.back() - edges.front());
  std::vector<std::pair<double, double>> todo;
  for (size_t i = edges.size() - 1; i >= 1; --i) todo.emplace_back(edges[i - 1], edges[i]);
  constexpr int n = kDegree;
  while (!todo.empty()) {
    auto [a, b] = todo.back();
    todo.pop_back();
    double v[n + 1];
    for (int j = 0; j <= n; ++j) v[j] = f(0.5 * (a + b) - 0.5 * (b - a) * std::cos(kPi * j / n));
    Panel p{a, b, {}};
    chebyshev_coefficients(v, n, p.coeffs);
    const double tail = std::abs(p.coeffs[n]) + std::abs(p.coeffs[n - 1]) + std::abs(p.coeffs[n - 2]);
    // A panel below the smallest width (or a runaway count) is kept as it is (header).
    if (tail <= 0.5 * abs_tol_ || (b - a) < min_width || panels_.size() > 20000) {
      panels_.push_back(p);
    } else {
      const double mid = 0.5 * (a + b);
      todo.emplace_back(mid, b);
      todo.emplace_back(a, mid);
    }
  }
  std::sort(panels_.begin(), panels_.end(), [](const Panel& x, const Panel& y) { return x.a < y.a; });
}

double ChebyshevPanels::operator()(double x) const {
  if (panels_.empty()) return 0.0;
  auto it = std::upper_bound(panels_.begin(), panels_.end(), x, [](double t, const Panel& p) { return t < p.a; });
  const Panel& p = (it == panels_.begin()) ? panels_.front() : *(it - 1);
  const double t = std::clamp((2.0 * x - (p.a + p.b)) / (p.b - p.a), -1.0, 1.0);
  double b1 = 0.0, b2 = 0.0;
  for (int k = kDegree; k >= 1; --k) {
    const double b0 = 2.0 * t * b1 - b2 + p.coeffs[k];
    b2 = b1;
    b1 = b0;
  }
  return t * b1 - b2 + p.coeffs[0];
}

}  // namespace rb
