#include "fit/fit_rtable.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <stdexcept>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "fit/fit_problem.h"
#include "fit/fit_slopes.h"
#include "fit/learned_slopes.h"
#include "grids/rtable.h"
#include "integrate/rho_surf.h"
#include "model/geometry.h"
#include "parallel/stopwatch.h"

namespace rb {

using fit_detail::Problem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Default smoothness of a learned density: the 5-fold cross-validation over the cells of the six CIE tables
// (scripts/fit-penalty-study.sh, docs/fit-data/penalty-study.md) is flat from 1e-2 to 1e-1 and falls into poorer
// minima below; a weight at its small end biases the density least.
constexpr double kDefaultSmoothness = 1e-2;

// A point of the pre-scan and its cost.
struct Candidate {
  std::vector<double> x;
  double cost;
};

// Which (share, asymmetry) pairs of the single-scattering lobe a pre-scan tries: all, or only forward scatterers
// (the second path of a learned density with the asymmetry fitted).
enum class StartGroup { all, forward };

// The pairs: isotropic scatterers, and with the asymmetry fitted also backward ones and a small share of strongly
// forward ones (the shapes the CIE tables take, docs/fit.md "Two paths with the phase asymmetry").
std::vector<std::pair<double, double>> single_scattering_grid(const Problem& p, StartGroup group) {
  if (!p.single_scattering) return {{0.0, 0.0}};
  if (!p.phase_asymmetry) return {{0.0, 0.0}, {0.25, 0.0}, {0.5, 0.0}};
  std::vector<std::pair<double, double>> out;
  if (group != StartGroup::forward)
    out.insert(out.end(), {{0.0, 0.0}, {0.25, 0.0}, {0.5, 0.0}, {0.25, -0.3}, {0.5, -0.3}});
  out.insert(out.end(), {{0.25, 0.5}, {0.05, 0.85}});
  return out;
}

// The best (f, alpha_v, sigma, t, g) of a fixed grid for the terms t, into x (whose n and slope block are set).
Candidate best_amplitudes(const Problem& p, const FitTerms& t, std::vector<double> x, StartGroup group) {
  static const std::vector<double> f_grid{0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 0.85, 1.0};
  std::vector<double> av_grid;
  for (int i = 0; i <= 20; ++i) av_grid.push_back(std::pow(10.0, -2.5 + 2.5 * i / 20.0));
  const std::vector<double> sigma_grid = p.rough_diffuse ? std::vector<double>{0.0, 0.25, 0.5, 0.75, 1.0}
                                                         : std::vector<double>{0.0};
  Candidate best{x, std::numeric_limits<double>::infinity()};
  for (const auto& [share, g] : single_scattering_grid(p, group))
    for (double sigma : sigma_grid)
      for (double f : f_grid)
        for (double av : av_grid) {
          x[Problem::kF] = f;
          x[Problem::kAlphaV] = av;
          if (p.rough_diffuse) x[Problem::kSigma] = sigma;
          if (p.single_scattering) x[p.single_index()] = share;
          if (p.phase_asymmetry) x[p.phase_index()] = g;
          const double cost = fit_detail::plain_cost(p, t, x.data());
          if (cost < best.cost) best = {x, cost};
        }
  return best;
}

// The deterministic pre-scan: every n of a fixed grid and every slope point (the slope model's axes, or the given
// points), each with its best amplitudes (single scattering from `group`); in increasing cost (ties in scan order).
std::vector<Candidate> prescan(const Problem& p, const std::vector<std::vector<double>>& slope_points, FitResult& res,
                               StartGroup group = StartGroup::all) {
  const std::vector<double> n_grid{1.4, 1.7, 2.2};
  const std::size_t n_scan = n_grid.size() * slope_points.size();
  std::vector<Candidate> cand(n_scan);
#pragma omp parallel for schedule(dynamic) num_threads(std::max(1, p.options.threads))
  for (int c = 0; c < static_cast<int>(n_scan); ++c) {
    const std::size_t ci = static_cast<std::size_t>(c);
    std::vector<double> x(p.n_params(), 0.0);
    x[Problem::kN] = n_grid[ci % n_grid.size()];
    const std::vector<double>& sp = slope_points[ci / n_grid.size()];
    std::copy(sp.begin(), sp.end(), x.begin() + static_cast<long>(p.slope_offset()));
    cand[ci] = best_amplitudes(p, fit_detail::terms_of(p, x.data()), x, group);
  }
  res.model_evaluations += static_cast<int>(n_scan);
  std::vector<std::size_t> order(n_scan);
  for (std::size_t i = 0; i < n_scan; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return cand[a].cost < cand[b].cost; });
  std::vector<Candidate> sorted;
  for (std::size_t i : order) sorted.push_back(cand[i]);
  return sorted;
}

// The caller's starting points in place of the pre-scan: each clamped into the bounds, in increasing cost (ties in
// the given order).
std::vector<Candidate> given_starts(const Problem& p, const std::vector<FitStartPoint>& points, FitResult& res) {
  std::vector<Candidate> cand(points.size());
#pragma omp parallel for schedule(dynamic) num_threads(std::max(1, p.options.threads))
  for (int c = 0; c < static_cast<int>(points.size()); ++c) {
    const FitStartPoint& q = points[static_cast<std::size_t>(c)];
    std::vector<double> x(p.n_params(), 0.0);
    x[Problem::kN] = q.n;
    x[Problem::kF] = q.f;
    x[Problem::kAlphaV] = q.alpha_v;
    x[p.slope_offset()] = std::log(q.s);
    for (std::size_t j = 0; j < x.size(); ++j) x[j] = std::clamp(x[j], p.lower(j), p.upper(j));
    cand[static_cast<std::size_t>(c)] = {x, fit_detail::plain_cost(p, fit_detail::terms_of(p, x.data()), x.data())};
  }
  res.model_evaluations += static_cast<int>(points.size());
  std::stable_sort(cand.begin(), cand.end(), [](const Candidate& a, const Candidate& b) { return a.cost < b.cost; });
  return cand;
}

