#pragma once
// A smooth function on [a, b] as a piecewise Chebyshev interpolant of degree 16, for the Smith Lambda tables and the
// tables of the visible-slope samplers. Construction bisects each panel (starting from the given edges) until the last three Chebyshev
// coefficients sum to at most half of abs_tol, the same error bound as the Smith Lambda tables (docs/numerics.md,
// "Visible-slope sampling"). Immutable after construction.
#include <functional>
#include <vector>

namespace rb {

class ChebyshevPanels {
 public:
  ChebyshevPanels() = default;
  // f is evaluated only inside [edges.front(), edges.back()] (edges at least two, duplicates ignored); abs_tol > 0.
  // A panel narrower than min_width (<= 0: 1e-12 of the interval) is kept as it is: f is then not smooth there at
  // the tolerance asked, which the callers' tests would show.
  ChebyshevPanels(const std::function<double(double)>& f, std::vector<double> edges, double abs_tol,
                  double min_width = 0.0);

  // The interpolant at x, clamped to the interval.
  double operator()(double x) const;
  int panel_count() const { return static_cast<int>(panels_.size()); }
  double tolerance() const { return abs_tol_; }

  static constexpr int kDegree = 16;

 private:
  struct Panel {
    double a, b;
    double coeffs[kDegree + 1];
  };
  std::vector<Panel> panels_;
  double abs_tol_ = 0.0;
};

}  // namespace rb
