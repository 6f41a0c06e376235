#pragma once
// Least-squares fit of the first-order model, eq. (1), to measured r-tables: one parameter set for one or several
// tables (observation angles). Fitted: n, alpha_sc = f alpha_sc_ref (f <= 1 is the energy constraint), alpha_v, the
// roughness of a rough-diffuse volume lobe (model/volume_lobe.h) when asked for, and the slope model's parameters:
// a parametric family (fit/fit_slopes.h) or a learned density (fit/learned_slopes.h) whose number of knots is
// chosen by an information criterion. Deterministic: a fixed pre-scan, then Ceres from the best starts.
// Uncertainties from the covariance scaled by the residual variance; parameters on a bound are flagged and named.
// The parametrisation, residuals, losses, knot choice, penalty and covariance: docs/fit.md.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grids/measured_table.h"
#include "integrate/road_integrals.h"
#include "model/embrechts.h"

namespace rb {

enum class FitResidual { log_r, q0_weighted };
enum class FitLoss { none, huber, cauchy };

std::string fit_residual_name(FitResidual r);
std::string fit_loss_name(FitLoss l);

// Names accepted by FitOptions::slope_model: "gaussian", "student_t", "two_gaussians" (fit/fit_slopes.h) and
// "tabulated" (the learned density, fit/learned_slopes.h).
std::vector<std::string> fit_slope_model_names();
// Throws std::invalid_argument (listing the valid names) for an unknown name.
void check_fit_slope_model(const std::string& name);

// A starting point given by the caller in place of the pre-scan (e.g. an atlas entry near the measured table):
// Gaussian slopes of roughness s, f = alpha_sc / alpha_sc_ref, a Lambertian volume term.
struct FitStartPoint {
  double n = 1.5, f = 1.0, alpha_v = 0.1, s = 1.0;
};

struct FitOptions {
  FitResidual residual = FitResidual::log_r;
  FitLoss loss = FitLoss::none;
  double loss_scale = 0.1;              // scale of the robust loss, in residual units
  std::string slope_model = "gaussian";
  ShadowingCombination shadowing = ShadowingCombination::embrechts_eq4;
  VolumeLobeType volume = VolumeLobeType::lambertian;  // rough_diffuse: its roughness is fitted in [0, 1]
  bool single_scattering = false;  // also fit the share t in [0, 1] of the single-scattering volume lobe
  // With single_scattering: also fit the asymmetry g in [-0.95, 0.95] of its Henyey-Greenstein phase function.
  bool phase_asymmetry = false;
  // Learned density: knots = 0 lets the fit choose among knot_candidates (information criterion, docs/fit.md);
  // smoothness < 0 takes the default penalty weight.
  int knots = 0;
  std::vector<int> knot_candidates{6, 9, 13, 20};
  // Learned density: after the monotone fit at the chosen K, release its steps (model/learned_slopes.h, free steps):
  // it may then rise again between knots where the table asks for a shoulder.
  bool free_density_steps = false;
  double smoothness = -1.0;
  // Extra residuals weight * ln(S1_model / S1_measured) and weight * ln(Q0_model / Q0_measured) per table.
  double weight_s1 = 0.0, weight_q0 = 0.0;
  // index_prior_sigma > 0: a Gaussian prior n ~ N(index_prior_mean, index_prior_sigma^2) (docs/fit.md).
  double index_prior_mean = 1.6, index_prior_sigma = 0.0;
  // > 0: the usable cells counted in row-major order, table after table; cell c is held out (not fitted, only
  // compared) when c % holdout == holdout_offset. Offsets 0 .. holdout - 1 are the folds of a cross-validation.
  int holdout = 0;
  int holdout_offset = 1;
  double albedo_tolerance = 1e-4;       // relative accuracy of the rough albedo during the fit
  int starts = 3;                       // refined starting points (best of the pre-scan grid)
  // Non-empty: these points (clamped to the bounds, in increasing cost) replace the pre-scan grid; the best
  // `starts` of them are refined. Only with slope_model "gaussian" and a Lambertian volume (std::invalid_argument).
  std::vector<FitStartPoint> start_points;
  int max_iterations = 100;             // per start
  int threads = 1;                      // threads for the model evaluations (results do not depend on it)
};

struct FitParameter {
  std::string name;   // "n", "s", "alpha_sc", "alpha_v", "f" (= alpha_sc / alpha_sc_ref), "volume_roughness",
                      // "volume_single_scattering", "volume_phase_asymmetry", shape names, "w_j" (learned density at knot j)
  double value = 0;
  double sigma = 0;   // 1-sigma from the scaled covariance (NaN if the covariance could not be computed)
  bool at_bound = false;
  std::string bound;  // when at_bound: "lower" or "upper"
  std::string bound_note;  // when at_bound: which bound, e.g. "lower bound 1.2"
};

struct FitStart {
  std::vector<double> x0;      // starting point in solver coordinates
  double initial_cost = 0, final_cost = 0;
  int iterations = 0;
  bool usable = false;         // Ceres reported a usable solution
};

// The deltas of road luminance between the fitted and the measured table for a road description (average
// luminance, overall and longitudinal uniformity, relative), as a road-luminance calculation reports them.
struct RoadLuminanceDeltas {
  std::string road;          // what was computed (the road description's name)
  double delta_L_avg = 0, delta_U0 = 0, delta_Ul = 0;
};
// The hook through which a fit report compares road luminances: given the fitted and the measured table (same
// grid and observation angle), the deltas, or nullopt when the table cannot be used (e.g. another angle).
using RoadLuminanceCompare =
    std::function<std::optional<RoadLuminanceDeltas>(const MeasuredTable& fitted, const MeasuredTable& measured)>;

// What the fit says about one of its tables.
struct FitTableReport {
  MeasuredTable measured;                 // as given
  MeasuredTable fitted;                   // the model (full accuracy) on the measured grid, NaN where not tabulated
  std::vector<double> relative_residual;  // fitted / measured - 1 per cell (NaN where not tabulated)
  std::vector<unsigned char> used;        // 1 = fitted, 2 = held out, 0 = not compared
  int n_residuals = 0;                    // cells fitted
  double rms_log_error = 0;               // sqrt(mean ln^2(fitted / measured)) over the fitted cells
  double rms_relative_error = 0;          // sqrt(mean (fitted / measured - 1)^2)
  double max_relative_error = 0;          // max |fitted / measured - 1|
  double holdout_rms_log_error = 0;       // over the held-out cells (NaN without a hold-out)
  int n_holdout = 0;
  RoadIntegrals measured_integrals, fitted_integrals;  // trapezoidal rule over the measured staircase
  std::optional<RoadLuminanceDeltas> road;
};

// One candidate number of knots of a learned density.
struct KnotCandidate {
  int knots = 0;
  double rms_log_error = 0;          // over the fitted cells of all tables (fit-internal model)
  double holdout_rms_log_error = 0;  // NaN without a hold-out
  double effective_parameters = 0;   // trace of the hat matrix (the penalty makes it < the count)
  double criterion = 0;              // AICc; the smallest wins
  double seconds = 0;
};

struct FitResult {
  std::string slope_model;
  SurfaceParams surface;                 // fitted: ior.n, alpha_sc (set), alpha_v, volume; alpha_s = 0, k = 0
  std::shared_ptr<const SlopeDistribution> slopes;  // the fitted distribution
  std::vector<FitParameter> parameters;  // n, [s], alpha_sc, alpha_v, f, [volume_roughness], slope block...
  std::vector<std::string> covariance_names;  // the order of `covariance` (parameters without "f")
  std::vector<double> covariance;        // row-major, scaled by residual_variance
  bool covariance_ok = false;