// The Cartesian product of the slope model's pre-scan axes (first axis fastest).
std::vector<std::vector<double>> cartesian(const std::vector<std::vector<double>>& axes) {
  std::size_t count = 1;
  for (const auto& a : axes) count *= a.size();
  std::vector<std::vector<double>> out;
  for (std::size_t index = 0; index < count; ++index) {
    std::vector<double> v;
    std::size_t i = index;
    for (const auto& a : axes) {
      v.push_back(a[i % a.size()]);
      i /= a.size();
    }
    out.push_back(v);
  }
  return out;
}

// The refined optimum: its x (kept alive for the covariance) and the Ceres problem.
struct Refined {
  std::unique_ptr<std::vector<double>> x;
  std::unique_ptr<ceres::Problem> problem;
  std::vector<int> held;
  double cost = 0;
};

// Screening: every start gets a few iterations (enough to fall into its basin), then the best one is refined to
// convergence, a coordinate that ended on its bound held there. Deterministic: fixed order, ties keep the earlier.
Refined refine(const Problem& p, const std::vector<Candidate>& cand, int n_starts, FitResult& res) {
  n_starts = std::clamp(n_starts, 1, static_cast<int>(cand.size()));
  constexpr int kScreenIterations = 12;
  std::vector<std::vector<double>> screened;
  int best = -1;
  double best_screen = std::numeric_limits<double>::infinity();
  const std::size_t first = res.starts.size();
  for (int si = 0; si < n_starts; ++si) {
    std::vector<double> x = cand[static_cast<std::size_t>(si)].x;
    FitStart start;
    start.x0 = x;
    ceres::Solver::Summary summary;
    if (n_starts > 1)
      fit_detail::solve(p, x, std::min(kScreenIterations, p.options.max_iterations), &summary, &res.model_evaluations);
    else
      summary.initial_cost = summary.final_cost = cand[0].cost;
    start.initial_cost = summary.initial_cost;
    start.final_cost = summary.final_cost;
    start.iterations = static_cast<int>(summary.iterations.size());
    start.usable = n_starts == 1 || summary.IsSolutionUsable();
    res.starts.push_back(start);
    screened.push_back(x);
    if (start.usable && summary.final_cost < best_screen) {
      best_screen = summary.final_cost;
      best = si;
    }
  }
  if (best < 0) throw std::runtime_error("fit_rtable: no start gave a usable solution");
  res.best_start = static_cast<int>(first) + best;
  FitStart& chosen = res.starts[first + static_cast<std::size_t>(best)];
  Refined out;
  out.x = std::make_unique<std::vector<double>>(screened[static_cast<std::size_t>(best)]);
  ceres::Solver::Summary summary;
  out.problem = fit_detail::solve(p, *out.x, p.options.max_iterations, &summary, &res.model_evaluations);
  if (!summary.IsSolutionUsable()) throw std::runtime_error("fit_rtable: the refinement gave no usable solution");
  // A coordinate that ended on its bound is held there and the others re-converged: the projected steps of a
  // bounded Levenberg-Marquardt crawl along an active bound, so this finds the optimum on that face properly.
  out.held = fit_detail::coordinates_at_bound(p, *out.x);
  if (!out.held.empty() && out.held.size() < p.n_params()) {
    chosen.iterations += static_cast<int>(summary.iterations.size());
    out.problem = fit_detail::solve(p, *out.x, p.options.max_iterations, &summary, &res.model_evaluations, out.held);
  }
  chosen.final_cost = summary.final_cost;
  chosen.iterations += static_cast<int>(summary.iterations.size());
  out.cost = summary.final_cost;
  return out;
}

// The effective number of parameters, trace of (J^T J)^-1 J_d^T J_d over the free coordinates (J: every residual,
// J_d: the data rows; equal to the count without a penalty), and the data's sum of squares.
struct Complexity {
  double effective = 0, rss = 0;
  std::size_t n = 0;
};
Complexity complexity(const Problem& p, const std::vector<double>& x, const std::vector<int>& held, int* evaluations) {
  std::vector<double> res, jac;
  fit_detail::jacobian_at(p, x, res, jac, evaluations);
  const std::size_t np = p.n_params(), nr = p.n_residuals(), nd = p.fitted.size();
  std::vector<std::size_t> free;
  for (std::size_t j = 0; j < np; ++j)
    if (std::find(held.begin(), held.end(), static_cast<int>(j)) == held.end()) free.push_back(j);
  Eigen::MatrixXd J(nr, free.size());
  for (std::size_t i = 0; i < nr; ++i)
    for (std::size_t c = 0; c < free.size(); ++c) J(i, c) = jac[i * np + free[c]];
  const Eigen::MatrixXd A = J.transpose() * J;
  const Eigen::MatrixXd Jd = J.topRows(static_cast<long>(nd));
  const Eigen::MatrixXd B = Jd.transpose() * Jd;
  Complexity c;
  c.effective = A.completeOrthogonalDecomposition().solve(B).trace();
  for (std::size_t i = 0; i < nd; ++i) c.rss += res[i] * res[i];
  c.n = nd;
  return c;
}

