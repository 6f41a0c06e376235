#pragma once
// The learned slope density of the fit: a tabulated radial density (model/tabulated_slopes.h, so its Smith Lambda
// is its own and its result is a scene every command runs) on K fixed knots
//   r_0 = 0 < r_1 < ... < r_{K-2} (log-uniform over the facet slopes the table sees) < r_{K-1} (one more log step,
//   at most 2 r_{K-2}), W(r_{K-1}) = 0,
// (r_2 = r_lo, the smallest slope of a fitted cell, r_{K-2} = r_hi, the largest), with W_0 = 1 and
// W_j = W_{j-1} exp(-a_j), a_j = exp(x_j) > 0: monotone decreasing by construction, normalised exactly by the
// distribution; or, with free steps, a_j = x_j in [-2, 50]: a density that may rise again between knots (a
// shoulder of inclined faces), by at most e^2 per log step. Penalty: sqrt(lambda) times the change of the log-log slope b_j = a_j / Delta between neighbouring
// intervals, the plateau [0, r_1] counted as one log step (a power law costs nothing). The terms come from one fixed rule and Smith
// tables of the interpolant's basis functions, so that an evaluation costs a few dot products per node instead of
// a new Smith table (docs/fit.md, "Learned densities").
#include <cmath>
#include <vector>

#include "fit/fit_slopes.h"

namespace rb {

// The knots for K samples over the slopes [r_lo, r_hi] a table sees (K >= 6).
std::vector<double> learned_knots(int k, double r_lo, double r_hi);

// How a learned density's steps a_j = ln(W_{j-1} / W_j) are bounded: > 0 (monotone) or in [-2, 50] (free).
enum class DensitySteps { monotone, free };

class LearnedSlopes final : public FitSlopeModel {
 public:
  // knots from learned_knots; smoothness lambda >= 0.
  LearnedSlopes(std::vector<double> knots, double smoothness, DensitySteps steps = DensitySteps::monotone);

  std::string name() const override { return "tabulated"; }
  std::size_t size() const override { return knots_.size() - 2; }
  double lower(std::size_t) const override;
  double upper(std::size_t) const override;
  double step(std::size_t) const override { return 1e-5; }
  std::shared_ptr<const SlopeDistribution> make(const double* x) const override;
  double alpha_sc_ref(const double* x) const override;
  // w_0 .. w_{K-2}, the normalised density at the knots; w_j shares the bound of a_j.
  Report reported(const double* x) const override;
  // The step a_j at a bound of x_j: exp(x) (monotone) or x (free).
  double reported_bound(std::size_t, double x_bound) const override { return step_of(x_bound); }
  std::vector<std::vector<double>> prescan_axes() const override;
  std::size_t penalty_count() const override;
  void penalty(const double* x, double* residuals, double* jacobian) const override;
  std::unique_ptr<FitTermsEvaluator> evaluator(const FitGeometry& geometry) const override;

  std::vector<double> knots() const override { return knots_; }
  double smoothness() const { return smoothness_; }
  DensitySteps steps() const { return steps_; }
  // The step a = ln(W_{j-1} / W_j) of a coordinate x, da/dx, and the coordinate of a step (clamped into the bounds).
  double step_of(double x) const { return steps_ == DensitySteps::free ? x : std::exp(x); }
  double step_derivative(double x) const { return steps_ == DensitySteps::free ? 1.0 : std::exp(x); }
  double coordinate_of_step(double a) const;
  // The raw (unnormalised) sample values W_j of x, the last one 0.
  std::vector<double> values(const double* x) const;
  // Normalised samples and their PCHIP slopes, as TabulatedSlopes holds them.
  void normalised(const double* x, std::vector<double>& w, std::vector<double>& d) const;
  // The coordinates of a density given by its values at the knots (W > 0, decreasing unless the steps are free, the
  // last ignored; steps beyond the bounds are clamped): the
  // start of a fit from another density (a Gaussian, the density of fewer knots).
  std::vector<double> coordinates_of(const std::vector<double>& w) const;
  // The coordinates of the density of a TabulatedSlopes-like radial function sampled at the knots.
  template <class F>
  std::vector<double> coordinates_of_function(const F& w_of_r) const {
    std::vector<double> w;
    for (double r : knots_) w.push_back(w_of_r(r));
    return coordinates_of(w);
  }

 private:
  std::vector<double> knots_;
  double smoothness_ = 0.0;
  DensitySteps steps_ = DensitySteps::monotone;
  double log_step_ = 1.0;  // Delta = ln(r_{j+1} / r_j) of the log-spaced knots
};

}  // namespace rb
