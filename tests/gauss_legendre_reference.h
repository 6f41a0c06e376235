#pragma once
// Gauss-Legendre nodes and weights on [-1, 1] for the tests' reference integrals, computed here (Newton on the
// Legendre recurrence) independently of the project's quadrature rules.
#include <cmath>
#include <vector>

namespace rbtest {

inline void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  constexpr double kPi = 3.14159265358979323846;
  x.assign(n, 0.0);
  w.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = 0;
      for (int j = 1; j <= n; ++j) {
        const double p2 = p1;
        p1 = p0;
        p0 = ((2.0 * j - 1.0) * z * p1 - (j - 1.0) * p2) / j;
      }
      dp = n * (z * p0 - p1) / (z * z - 1.0);
      const double dz = p0 / dp;
      z -= dz;
      if (std::fabs(dz) < 1e-15) break;
    }
    x[i] = z;
    w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
  }
}

}  // namespace rbtest