// AICc of a least-squares fit with `effective` parameters.
double aicc(const Complexity& c) {
  const double n = static_cast<double>(c.n), k = c.effective;
  const double tail = n - k - 1.0 > 0.0 ? 2.0 * k * (k + 1.0) / (n - k - 1.0) : std::numeric_limits<double>::infinity();
  return n * std::log(c.rss / n) + 2.0 * k + tail;
}

// The rms log error of the fit-internal model over the held-out cells (NaN without any).
double holdout_rms(const Problem& p, const std::vector<double>& x) {
  const std::vector<double> r = fit_detail::cell_values(p, fit_detail::terms_of(p, x.data()), x.data());
  double s = 0.0;
  int count = 0;
  for (std::size_t k = 0; k < r.size(); ++k)
    if (p.role[k] == 2) {
      s += std::pow(std::log(std::max(r[k], 1e-300) / p.measured[k]), 2);
      ++count;
    }
  return count ? std::sqrt(s / count) : kNaN;
}

// One fitted problem: the problem itself, its slope model and optimum.
struct Solution {
  std::unique_ptr<FitSlopeModel> slopes;
  std::unique_ptr<Problem> problem;
  Refined refined;
  Complexity complexity;
};

std::unique_ptr<Problem> new_problem(const std::vector<MeasuredTable>& tables, const FitOptions& options,
                                     const FitSlopeModel& slopes) {
  auto p = std::make_unique<Problem>(fit_detail::make_problem(tables, options, slopes));
  p->evaluator = slopes.evaluator(p->geometry);
  return p;
}

// A parametric family: pre-scan over its grid, refinement from the best starts.
Solution fit_parametric(const std::vector<MeasuredTable>& tables, const FitOptions& options, FitResult& res) {
  Solution s;
  s.slopes = parametric_slope_model(options.slope_model);
  s.problem = new_problem(tables, options, *s.slopes);
  if (!options.start_points.empty() && (options.slope_model != "gaussian" || s.problem->rough_diffuse ||
                                         s.problem->single_scattering || s.problem->phase_asymmetry))
    throw std::invalid_argument("given starting points (an atlas) apply to Gaussian slopes with a Lambertian volume only");
  const std::vector<Candidate> cand = options.start_points.empty()
                                          ? prescan(*s.problem, cartesian(s.slopes->prescan_axes()), res)
                                          : given_starts(*s.problem, options.start_points, res);
  s.refined = refine(*s.problem, cand, options.starts, res);
  s.complexity = complexity(*s.problem, *s.refined.x, s.refined.held, &res.model_evaluations);
  return s;
}

// The facet slopes tan(alpha) the fitted cells see: the range of a learned density's knots.
std::pair<double, double> slope_range(const Problem& p) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (std::size_t k : p.fitted) {
    const FitCell& c = p.geometry.cells[k];
    const Vec3 h = c.w_i + p.geometry.observer[c.table];
    const double t = std::sqrt(h.x * h.x + h.y * h.y) / h.z;
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  lo = std::max(lo, 1e-3);
  hi = std::max(hi, 2.0 * lo);
  return {lo, hi};
}

// Ceres' relative cost change at which a learned density's refinement stops: its many weakly determined samples
// would otherwise spend hundreds of iterations on changes far below the table's error.
constexpr double kLearnedFunctionTolerance = 1e-8;

// The start shapes of a learned density: Gaussian and GGX-like (1 + s^2 r^2)^-2 profiles over a range of s.
std::vector<std::vector<double>> learned_start_shapes(const LearnedSlopes& m) {
  std::vector<std::vector<double>> out;
  for (double s : {0.5, 0.8, 1.2, 1.8, 2.7, 4.0}) {
    out.push_back(m.coordinates_of_function([s](double r) { return std::exp(-s * s * r * r); }));
    out.push_back(m.coordinates_of_function([s](double r) { return std::pow(1.0 + s * s * r * r, -2.0); }));
  }
  return out;
}

// The learned density with K knots, started from `from` (the solution with fewer knots), or from the pre-scan's
// points of `group`.
Solution fit_learned_k(const std::vector<MeasuredTable>& tables, const FitOptions& options, int k,
                       std::pair<double, double> range, const Solution* from, StartGroup group, FitResult& res) {
  Solution s;
  const double lambda = options.smoothness >= 0.0 ? options.smoothness : kDefaultSmoothness;
  auto learned = std::make_unique<LearnedSlopes>(learned_knots(k, range.first, range.second), lambda);
  const LearnedSlopes& m = *learned;
  s.slopes = std::move(learned);
  s.problem = new_problem(tables, options, m);
  s.problem->function_tolerance = kLearnedFunctionTolerance;
  std::vector<Candidate> cand;
  if (from) {
    // The previous density at the new knots (both on the same range, so it is positive at every new knot below
    // the last), and the previous amplitudes.
    std::vector<double> x(from->refined.x->begin(), from->refined.x->begin() + static_cast<long>(s.problem->slope_offset()));
    const auto prev = from->slopes->make(from->refined.x->data() + from->problem->slope_offset());
    const std::vector<double> coords = m.coordinates_of_function([&](double r) { return prev->slope_pdf(r, 0.0); });
    x.insert(x.end(), coords.begin(), coords.end());
    cand.push_back({x, 0.0});
    s.refined = refine(*s.problem, cand, 1, res);
  } else {
    cand = prescan(*s.problem, learned_start_shapes(m), res, group);
    s.refined = refine(*s.problem, cand, options.starts, res);
  }
  s.complexity = complexity(*s.problem, *s.refined.x, s.refined.held, &res.model_evaluations);
  return s;
}