  std::vector<FitTableReport> tables;    // one per measured table, in the order given
  std::vector<KnotCandidate> knot_candidates;  // learned density: every K tried (empty otherwise)
  std::vector<double> knots;             // learned density: its slopes r_j (empty otherwise)

  int n_residuals = 0;                   // fitted cells of all tables
  double cost = 0;                       // 1/2 sum of the (robustified) residuals squared, penalty included
  double residual_variance = 0;          // sum e^2 / (N - p_eff) over the cells
  double rms_log_error = 0;              // over every fitted cell of every table
  double max_relative_error = 0;
  std::vector<FitStart> starts;
  int best_start = -1;
  int model_evaluations = 0;             // parameter sets for which the terms were computed
  double wall_time_s = 0;
  // FitOptions::single_scattering was asked for, but the share sat on its bound 0: this is the fit without it (and
  // without the phase function's asymmetry, which acts only through the share).
  bool single_scattering_dropped = false;
  bool phase_asymmetry_dropped = false;  // ... and FitOptions::phase_asymmetry was asked for too
  // A rough_diffuse volume was asked for, but its roughness ended on 0 (eq. (1)'s Lambertian lobe exactly): this is
  // the fit of the Lambertian lobe (options.volume says lambertian).
  bool volume_roughness_dropped = false;
  FitOptions options;

  // The fitted model (full accuracy; for r-tables at other observation angles).
  EmbrechtsModel model() const { return EmbrechtsModel(surface, slopes); }
  // The parameters at a bound with their notes, e.g. "n (lower bound 1.2)"; empty if none.
  std::vector<std::string> parameters_at_bound() const;
};

// The volume lobe a fit fitted, as the reports name it: "lambertian", "rough_diffuse", with " + single_scattering"
// (" + single_scattering (Henyey-Greenstein g)") when its share (and asymmetry) was fitted, with a note for a
// roughness or a share dropped at 0.
std::string fit_volume_name(const FitResult& fit);

// Fits the tabulated (non-NaN) cells of every table; with FitResidual::log_r, cells <= 0 are skipped. The model is
// evaluated at each table's own grid and observation angle. Throws std::invalid_argument when the tables have
// fewer usable cells than parameters + 1, a table's r does not match its grid, or an unknown slope model or knot
// count is requested.
FitResult fit_rtables(const std::vector<MeasuredTable>& tables, const FitOptions& options = {});
// One table.
FitResult fit_rtable(const MeasuredTable& table, const FitOptions& options = {});

// The model's r on an arbitrary grid (absolute sr^-1, row-major [i_tan * n_beta + j_beta]) from a full-accuracy
// rho_surf table: what a fit compares against, for tests and exports.
std::vector<double> model_r_on_grid(const EmbrechtsModel& model, const std::vector<double>& tan_gamma,
                                    const std::vector<double>& beta_deg, double observation_angle_deg);

// Fills FitTableReport::road of every table from the hook (the road-luminance calculation of a road description).
void compare_road_luminance(FitResult& fit, const RoadLuminanceCompare& compare);

// Multi-line human-readable report: parameters with uncertainties, the parameters at a bound, the knots tried,
// per table the errors, Q0/Qd/S1/S2 and class measured vs fitted, the road-luminance deltas when compared, and
// (unless brief) the table's residual map in percent: beta across, tan gamma down, '.' = not tabulated,
// 'h' before a value = held out.
std::string format_fit_report(const FitResult& fit, bool brief = false);

}  // namespace rb
