#pragma once
// Smith's Lambda by numerical integration, tabulated with a controlled error, for slope distributions without a
// closed form. With X one slope component, T(mu) = E[(X - mu)_+] and Lambda(theta) = T(cot theta) / cot theta; the
// table holds cos(theta) Lambda = sin(theta) T(cot theta) on [0, pi/2] as a piecewise Chebyshev interpolant, to an
// absolute error of 1e-12 min(1, T(0)) by default, i.e. about 1e-12 relative in C(theta) everywhere, grazing
// included. (T-radial), the radial form of T, and the table's design: docs/numerics.md, "Smith Lambda tables".
#include <functional>
#include <vector>

#include "model/chebyshev_panels.h"
#include "model/shadowing.h"

namespace rb {

class SmithLambdaTable {
 public:
  SmithLambdaTable() = default;
  // cos_lambda(theta) = cos(theta) Lambda(theta), theta in [0, pi/2], finite. `breaks` are angles where the
  // function is not smooth (e.g. where Lambda becomes exactly 0 for a bounded support). abs_tol <= 0 chooses
  // 1e-12 min(1, cos_lambda(pi/2)).
  explicit SmithLambdaTable(const std::function<double(double)>& cos_lambda, double abs_tol = 0.0,
                            const std::vector<double>& breaks = {});

  // cos(theta) Lambda(theta) for theta in [0, pi/2] (clamped).
  double cos_lambda(double theta) const;
  // Masking statistics for cos(theta) in [0, 1] (clamped).
  Masking masking(double cos_theta) const;

  int panel_count() const { return table_.panel_count(); }
  double tolerance() const { return table_.tolerance(); }

 private:
  ChebyshevPanels table_;
};

// T(mu) of (T-radial) for a radial density w(r) that is smooth between consecutive entries of `nodes` (sorted,
// nodes.front() = 0, w = 0 beyond nodes.back()). Gauss-Legendre on every piece, with r = mu + L v^2 on the piece
// that starts at mu (the kernel behaves as (r - mu)^(3/2) there); relative accuracy ~1e-14 for smooth pieces.
double smith_tail_from_radial(const std::function<double(double)>& w, const std::vector<double>& nodes, double mu);

// The kernel 2 (sqrt(r^2 - mu^2) - mu acos(mu / r)) of (T-radial) for r >= mu >= 0, without cancellation.
double smith_radial_kernel(double r, double mu);


}  // namespace rb