// The figures of a learned density's solution with k knots (without its time).
KnotCandidate knot_candidate(const Solution& s, int k, const FitOptions& options) {
  KnotCandidate kc;
  kc.knots = k;
  kc.rms_log_error = std::sqrt(s.complexity.rss / std::max<std::size_t>(s.complexity.n, 1));
  if (options.residual != FitResidual::log_r) kc.rms_log_error = kNaN;
  kc.holdout_rms_log_error = holdout_rms(*s.problem, *s.refined.x);
  kc.effective_parameters = s.complexity.effective;
  kc.criterion = aicc(s.complexity);
  return kc;
}

// The index of the smallest criterion among rows [from, to) (the first of equal ones), or `to` for none.
std::size_t best_knot_candidate(const std::vector<KnotCandidate>& rows, std::size_t from, std::size_t to) {
  std::size_t best = to;
  for (std::size_t i = from; i < to; ++i)
    if (best == to || rows[i].criterion < rows[best].criterion) best = i;
  return best;
}

// The learned density from the pre-scan's points of `group`: every candidate K in increasing order, each started
// from the one before, the smallest AICc chosen (docs/fit.md, "Learned densities"); their rows are appended to
// res.knot_candidates.
Solution fit_learned_path(const std::vector<MeasuredTable>& tables, const FitOptions& options, StartGroup group,
                          FitResult& res) {
  std::vector<int> ks = options.knots > 0 ? std::vector<int>{options.knots} : options.knot_candidates;
  std::sort(ks.begin(), ks.end());
  ks.erase(std::unique(ks.begin(), ks.end()), ks.end());
  // The knots' range from the cells that are fitted (any slope model gives the same cells).
  const auto probe = parametric_slope_model("gaussian");
  const std::pair<double, double> range = slope_range(fit_detail::make_problem(tables, options, *probe));
  std::vector<Solution> solutions;
  const std::size_t first = res.knot_candidates.size();
  for (int k : ks) {
    const auto t0 = std::chrono::steady_clock::now();
    solutions.push_back(
        fit_learned_k(tables, options, k, range, solutions.empty() ? nullptr : &solutions.back(), group, res));
    res.knot_candidates.push_back(knot_candidate(solutions.back(), k, options));
    res.knot_candidates.back().seconds = seconds_since(t0);
  }
  return std::move(solutions[best_knot_candidate(res.knot_candidates, first, res.knot_candidates.size()) - first]);
}

// The chosen knot candidate of res (the smallest criterion), or null without one.
KnotCandidate* chosen_knot_candidate(FitResult& res) {
  auto& rows = res.knot_candidates;
  const std::size_t best = best_knot_candidate(rows, 0, rows.size());
  return best < rows.size() ? &rows[best] : nullptr;
}

// s refined again from x on `problem` (one start), its complexity, and the chosen knot candidate's figures with it.
void refine_again(std::unique_ptr<Problem> problem, const std::vector<double>& x, const FitOptions& options,
                  Solution& s, FitResult& res) {
  problem->function_tolerance = s.problem->function_tolerance;
  const std::vector<Candidate> cand{{x, 0.0}};
  Refined refined = refine(*problem, cand, 1, res);
  s.refined = std::move(refined);  // before the problem its solver referred to goes
  s.problem = std::move(problem);
  s.complexity = complexity(*s.problem, *s.refined.x, s.refined.held, &res.model_evaluations);
  if (KnotCandidate* chosen = chosen_knot_candidate(res)) {
    const double seconds = chosen->seconds;
    *chosen = knot_candidate(s, chosen->knots, options);
    chosen->seconds = seconds;
  }
}

// The isotropic path's solution with the asymmetry released: the same density and amplitudes with g = 0, refined
// with g free; the chosen K's row of res then gives the released solution's figures.
void release_asymmetry(const std::vector<MeasuredTable>& tables, const FitOptions& options, Solution& s,
                       FitResult& res) {
  auto problem = new_problem(tables, options, *s.slopes);
  std::vector<double> x = *s.refined.x;
  x.insert(x.begin() + static_cast<long>(problem->phase_index()), 0.0);
  refine_again(std::move(problem), x, options, s, res);
}

// A rough-diffuse lobe whose roughness ended on 0 is eq. (1)'s Lambertian lobe exactly: the solution becomes the
// fit of that lobe, x without sigma refined from there (it is the optimum on that face already: the refinement
// held sigma on its bound and re-converged the others), with one parameter fewer and none at a bound because of it.
void drop_zero_roughness(const std::vector<MeasuredTable>& tables, Solution& s, FitResult& res) {
  const Problem& p = *s.problem;
  if (!p.rough_diffuse) return;
  if (fit_detail::bound_side(p, s.refined.x->data(), Problem::kSigma) != fit_detail::BoundSide::lower) return;
  FitOptions reduced = p.options;
  reduced.volume = VolumeLobeType::lambertian;
  std::vector<double> x = *s.refined.x;
  x.erase(x.begin() + static_cast<long>(Problem::kSigma));
  refine_again(new_problem(tables, reduced, *s.slopes), x, reduced, s, res);
  res.options.volume = VolumeLobeType::lambertian;
  res.volume_roughness_dropped = true;
}

