#pragma once
// The least-squares problem of one fit, inside fit/: the cells of every table with their measured values, the
// layout of the solver's coordinates x = (n, f, alpha_v, [volume roughness], [single-scattering share], [its
// phase asymmetry], slope block), the residuals (log or Q0-weighted per fitted cell, optional S1 and Q0 terms per table, the slope model's
// penalty, the optional prior of the index) and one Ceres solve within the bounds. Why each piece is as it is:
// docs/fit.md.
#include <memory>
#include <utility>
#include <vector>

#include <ceres/ceres.h>

#include "fit/fit_rtable.h"
#include "fit/fit_slopes.h"

namespace rb::fit_detail {

// The S1 and Q0 terms of one table: the cells of r(beta 0, tan 2) and r(0, 0), the trapezoid weight of every
// tabulated cell in Q0, and the measured values.
struct TableFigures {
  long s1_num = -1, s1_den = -1;
  std::vector<std::pair<std::size_t, double>> q0;
  double s1_measured = 0, q0_measured = 0;
};

struct Problem {
  FitOptions options;
  const FitSlopeModel* slopes = nullptr;
  FitGeometry geometry;
  std::vector<double> measured;       // per cell of the geometry
  std::vector<double> weight;         // q0_weighted: the factor of (r - m) / m
  std::vector<unsigned char> role;    // 1 fitted, 2 held out, 0 only in an S1 or Q0 term
  std::vector<double> lobe_ratio;     // s / t of the rough-diffuse lobe per cell (model/volume_rough_diffuse.h)
  std::vector<double> single_lobe;    // the isotropic single-scattering lobe per cell (model/volume_single_scattering.h)
  std::vector<double> single_cos;     // cos T, the cell's scattering angle, for the phase function
  std::vector<std::size_t> fitted;    // the cells of role 1
  std::vector<TableFigures> figures;  // per table
  bool rough_diffuse = false, single_scattering = false, phase_asymmetry = false;
  // Ceres stops when the cost changes by less than this fraction in an iteration.
  double function_tolerance = 1e-12;
  std::unique_ptr<FitTermsEvaluator> evaluator;

  static constexpr std::size_t kN = 0, kF = 1, kAlphaV = 2, kSigma = 3;
  // The single-scattering share after the roughness (when both are fitted).
  std::size_t single_index() const { return rough_diffuse ? 4 : 3; }
  // The phase function's asymmetry right after the share.
  std::size_t phase_index() const { return single_index() + 1; }
  std::size_t slope_offset() const {
    return 3 + (rough_diffuse ? 1 : 0) + (single_scattering ? 1 : 0) + (phase_asymmetry ? 1 : 0);
  }
  std::size_t n_params() const { return slope_offset() + slopes->size(); }
  std::size_t n_extra() const;
  std::size_t n_prior() const { return options.index_prior_sigma > 0.0 ? 1 : 0; }
  std::size_t n_residuals() const { return fitted.size() + n_extra() + slopes->penalty_count() + n_prior(); }
  double lower(std::size_t j) const;
  double upper(std::size_t j) const;
  // The coordinates computed by finite differences: n and the slope block.
  std::vector<std::size_t> nonlinear() const;
};

// Bounds of n and the closed-form amplitudes.
inline constexpr double kNMin = 1.2, kNMax = 3.0;

// Cells, roles, weights and geometry of the tables (the evaluator is set by the caller). Throws
// std::invalid_argument for a table whose r does not match its grid or too few usable cells.
Problem make_problem(const std::vector<MeasuredTable>& tables, const FitOptions& options, const FitSlopeModel& slopes);

// The terms of x (its n and slope block).
FitTerms terms_of(const Problem& p, const double* x);
// r of every cell for x with terms t.
std::vector<double> cell_values(const Problem& p, const FitTerms& t, const double* x);
// The residuals of x with terms t: fitted cells, S1/Q0 terms, penalty, prior of n (in this order).
std::vector<double> residuals_of(const Problem& p, const FitTerms& t, const double* x);
// 1/2 sum of the plain squares of residuals_of.
double plain_cost(const Problem& p, const FitTerms& t, const double* x);

// One Ceres run from x (in place) within the bounds, `held` coordinates fixed. The problem is returned for the
// covariance; x must outlive it.
std::unique_ptr<ceres::Problem> solve(const Problem& p, std::vector<double>& x, int max_iterations,
                                      ceres::Solver::Summary* summary, int* evaluations,
                                      const std::vector<int>& held = {});

// The residuals and the Jacobian (row-major [residual][coordinate]) at x, as the solver sees them.
void jacobian_at(const Problem& p, const std::vector<double>& x, std::vector<double>& residuals,
                 std::vector<double>& jacobian, int* evaluations);

// The coordinates on their bounds (within 1e-6 of the range).
std::vector<int> coordinates_at_bound(const Problem& p, const std::vector<double>& x);

// Which bound coordinate j of x sits on: within 1e-6 of its range of the lower (checked first) or the upper one.
enum class BoundSide { none, lower, upper };
BoundSide bound_side(const Problem& p, const double* x, std::size_t j);

}  // namespace rb::fit_detail
