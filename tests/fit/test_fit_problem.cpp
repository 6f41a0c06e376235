// The least-squares problem of the fit (fit/fit_problem.h) against central differences: the analytic columns of its
// Jacobian (f, alpha_v, the volume lobe's roughness, the single-scattering share and the phase function's asymmetry)
// equal the differences of its residuals. Ceres' headers bring glog's CHECK macros, so this file uses doctest's
// prefixed ones.
#include <doctest/doctest.h>

#include <cmath>

#include "fit/fit_problem.h"
#include "fit/fit_rtable.h"
#include "fit/fit_slopes.h"
#include "model/embrechts.h"
#include "synthetic_table.h"

using namespace rb;

DOCTEST_TEST_CASE("the fit's analytic derivatives (f, alpha_v, sigma, t, g) equal central differences of its residuals") {
  const double s = 1.4;
  SurfaceParams p;
  p.ior = {1.6, 0.0};
  p.s = s;
  p.alpha_sc = 0.7 * s * s / 4;
  p.alpha_v = 0.25;
  p.alpha_s = 0.0;
  p.volume = {VolumeLobeType::rough_diffuse, 0.3, 0.4, 0.5};
  const MeasuredTable table = rbtest::synthetic_table(EmbrechtsModel(p), 1.0, 0.05, 43u);
  FitOptions o;
  o.slope_model = "gaussian";
  o.volume = VolumeLobeType::rough_diffuse;
  o.single_scattering = true;
  o.phase_asymmetry = true;
  const auto slopes = parametric_slope_model("gaussian");
  fit_detail::Problem problem = fit_detail::make_problem({table}, o, *slopes);
  problem.evaluator = slopes->evaluator(problem.geometry);
  DOCTEST_REQUIRE(problem.phase_index() == 5);
  DOCTEST_REQUIRE(problem.slope_offset() == 6);
  const std::vector<double> x{1.55, 0.6, 0.2, 0.35, 0.3, 0.6, std::log(1.3)};
  std::vector<double> res, jac;
  fit_detail::jacobian_at(problem, x, res, jac, nullptr);
  const FitTerms terms = fit_detail::terms_of(problem, x.data());
  const std::size_t np = problem.n_params();
  for (std::size_t j : {fit_detail::Problem::kF, fit_detail::Problem::kAlphaV, fit_detail::Problem::kSigma,
                        problem.single_index(), problem.phase_index()}) {
    const double h = 1e-6;
    std::vector<double> xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    const std::vector<double> rp = fit_detail::residuals_of(problem, terms, xp.data());
    const std::vector<double> rm = fit_detail::residuals_of(problem, terms, xm.data());
    double worst = 0.0;
    for (std::size_t i = 0; i < rp.size(); ++i) {
      const double fd = (rp[i] - rm[i]) / (2 * h);
      worst = std::max(worst, std::abs(jac[i * np + j] - fd) / std::max(1.0, std::abs(fd)));
    }
    DOCTEST_INFO("coordinate " << j);
    DOCTEST_CHECK(worst < 1e-6);
  }
}