// A learned density with free steps: the monotone solution at the chosen K (the density sampled at its own knots
// gives its steps), refined again with the steps free, so that it can rise again where the table asks for a
// shoulder; it starts from the monotone optimum, so it never fits worse.
void release_steps(const std::vector<MeasuredTable>& tables, const FitOptions& options, Solution& s, FitResult& res) {
  const double lambda = options.smoothness >= 0.0 ? options.smoothness : kDefaultSmoothness;
  auto free = std::make_unique<LearnedSlopes>(s.slopes->knots(), lambda, DensitySteps::free);
  const std::size_t off = s.problem->slope_offset();
  const auto monotone = s.slopes->make(s.refined.x->data() + off);
  std::vector<double> x(s.refined.x->begin(), s.refined.x->begin() + static_cast<long>(off));
  const std::vector<double> steps = free->coordinates_of_function([&](double r) { return monotone->slope_pdf(r, 0.0); });
  x.insert(x.end(), steps.begin(), steps.end());
  refine_again(new_problem(tables, options, *free), x, options, s, res);
  s.slopes = std::move(free);  // after the problem that referred to the monotone model is gone
}

// The learned density. With the phase function's asymmetry fitted, the cost has a basin of isotropic (or weakly
// asymmetric) scatterers and one of strongly forward ones, and which is lower can change between few and many
// knots (forward at 6, isotropic at 20 for R1). Both are followed: the path of the fit without the asymmetry, whose
// solution at its chosen K is then refined with g free, and a path from forward pre-scan points with g free
// throughout; the smaller AICc is kept (its knot candidates are reported, the work of both counted).
Solution fit_learned_monotone(const std::vector<MeasuredTable>& tables, const FitOptions& options, FitResult& res) {
  if (!(options.single_scattering && options.phase_asymmetry))
    return fit_learned_path(tables, options, StartGroup::all, res);
  FitOptions without_asymmetry = options;
  without_asymmetry.phase_asymmetry = false;
  // Both paths count into res (their solvers keep a pointer to its evaluation count for the covariance).
  Solution isotropic = fit_learned_path(tables, without_asymmetry, StartGroup::all, res);
  release_asymmetry(tables, options, isotropic, res);
  const std::size_t split = res.knot_candidates.size();
  const int isotropic_start = res.best_start;
  Solution forward = fit_learned_path(tables, options, StartGroup::forward, res);
  const std::size_t end = res.knot_candidates.size();
  auto& rows = res.knot_candidates;
  const bool keep_forward =
      rows[best_knot_candidate(rows, split, end)].criterion < rows[best_knot_candidate(rows, 0, split)].criterion;
  if (keep_forward) {
    rows.erase(rows.begin(), rows.begin() + static_cast<long>(split));
    return forward;
  }
  rows.erase(rows.begin() + static_cast<long>(split), rows.end());
  res.best_start = isotropic_start;
  return isotropic;
}

// The learned density: monotone (docs/fit.md, "Learned densities"), then with its steps released when asked.
Solution fit_learned(const std::vector<MeasuredTable>& tables, const FitOptions& options, FitResult& res) {
  Solution s = fit_learned_monotone(tables, options, res);
  if (options.free_density_steps) release_steps(tables, options, s, res);
  return s;
}

// The reported parameters y = (n, [s], alpha_sc, alpha_v, [volume_roughness], [volume_single_scattering],
// [volume_phase_asymmetry], slope block...) of x, and dy/dx.
struct Reported {
  std::vector<std::string> names;
  std::vector<double> values, jacobian;  // [y][x]
  std::vector<long> bound_coordinate;    // the x coordinate whose bound y shares, or -1
};

Reported reported_parameters(const Problem& p, const std::vector<double>& x) {
  const std::size_t np = p.n_params(), off = p.slope_offset(), ns = p.slopes->size();
  const FitSlopeModel::Report sr = p.slopes->reported(x.data() + off);
  const double f = x[Problem::kF], ref = p.slopes->alpha_sc_ref(x.data() + off);
  Reported r;
  auto add = [&](const std::string& name, double value, long bound) {
    r.names.push_back(name);
    r.values.push_back(value);
    r.jacobian.resize(r.names.size() * np, 0.0);
    r.bound_coordinate.push_back(bound);
    return r.names.size() - 1;
  };
  auto set = [&](std::size_t row, std::size_t col, double v) { r.jacobian[row * np + col] = v; };
  auto add_slope = [&](std::size_t i) {
    const long c = sr.coordinate[i];
    const std::size_t row = add(sr.names[i], sr.values[i], c < 0 ? -1 : static_cast<long>(off) + c);
    for (std::size_t j = 0; j < ns; ++j) set(row, off + j, sr.jacobian[i * ns + j]);
  };
  set(add("n", x[Problem::kN], Problem::kN), Problem::kN, 1.0);
  const bool has_s = !sr.names.empty() && sr.names[0] == "s";  // s after n, as in every earlier report
  if (has_s) add_slope(0);
  const std::size_t a = add("alpha_sc", f * ref, Problem::kF);
  set(a, Problem::kF, ref);
  for (std::size_t j = 0; j < ns; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[off + j]));
    std::vector<double> xp(x.begin() + static_cast<long>(off), x.end()), xm = xp;
    xp[j] += h;
    xm[j] -= h;
    set(a, off + j, f * (p.slopes->alpha_sc_ref(xp.data()) - p.slopes->alpha_sc_ref(xm.data())) / (2 * h));
  }
  set(add("alpha_v", x[Problem::kAlphaV], Problem::kAlphaV), Problem::kAlphaV, 1.0);
  if (p.rough_diffuse) set(add("volume_roughness", x[Problem::kSigma], Problem::kSigma), Problem::kSigma, 1.0);
  if (p.single_scattering) {
    const std::size_t j = p.single_index();
    set(add("volume_single_scattering", x[j], static_cast<long>(j)), j, 1.0);
  }
  if (p.phase_asymmetry) {
    const std::size_t j = p.phase_index();
    set(add("volume_phase_asymmetry", x[j], static_cast<long>(j)), j, 1.0);
  }
  for (std::size_t i = has_s ? 1 : 0; i < sr.names.size(); ++i) add_slope(i);
  return r;
}

