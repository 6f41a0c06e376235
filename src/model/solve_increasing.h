#pragma once
// Safeguarded Newton iteration for the root of an increasing f with f(lo) <= 0 <= f(hi), used by the visible-slope
// samplers to invert their tabulated or closed-form distributions. f(x, d) returns f(x) and sets d = f'(x). A step
// that leaves the bracket [lo, hi] is replaced by bisection (which also catches d = 0 or an infinite f); the
// iteration stops when the bracket is below rounding, when a Newton step is below rel_step * max(floor, |x|), or
// after 100 iterations. The caller states the step test, since it depends on how accurate its d is.
#include <algorithm>
#include <cmath>

namespace rb {

template <class F>
double solve_increasing(F&& f, double lo, double hi, double x, double rel_step, double floor) {
  x = std::clamp(x, lo, hi);
  for (int it = 0; it < 100; ++it) {
    double d = 0.0;
    const double g = f(x, d);
    if (g == 0.0) return x;
    (g < 0.0 ? lo : hi) = x;
    const double x_new = x - g / d;
    if (!(x_new > lo && x_new < hi)) {
      x = 0.5 * (lo + hi);
      if (hi - lo <= 4e-16 * std::max(1.0, std::fabs(x))) return x;
      continue;
    }
    const double step = std::fabs(x_new - x);
    x = x_new;
    if (step <= rel_step * std::max(floor, std::fabs(x))) return x;
  }
  return x;
}

}  // namespace rb
