#pragma once
// A measured table made by the model itself, for the fit's recovery tests: the full-accuracy model_r_on_grid on the
// CIE standard grid at one observation angle, the cells outside the standard staircase blank, with log-normal
// noise of relative size `noise` from a fixed seed (drawn for every cell, so the noise of a cell does not depend on
// the staircase).
#include <cmath>
#include <random>

#include "fit/fit_rtable.h"
#include "model/embrechts.h"
#include "model/standard_grid.h"

namespace rbtest {

inline rb::MeasuredTable synthetic_table(const rb::EmbrechtsModel& model, double alpha_obs, double noise,
                                         unsigned seed) {
  rb::MeasuredTable t;
  t.name = "synthetic";
  t.tan_gamma.assign(rb::kStandardTanGamma.begin(), rb::kStandardTanGamma.end());
  t.beta_deg.assign(rb::kStandardBetaDeg.begin(), rb::kStandardBetaDeg.end());
  t.observation_angle_deg = alpha_obs;
  t.r = rb::model_r_on_grid(model, t.tan_gamma, t.beta_deg, alpha_obs);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  for (std::size_t i = 0; i < t.n_tan(); ++i)
    for (std::size_t j = 0; j < t.n_beta(); ++j) {
      double& r = t.r[i * t.n_beta() + j];
      const double e = z(rng);
      r = rb::standard_tabulated(i, j) ? r * std::exp(noise * e) : std::nan("");
    }
  return t;
}

}  // namespace rbtest