// The parameters of the optimum with their uncertainties: the residual variance, the covariance of x from Ceres
// scaled by it, and its propagation to the reported parameters.
void set_parameters(const Solution& s, FitResult& res) {
  const Problem& p = *s.problem;
  const std::vector<double>& x = *s.refined.x;
  const std::size_t np = p.n_params();
  res.n_residuals = static_cast<int>(p.fitted.size());
  res.residual_variance = s.complexity.rss / std::max(1.0, static_cast<double>(p.fitted.size()) - s.complexity.effective);
  std::vector<double> cov_x(np * np, kNaN);
  {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.null_space_rank = -1;
    co.num_threads = 1;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> blocks{{x.data(), x.data()}};
    if (cov.Compute(blocks, s.refined.problem.get())) {
      cov.GetCovarianceBlock(x.data(), x.data(), cov_x.data());
      for (double& c : cov_x) c *= res.residual_variance;
      res.covariance_ok = true;
    }
  }
  const Reported y = reported_parameters(p, x);
  const std::size_t ny = y.names.size();
  res.covariance.assign(ny * ny, kNaN);
  if (res.covariance_ok)
    for (std::size_t a = 0; a < ny; ++a)
      for (std::size_t b = 0; b < ny; ++b) {
        double sum = 0.0;
        for (std::size_t c = 0; c < np; ++c)
          for (std::size_t d = 0; d < np; ++d) sum += y.jacobian[a * np + c] * cov_x[c * np + d] * y.jacobian[b * np + d];
        res.covariance[a * ny + b] = sum;
      }
  res.covariance_names = y.names;
  auto bound_of = [&](long j) -> std::string {
    if (j < 0) return "";
    switch (fit_detail::bound_side(p, x.data(), static_cast<std::size_t>(j))) {
      case fit_detail::BoundSide::lower: return "lower";
      case fit_detail::BoundSide::upper: return "upper";
      case fit_detail::BoundSide::none: break;
    }
    return "";
  };
  // Which bound, in the reported parameter's terms: its value there, or for a learned density's sample the step
  // ln(w_{j-1} / w_j) that sits on its bound.
  auto note_of = [&](const std::string& name, long j, const std::string& b) -> std::string {
    if (b.empty()) return "";
    const std::size_t c = static_cast<std::size_t>(j);
    const double v = b == "lower" ? p.lower(c) : p.upper(c);
    if (name.rfind("w_", 0) == 0)
      return fmt::format("{} bound {:.3g} of its step ln(w_{}/{})", b, p.slopes->reported_bound(c - p.slope_offset(), v),
                         std::stoi(name.substr(2)) - 1, name);
    if (name == "s") return fmt::format("{} bound {:.4g}", b, std::exp(v));
    if (name == "alpha_sc") return fmt::format("{} bound: f = {:.4g}", b, v);
    return fmt::format("{} bound {:.4g}", b, v);
  };
  auto sigma_y = [&](std::size_t a) {
    return res.covariance_ok ? std::sqrt(std::max(0.0, res.covariance[a * ny + a])) : kNaN;
  };
  for (std::size_t a = 0; a < ny; ++a) {
    const std::string b = bound_of(y.bound_coordinate[a]);
    res.parameters.push_back({y.names[a], y.values[a], sigma_y(a), !b.empty(), b, note_of(y.names[a], y.bound_coordinate[a], b)});
    if (y.names[a] == "alpha_v") {  // f after alpha_v, as in every earlier report
      const std::string bf = bound_of(Problem::kF);
      const double sf = res.covariance_ok ? std::sqrt(std::max(0.0, cov_x[Problem::kF * np + Problem::kF])) : kNaN;
      res.parameters.push_back({"f", x[Problem::kF], sf, !bf.empty(), bf, note_of("f", Problem::kF, bf)});
    }
  }
  // The fitted surface and distribution.
  res.surface = SurfaceParams{};
  res.surface.ior = {x[Problem::kN], 0.0};
  res.surface.alpha_s = 0.0;
  res.surface.alpha_v = x[Problem::kAlphaV];
  res.surface.shadowing = p.options.shadowing;
  res.slopes = p.slopes->make(x.data() + p.slope_offset());
  res.surface.alpha_sc = x[Problem::kF] * res.slopes->energy_consistent_alpha_sc();
  res.surface.s = 2.0 * std::sqrt(res.slopes->energy_consistent_alpha_sc());
  for (const FitParameter& q : res.parameters)
    if (q.name == "s") res.surface.s = q.value;
  res.surface.volume.type = p.options.volume;
  if (p.rough_diffuse) res.surface.volume.roughness = x[Problem::kSigma];
  if (p.single_scattering) res.surface.volume.single_scattering = x[p.single_index()];
  if (p.phase_asymmetry) res.surface.volume.phase_asymmetry = x[p.phase_index()];
  res.knots = p.slopes->knots();
  res.cost = s.refined.cost;
}

