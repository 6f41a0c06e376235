#pragma once
// Slope densities the model tests share.
#include <cmath>
#include <memory>
#include <vector>

#include "model/tabulated_slopes.h"

namespace rbtest {

// A measured-like radial density: a Gaussian core with a shoulder, sampled every 0.05 up to 4, ending at 0, and
// unnormalised on purpose (the distribution normalises it).
inline std::shared_ptr<const rb::TabulatedSlopes> shouldered_tabulated_density() {
  std::vector<double> r, w;
  for (int j = 0; j <= 80; ++j) {
    const double x = 0.05 * j;
    r.push_back(x);
    w.push_back(j == 80 ? 0.0 : 7.0 * (std::exp(-x * x) * (1.0 + 0.5 * x * x)));
  }
  return std::make_shared<rb::TabulatedSlopes>(r, w);
}

}  // namespace rbtest
