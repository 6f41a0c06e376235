#pragma once
// The slope models the fit can fit, as the solver sees them: a block of solver coordinates with bounds, finite-
// difference steps and a pre-scan grid; the distribution they make; the parameters they report (with the Jacobian
// that carries the covariance to them); a smoothness penalty (learned densities); and the first-order terms of a
// parameter set on the fit's cells (FitTermsEvaluator). Parametric families (gaussian, student_t, two_gaussians)
// are here; the learned density is fit/learned_slopes.h. Reasoning: docs/fit.md.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "model/shadowing.h"
#include "model/slope_distribution.h"
#include "model/vec3.h"

namespace rb {

// One cell whose model value the fit needs (fitted, held out, or part of a weighted Q0).
struct FitCell {
  std::size_t table = 0;  // index of its table in the fit's list
  std::size_t index = 0;  // row-major index in that table
  std::size_t row = 0;    // index of its gamma in FitGeometry::row_theta
  Vec3 w_i;
  double cos3 = 0;        // cos^3(gamma)
};

// What the terms are computed on: the cells of every table, their observers, the incidence angles of the rows and
// the angles at which the rough albedo is computed (Chebyshev nodes in cos(theta) over the rows, interpolated).
struct FitGeometry {
  std::vector<Vec3> observer;          // w_o per table
  std::vector<double> observer_theta;  // its polar angle
  std::vector<double> row_theta;       // gamma of every distinct row
  std::vector<unsigned char> row_used;
  std::vector<FitCell> cells;
  std::vector<double> cheb_cos, cheb_weight;  // empty: the albedo at every used row directly
  ShadowingCombination shadowing = ShadowingCombination::embrechts_eq4;
  double albedo_tolerance = 1e-4;
};

// The first-order terms of one parameter set at unit amplitude: the rough term times cos^3(gamma) per cell, and
// the rough albedo A per row and at every observer (rho_surf = f A).
struct FitTerms {
  std::vector<double> rough, albedo_row, albedo_obs;
};

class FitTermsEvaluator {
 public:
  virtual ~FitTermsEvaluator() = default;
  // Thread-safe: the Jacobian's evaluations run in parallel.
  virtual FitTerms terms(double n, const double* x) const = 0;
};

// The albedo at the rows from its values at the geometry's Chebyshev nodes (barycentric interpolation).
void interpolate_albedo_rows(const FitGeometry& g, const std::vector<double>& at_nodes, std::vector<double>& rows);

class FitSlopeModel {
 public:
  virtual ~FitSlopeModel() = default;
  virtual std::string name() const = 0;
  // The block of solver coordinates.
  virtual std::size_t size() const = 0;
  virtual double lower(std::size_t j) const = 0;
  virtual double upper(std::size_t j) const = 0;
  virtual double step(std::size_t j) const = 0;  // forward-difference step
  virtual std::shared_ptr<const SlopeDistribution> make(const double* x) const = 0;
  // alpha_sc_ref = (pi/4) w(0) of make(x), possibly without building its Smith table.
  virtual double alpha_sc_ref(const double* x) const { return make(x)->energy_consistent_alpha_sc(); }
  // The parameters reported for the block: names, values, d(values)/d(x) row-major [value][coordinate], and the
  // coordinate whose bound each value shares (-1: none).
  struct Report {
    std::vector<std::string> names;
    std::vector<double> values, jacobian;
    std::vector<long> coordinate;
  };
  virtual Report reported(const double* x) const = 0;
  // The bound x_bound of coordinate j in the units the report names it in (a learned density: its step).
  virtual double reported_bound(std::size_t j, double x_bound) const {
    (void)j;
    return x_bound;
  }
  // The slopes r_j of a tabulated density's samples (empty for a parametric family).
  virtual std::vector<double> knots() const { return {}; }
  // The pre-scan: per coordinate the values tried (their Cartesian product).
  virtual std::vector<std::vector<double>> prescan_axes() const = 0;
  // Smoothness penalty residuals and their Jacobian [residual][coordinate] (jacobian may be null).
  virtual std::size_t penalty_count() const { return 0; }
  virtual void penalty(const double* x, double* residuals, double* jacobian) const {
    (void)x;
    (void)residuals;
    (void)jacobian;
  }
  // Default: the model's own rough term and rough albedo (integrate/rho_surf.h) with a fixed rule.
  virtual std::unique_ptr<FitTermsEvaluator> evaluator(const FitGeometry& geometry) const;
};

// The parametric families, by name: "gaussian" (coordinate ln s), "student_t" (ln s, nu in [1.6, 40]: nu > 3/2 for a
// finite Lambda, the Gaussian to O(1/nu) beyond), "two_gaussians" (ln s, smooth_weight c in [0, 0.95], smooth_ratio
// in [1.5, 40]: Gaussian(s) with weight 1 - c and Gaussian(ratio s) with weight c); s in [0.05, 20]. nullptr for
// another name.
std::unique_ptr<FitSlopeModel> parametric_slope_model(const std::string& name);

}  // namespace rb