// r of the model on a table's grid from a full-accuracy rho_surf table.
// The fitted model's r on a table's grid at full accuracy, for the report: rho_surf only where the cells need it
// (each row's gamma and the observer), each a rough_albedo integral to 1e-6 like RhoSurfTable's, instead of a
// whole RhoSurfTable, which for a tabulated density costs most of a fit. Isotropic slopes, alpha_s = 0 (what every
// fit has); equal to model_r with a RhoSurfTable to the table's interpolation tolerance.
std::vector<double> model_r_report(const EmbrechtsModel& model, const MeasuredTable& t, int threads) {
  const double alpha_obs = deg_to_rad(t.observation_angle_deg);
  const std::size_t nt = t.n_tan(), nb = t.n_beta();
  // rho_surf at the rows (0 .. nt-1) and at the observer (nt).
  std::vector<double> rho(nt + 1, 0.0);
  if (model.params().alpha_v > 0.0) {
#pragma omp parallel for schedule(dynamic) num_threads(std::max(1, threads))
    for (long i = 0; i <= static_cast<long>(nt); ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      const double theta = k < nt ? std::atan(t.tan_gamma[k]) : 0.5 * kPi - alpha_obs;
      rho[k] = rough_albedo(model, theta) + model.specular_albedo(std::cos(theta));
    }
  }
  const Vec3 w_o = road_observer_direction(alpha_obs);
  std::vector<double> r(nt * nb);
  for (std::size_t i = 0; i < nt; ++i)
    for (std::size_t j = 0; j < nb; ++j) {
      const Vec3 w_i = road_light_direction_tan(t.tan_gamma[i], deg_to_rad(t.beta_deg[j]));
      const double cos3 = w_i.z * w_i.z * w_i.z;
      double v = model.rough(w_i, w_o) * cos3;
      if (model.params().alpha_v > 0.0) v += model.volume(w_i, w_o, rho[i], rho[nt]) * cos3;
      r[i * nb + j] = v;
    }
  return r;
}

std::vector<double> model_r(const EmbrechtsModel& model, const RhoSurfTable& rho, const MeasuredTable& t) {
  const double alpha_obs = deg_to_rad(t.observation_angle_deg);
  std::vector<double> r(t.n_tan() * t.n_beta());
  for (std::size_t i = 0; i < t.n_tan(); ++i)
    for (std::size_t j = 0; j < t.n_beta(); ++j)
      r[i * t.n_beta() + j] = rtable_cell(model, rho, alpha_obs, t.tan_gamma[i], deg_to_rad(t.beta_deg[j])).total();
  return r;
}

RoadIntegrals safe_integrals(const MeasuredTable& t, const std::vector<double>& r) {
  try {
    return road_integrals_trapezoid(t.tan_gamma, t.beta_deg, r);
  } catch (const std::exception&) {
    return {};
  }
}

// The fitted model at full accuracy on every measured grid: the tables, the residuals and the figures.
void set_report(const std::vector<MeasuredTable>& tables, const Problem& p, FitResult& res) {
  const EmbrechtsModel model = res.model();
  double sl_all = 0.0, mx_all = 0.0;
  int count_all = 0;
  res.tables.clear();
  for (std::size_t ti = 0; ti < tables.size(); ++ti) {
    const MeasuredTable& table = tables[ti];
    FitTableReport rep;
    rep.measured = table;
    std::vector<double> r_fit = model_r_report(model, table, p.options.threads);
    rep.used.assign(table.r.size(), 0);
    for (std::size_t k = 0; k < p.geometry.cells.size(); ++k)
      if (p.geometry.cells[k].table == ti) rep.used[p.geometry.cells[k].index] = p.role[k];
    rep.relative_residual.assign(table.r.size(), kNaN);
    double sl = 0.0, sr = 0.0, mx = 0.0, sh = 0.0;
    int count = 0, held = 0;
    for (std::size_t k = 0; k < table.r.size(); ++k) {
      if (std::isnan(table.r[k])) {
        r_fit[k] = kNaN;
        continue;
      }
      if (!(table.r[k] > 0.0)) continue;
      const double rel = r_fit[k] / table.r[k] - 1.0, lg = std::log(r_fit[k] / table.r[k]);
      rep.relative_residual[k] = rel;
      if (rep.used[k] == 2) {
        sh += lg * lg;
        ++held;
        continue;
      }
      sl += lg * lg;
      sr += rel * rel;
      mx = std::max(mx, std::abs(rel));
      ++count;
    }
    rep.fitted = table;
    rep.fitted.name = table.name + " (fit: " + res.slope_model + ")";
    rep.fitted.r = r_fit;
    rep.n_residuals = count;
    rep.rms_log_error = std::sqrt(sl / std::max(count, 1));
    rep.rms_relative_error = std::sqrt(sr / std::max(count, 1));
    rep.max_relative_error = mx;
    rep.n_holdout = held;
    rep.holdout_rms_log_error = held ? std::sqrt(sh / held) : kNaN;
    rep.measured_integrals = safe_integrals(table, table.r);
    rep.fitted_integrals = safe_integrals(table, r_fit);
    sl_all += sl;
    count_all += count;
    mx_all = std::max(mx_all, mx);
    res.tables.push_back(std::move(rep));
  }
  res.rms_log_error = std::sqrt(sl_all / std::max(count_all, 1));
  res.max_relative_error = mx_all;
}

void check_options(const FitOptions& o) {
  check_fit_slope_model(o.slope_model);
  auto bad = [](const std::string& m) { throw std::invalid_argument(m); };
  if (o.knots != 0 && (o.knots < 6 || o.knots > 40)) bad(fmt::format("knots = {}: allowed 6 to 40 (0 = chosen)", o.knots));
  for (int k : o.knot_candidates)
    if (k < 6 || k > 40) bad(fmt::format("knot candidate {}: allowed 6 to 40", k));
  if (o.phase_asymmetry && !o.single_scattering) bad("the phase asymmetry is fitted only with the single-scattering share");
  if (o.knots == 0 && o.knot_candidates.empty()) bad("no knot candidate");
  if (!(o.weight_s1 >= 0.0) || !(o.weight_q0 >= 0.0)) bad("the S1 and Q0 weights must be >= 0");
  if (o.holdout < 0 || o.holdout == 1) bad(fmt::format("holdout = {}: allowed 0 (none) or >= 2", o.holdout));
  if (o.holdout > 0 && (o.holdout_offset < 0 || o.holdout_offset >= o.holdout))
    bad(fmt::format("holdout offset = {}: allowed 0 to {}", o.holdout_offset, o.holdout - 1));
  if (!(o.index_prior_sigma >= 0.0) || !std::isfinite(o.index_prior_mean))
    bad("the prior of n needs a finite mean and a standard deviation >= 0");
}

}  // namespace

std::string fit_volume_name(const FitResult& fit) {
  const std::string base = volume_lobe_name(fit.options.volume) +
                           (fit.volume_roughness_dropped ? " (rough_diffuse roughness 0: dropped)" : "");
  if (fit.single_scattering_dropped) return base + " (single_scattering share 0: dropped)";
  if (!fit.options.single_scattering) return base;
  return base + (fit.options.phase_asymmetry ? " + single_scattering (Henyey-Greenstein g)" : " + single_scattering");
}

std::string fit_residual_name(FitResidual r) { return r == FitResidual::log_r ? "log" : "q0-weighted"; }
std::string fit_loss_name(FitLoss l) {
  return l == FitLoss::huber ? "huber" : l == FitLoss::cauchy ? "cauchy" : "none";
}

std::vector<std::string> fit_slope_model_names() { return {"gaussian", "student_t", "two_gaussians", "tabulated"}; }

void check_fit_slope_model(const std::string& name) {
  const std::vector<std::string> names = fit_slope_model_names();
  if (std::find(names.begin(), names.end(), name) != names.end()) return;
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown slope model '" + name + "' (available: " + list + ")");
}

std::vector<std::string> FitResult::parameters_at_bound() const {
  std::vector<std::string> out;
  for (const FitParameter& p : parameters)
    if (p.at_bound && p.name != "f") out.push_back(fmt::format("{} ({})", p.name, p.bound_note));
  return out;
}

std::vector<double> model_r_on_grid(const EmbrechtsModel& model, const std::vector<double>& tan_gamma,
                                    const std::vector<double>& beta_deg, double observation_angle_deg) {
  MeasuredTable t;
  t.tan_gamma = tan_gamma;
  t.beta_deg = beta_deg;
  t.observation_angle_deg = observation_angle_deg;
  return model_r(model, RhoSurfTable(model), t);
}

namespace {
bool single_scattering_at_zero(const FitResult& res) {
  for (const FitParameter& q : res.parameters)
    if (q.name == "volume_single_scattering") return q.at_bound && q.bound == "lower";
  return false;
}
}  // namespace

FitResult fit_rtables(const std::vector<MeasuredTable>& tables, const FitOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  check_options(options);
  FitResult res;
  res.options = options;
  res.slope_model = options.slope_model;
  if (!options.start_points.empty() && options.slope_model != "gaussian")
    throw std::invalid_argument("given starting points (an atlas) apply to Gaussian slopes with a Lambertian volume only");
  Solution best = options.slope_model == "tabulated" ? fit_learned(tables, options, res)
                                                     : fit_parametric(tables, options, res);
  drop_zero_roughness(tables, best, res);
  set_parameters(best, res);
  if (options.single_scattering && single_scattering_at_zero(res)) {
    // The share sits on its bound 0, where the lobe is exactly the base lobe: the result is the fit of the model
    // without the share, which has one parameter fewer and none at a bound because of it.
    FitOptions reduced = options;
    reduced.single_scattering = false;
    reduced.phase_asymmetry = false;
    FitResult without = fit_rtables(tables, reduced);
    without.single_scattering_dropped = true;
    without.phase_asymmetry_dropped = options.phase_asymmetry;
    without.model_evaluations += res.model_evaluations;  // both fits' work and time
    without.wall_time_s = seconds_since(t_start);
    return without;
  }
  set_report(tables, *best.problem, res);
  res.wall_time_s = seconds_since(t_start);
  return res;
}

FitResult fit_rtable(const MeasuredTable& table, const FitOptions& options) {
  return fit_rtables(std::vector<MeasuredTable>{table}, options);
}

}  // namespace rb
