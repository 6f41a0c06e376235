#include "fit/fit_problem.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

#include "model/geometry.h"
#include "model/phase_henyey_greenstein.h"
#include "model/volume_rough_diffuse.h"
#include "model/volume_single_scattering.h"

namespace rb::fit_detail {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Model values are floored here before the logarithm (only reachable with f = alpha_v = 0).
constexpr double kRFloor = 1e-12;
constexpr double kStepN = 1e-5;
// The scale of a cell's residual that a prior is expressed in: 0.1 = 10 % relative error, the misfit a good fit
// of a measured table leaves (docs/fit.md, "Prior of the index").
constexpr double kPriorResidualScale = 0.1;

// Q0 trapezoid weight of every cell of a table (by linearity of the rule for a fixed tabulation pattern).
std::vector<double> q0_weights(const MeasuredTable& table) {
  std::vector<double> probe(table.r.size());
  for (std::size_t k = 0; k < probe.size(); ++k) probe[k] = std::isnan(table.r[k]) ? kNaN : 0.0;
  std::vector<double> w(table.r.size(), 0.0);
  for (std::size_t k = 0; k < probe.size(); ++k) {
    if (std::isnan(probe[k])) continue;
    probe[k] = 1.0;
    w[k] = road_integrals_trapezoid(table.tan_gamma, table.beta_deg, probe).Q0;
    probe[k] = 0.0;
  }
  return w;
}

// Chebyshev nodes (first kind) in cos(theta) over the used rows, when there are many: the albedo at 12 nodes
// instead of one per row. Measured: over s in [0.05, 20], n in [1.2, 3] the interpolant of the 29 standard rows
// (cos theta in [0.083, 1]) is within 4.5e-4 of A (absolute; A enters r as 1 - f A, so < 5e-4 of r).
void chebyshev_nodes(FitGeometry& g) {
  constexpr std::size_t kNodes = 12;
  std::size_t used = 0;
  double cmin = 1.0, cmax = 0.0;
  for (std::size_t i = 0; i < g.row_theta.size(); ++i) {
    if (!g.row_used[i]) continue;
    ++used;
    cmin = std::min(cmin, std::cos(g.row_theta[i]));
    cmax = std::max(cmax, std::cos(g.row_theta[i]));
  }
  if (used <= kNodes + 1 || !(cmax > cmin)) return;
  for (std::size_t k = 0; k < kNodes; ++k) {
    const double ang = kPi * (static_cast<double>(k) + 0.5) / kNodes;
    g.cheb_cos.push_back(cmin + (cmax - cmin) * 0.5 * (std::cos(ang) + 1.0));
    g.cheb_weight.push_back((k % 2 ? -1.0 : 1.0) * std::sin(ang));
  }
}

// The cells of one table into the problem.
void add_table(Problem& p, const MeasuredTable& table, std::size_t ti, std::map<double, std::size_t>& rows,
               std::size_t& counter) {
  const FitOptions& o = p.options;
  const bool q0_res = o.residual == FitResidual::q0_weighted;
  const bool q0_term = o.weight_q0 > 0.0;
  const std::vector<double> w_q0 = (q0_res || q0_term) ? q0_weights(table) : std::vector<double>{};
  double share_norm = 0.0;
  if (q0_res)
    for (std::size_t k = 0; k < table.r.size(); ++k)
      if (!std::isnan(table.r[k])) share_norm += w_q0[k] * table.r[k];
  TableFigures fig;
  const Vec3 w_o = p.geometry.observer[ti];
  for (std::size_t i = 0; i < table.n_tan(); ++i) {
    for (std::size_t j = 0; j < table.n_beta(); ++j) {
      const std::size_t k = i * table.n_beta() + j;
      const double m = table.r[k];
      if (std::isnan(m)) continue;  // not tabulated
      const bool usable = m > 0.0 && std::isfinite(m);
      unsigned char role = 0;
      double weight = 1.0;
      if (usable) {
        role = (o.holdout > 0 && counter % static_cast<std::size_t>(o.holdout) == static_cast<std::size_t>(o.holdout_offset))
                   ? 2
                   : 1;
        ++counter;
        if (q0_res) {
          if (w_q0[k] > 0.0 && share_norm > 0.0) weight = std::sqrt(w_q0[k] * m / share_norm);
          else if (role == 1) role = 0;
        }
      }
      const bool s1_cell = table.beta_deg[j] == 0.0 && (table.tan_gamma[i] == 0.0 || table.tan_gamma[i] == 2.0);
      const bool in_q0 = q0_term && w_q0[k] > 0.0;
      if (role == 0 && !s1_cell && !in_q0) continue;
      auto [it, inserted] = rows.emplace(table.tan_gamma[i], p.geometry.row_theta.size());
      if (inserted) {
        p.geometry.row_theta.push_back(std::atan(table.tan_gamma[i]));
        p.geometry.row_used.push_back(0);
      }
      const Vec3 w_i = road_light_direction_tan(table.tan_gamma[i], deg_to_rad(table.beta_deg[j]));
      const std::size_t cell = p.geometry.cells.size();
      p.geometry.cells.push_back({ti, k, it->second, w_i, w_i.z * w_i.z * w_i.z});
      p.geometry.row_used[it->second] = 1;
      p.measured.push_back(m);
      p.weight.push_back(weight);
      p.role.push_back(role);
      p.lobe_ratio.push_back(rough_diffuse_ratio(w_i, w_o));
      p.single_lobe.push_back(single_scattering_isotropic(w_i, w_o));
      p.single_cos.push_back(single_scattering_cos_angle(w_i, w_o));
      if (role == 1) p.fitted.push_back(cell);
      if (s1_cell) (table.tan_gamma[i] == 0.0 ? fig.s1_den : fig.s1_num) = static_cast<long>(cell);
      if (in_q0) fig.q0.emplace_back(cell, w_q0[k]);
    }
  }
  const RoadIntegrals measured = [&] {
    try {
      return road_integrals_trapezoid(table.tan_gamma, table.beta_deg, table.r);
    } catch (const std::exception&) {
      return RoadIntegrals{};
    }
  }();
  fig.s1_measured = measured.S1;
  fig.q0_measured = measured.Q0;
  if (o.weight_s1 > 0.0 && (fig.s1_num < 0 || fig.s1_den < 0 || !(fig.s1_measured > 0.0)))
    throw std::invalid_argument(fmt::format("fit: table '{}' has no measured r(0, 0) and r(0, 2) > 0, so S1 cannot be "
                                            "weighted (drop the S1 weight)", table.name));
  if (o.weight_q0 > 0.0 && !(fig.q0_measured > 0.0))
    throw std::invalid_argument(fmt::format("fit: table '{}' has no positive Q0, so Q0 cannot be weighted", table.name));
  p.figures.push_back(std::move(fig));
}

}  // namespace

std::size_t Problem::n_extra() const {
  std::size_t n = 0;
  for (const TableFigures& f : figures) {
    if (options.weight_s1 > 0.0 && f.s1_num >= 0 && f.s1_den >= 0) ++n;
    if (options.weight_q0 > 0.0) ++n;
  }
  return n;
}

double Problem::lower(std::size_t j) const {
  if (j == kN) return kNMin;
  if (phase_asymmetry && j == phase_index()) return -kPhaseAsymmetryMax;
  if (j < slope_offset()) return 0.0;
  return slopes->lower(j - slope_offset());
}

double Problem::upper(std::size_t j) const {
  if (j == kN) return kNMax;
  if (phase_asymmetry && j == phase_index()) return kPhaseAsymmetryMax;
  if (j < slope_offset()) return 1.0;
  return slopes->upper(j - slope_offset());
}

std::vector<std::size_t> Problem::nonlinear() const {
  std::vector<std::size_t> out{kN};
  for (std::size_t j = 0; j < slopes->size(); ++j) out.push_back(slope_offset() + j);
  return out;
}

Problem make_problem(const std::vector<MeasuredTable>& tables, const FitOptions& options, const FitSlopeModel& slopes) {
  if (tables.empty()) throw std::invalid_argument("fit: no table given");
  Problem p;
  p.options = options;
  p.slopes = &slopes;
  p.rough_diffuse = options.volume == VolumeLobeType::rough_diffuse;
  p.single_scattering = options.single_scattering;
  p.phase_asymmetry = options.single_scattering && options.phase_asymmetry;
  p.geometry.shadowing = options.shadowing;
  p.geometry.albedo_tolerance = options.albedo_tolerance;
  std::map<double, std::size_t> rows;
  std::size_t counter = 0;
  for (std::size_t ti = 0; ti < tables.size(); ++ti) {
    const MeasuredTable& t = tables[ti];
    if (t.r.size() != t.n_tan() * t.n_beta() || t.r.empty())
      throw std::invalid_argument(fmt::format("fit: the r of table '{}' does not match its grid", t.name));
    if (!(t.observation_angle_deg > 0.0 && t.observation_angle_deg < 90.0))
      throw std::invalid_argument(fmt::format("fit: table '{}': observation angle {} deg is out of range (0, 90)",
                                              t.name, t.observation_angle_deg));
    const double alpha = deg_to_rad(t.observation_angle_deg);
    p.geometry.observer.push_back(road_observer_direction(alpha));
    p.geometry.observer_theta.push_back(0.5 * kPi - alpha);
    add_table(p, t, ti, rows, counter);
  }
  chebyshev_nodes(p.geometry);
  const std::size_t np = p.n_params();
  if (p.fitted.size() < np + 1)
    throw std::invalid_argument(fmt::format("fit_rtable: the table has {} usable cells, at least {} are needed",
                                            p.fitted.size(), np + 1));
  return p;
}

FitTerms terms_of(const Problem& p, const double* x) { return p.evaluator->terms(x[Problem::kN], x + p.slope_offset()); }

namespace {

// r of cell k and its derivatives in f, alpha_v, the lobe's roughness, its single-scattering share and the
// phase function's asymmetry.
struct CellValue {
  double r, dr_df, dr_dav, dr_dsigma, dr_dt, dr_dg;
};

CellValue cell_value(const Problem& p, const FitTerms& t, std::size_t k, const double* x) {
  const FitCell& c = p.geometry.cells[k];
  const double f = x[Problem::kF], av = x[Problem::kAlphaV];
  const double a_i = t.albedo_row[c.row], a_o = t.albedo_obs[c.table];
  const double u = 1.0 - f * a_i, v = 1.0 - f * a_o;
  double lobe = 1.0, dlobe = 0.0;
  if (p.rough_diffuse) {
    // model/volume_rough_diffuse.h: L = (1 + sigma a) / (1 + c sigma), dL/dsigma = (a - c) / (1 + c sigma)^2.
    const double sigma = x[Problem::kSigma], a = p.lobe_ratio[k], den = 1.0 + kRoughDiffuseGrazingShare * sigma;
    lobe = sigma == 0.0 ? 1.0 : (1.0 + sigma * a) / den;
    dlobe = (a - kRoughDiffuseGrazingShare) / (den * den);
  }
  double dlobe_dt = 0.0, dlobe_dg = 0.0;
  if (p.single_scattering) {
    // model/volume_lobe.h: L = (1 - t) L_base + t L_single, L_single = P(cos T; g) L_isotropic.
    const double share = x[p.single_index()];
    double single = p.single_lobe[k];
    if (p.phase_asymmetry) {
      const double g = x[p.phase_index()];
      dlobe_dg = share * single * phase_henyey_greenstein_dg(p.single_cos[k], g);
      single *= phase_henyey_greenstein(p.single_cos[k], g);
    }
    dlobe_dt = single - lobe;
    lobe = (1.0 - share) * lobe + share * single;
    dlobe *= 1.0 - share;
  }
  const double base = c.cos3 * kInvPi;
  const double vol = base * lobe;
  return {f * t.rough[k] + av * u * v * vol, t.rough[k] - av * vol * (a_i * v + a_o * u), u * v * vol,
          av * u * v * base * dlobe, av * u * v * base * dlobe_dt, av * u * v * base * dlobe_dg};
}

// Residual e and de/dr of fitted cell k at r.
void cell_residual(const Problem& p, std::size_t k, double r, double* e, double* de_dr) {
  const double m = p.measured[k];
  if (p.options.residual == FitResidual::log_r) {
    const double rr = std::max(r, kRFloor);
    *e = std::log(rr / m);
    *de_dr = 1.0 / rr;
  } else {
    *e = p.weight[k] * (r - m) / m;
    *de_dr = p.weight[k] / m;
  }
}

// Residuals (and, with dr = the cells' derivatives [cell][coordinate], the Jacobian rows) from the cell values.
void assemble(const Problem& p, const double* x, const std::vector<double>& r, const std::vector<double>* dr,
              double* residuals, double* jacobian) {
  const std::size_t np = p.n_params();
  std::size_t row = 0;
  for (std::size_t k : p.fitted) {
    double de;
    cell_residual(p, k, r[k], &residuals[row], &de);
    if (jacobian)
      for (std::size_t j = 0; j < np; ++j) jacobian[row * np + j] = de * (*dr)[k * np + j];
    ++row;
  }
  for (const TableFigures& f : p.figures) {
    if (p.options.weight_s1 > 0.0 && f.s1_num >= 0 && f.s1_den >= 0) {
      const double w = p.options.weight_s1;
      const double rn = std::max(r[f.s1_num], kRFloor), rd = std::max(r[f.s1_den], kRFloor);
      residuals[row] = w * (std::log(rn / rd) - std::log(f.s1_measured));
      if (jacobian)
        for (std::size_t j = 0; j < np; ++j)
          jacobian[row * np + j] = w * ((*dr)[f.s1_num * np + j] / rn - (*dr)[f.s1_den * np + j] / rd);
      ++row;
    }
    if (p.options.weight_q0 > 0.0) {
      double q0 = 0.0;
      for (const auto& [k, wk] : f.q0) q0 += wk * r[k];
      q0 = std::max(q0, kRFloor);
      residuals[row] = p.options.weight_q0 * std::log(q0 / f.q0_measured);
      if (jacobian)
        for (std::size_t j = 0; j < np; ++j) {
          double s = 0.0;
          for (const auto& [k, wk] : f.q0) s += wk * (*dr)[k * np + j];
          jacobian[row * np + j] = p.options.weight_q0 * s / q0;
        }
      ++row;
    }
  }
  const std::size_t npen = p.slopes->penalty_count();
  if (npen > 0) {
    const std::size_t off = p.slope_offset(), ns = p.slopes->size();
    std::vector<double> jac(jacobian ? npen * ns : 0);
    p.slopes->penalty(x + off, &residuals[row], jacobian ? jac.data() : nullptr);
    if (jacobian)
      for (std::size_t q = 0; q < npen; ++q) {
        for (std::size_t j = 0; j < np; ++j) jacobian[(row + q) * np + j] = 0.0;
        for (std::size_t j = 0; j < ns; ++j) jacobian[(row + q) * np + off + j] = jac[q * ns + j];
      }
    row += npen;
  }
  if (p.n_prior() > 0) {
    // A Gaussian prior of n in the units of the data's residuals, whose scale is taken as kPriorResidualScale.
    const double w = kPriorResidualScale / p.options.index_prior_sigma;
    residuals[row] = w * (x[Problem::kN] - p.options.index_prior_mean);
    if (jacobian) {
      for (std::size_t j = 0; j < np; ++j) jacobian[row * np + j] = 0.0;
      jacobian[row * np + Problem::kN] = w;
    }
  }
}

// The nonlinear coordinates' forward-difference steps at x: backward at the upper bound, so that the terms are
// only evaluated inside the box.
std::vector<double> steps_at(const Problem& p, const double* x) {
  std::vector<double> steps;
  for (std::size_t idx : p.nonlinear()) {
    double h = idx == Problem::kN ? kStepN : p.slopes->step(idx - p.slope_offset());
    if (x[idx] + h > p.upper(idx)) h = -h;
    steps.push_back(h);
  }
  return steps;
}

// The cells' values and their derivatives [cell][coordinate] at x with terms t0 (finite differences in parallel
// for the nonlinear coordinates).
void cell_derivatives(const Problem& p, const double* x, const FitTerms& t0, std::vector<double>& r,
                      std::vector<double>& dr, int* evaluations) {
  const std::size_t nc = p.geometry.cells.size(), np = p.n_params();
  r.resize(nc);
  dr.assign(nc * np, 0.0);
  for (std::size_t k = 0; k < nc; ++k) {
    const CellValue cv = cell_value(p, t0, k, x);
    r[k] = cv.r;
    dr[k * np + Problem::kF] = cv.dr_df;
    dr[k * np + Problem::kAlphaV] = cv.dr_dav;
    if (p.rough_diffuse) dr[k * np + Problem::kSigma] = cv.dr_dsigma;
    if (p.single_scattering) dr[k * np + p.single_index()] = cv.dr_dt;
    if (p.phase_asymmetry) dr[k * np + p.phase_index()] = cv.dr_dg;
  }
  const std::vector<std::size_t> nl = p.nonlinear();
  const std::vector<double> steps = steps_at(p, x);
  std::vector<std::vector<double>> moved(nl.size());
#pragma omp parallel for schedule(dynamic) num_threads(std::max(1, p.options.threads))
  for (int d = 0; d < static_cast<int>(nl.size()); ++d) {
    std::vector<double> xp(x, x + np);
    xp[nl[d]] += steps[d];
    const FitTerms t = terms_of(p, xp.data());
    std::vector<double> rp(nc);
    for (std::size_t k = 0; k < nc; ++k) rp[k] = cell_value(p, t, k, xp.data()).r;
    moved[d] = std::move(rp);
  }
  if (evaluations) *evaluations += static_cast<int>(nl.size());
  for (std::size_t d = 0; d < nl.size(); ++d)
    for (std::size_t k = 0; k < nc; ++k) dr[k * np + nl[d]] = (moved[d][k] - r[k]) / steps[d];
}

// Every residual of the fit as one block over x.
class FitCost final : public ceres::CostFunction {
 public:
  FitCost(const Problem& p, int* evaluations) : p_(p), evaluations_(evaluations) {
    set_num_residuals(static_cast<int>(p.n_residuals()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(p.n_params()));
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* x = parameters[0];
    const FitTerms& t0 = terms_at(x);
    if (jacobians && jacobians[0]) {
      std::vector<double> r, dr;
      cell_derivatives(p_, x, t0, r, dr, evaluations_);
      assemble(p_, x, r, &dr, residuals, jacobians[0]);
    } else {
      const std::vector<double> r = cell_values(p_, t0, x);
      assemble(p_, x, r, nullptr, residuals, nullptr);
    }
    for (std::size_t k = 0; k < p_.n_residuals(); ++k)
      if (!std::isfinite(residuals[k])) return false;
    return true;
  }

 private:
  // One-entry cache: Ceres evaluates the Jacobian at a point whose residuals it evaluated just before.
  const FitTerms& terms_at(const double* x) const {
    std::vector<double> key;
    for (std::size_t idx : p_.nonlinear()) key.push_back(x[idx]);
    if (!(valid_ && key == key_)) {
      cache_ = terms_of(p_, x);
      key_ = key;
      valid_ = true;
      ++*evaluations_;
    }
    return cache_;
  }
  const Problem& p_;
  int* evaluations_;
  mutable FitTerms cache_;
  mutable std::vector<double> key_;
  mutable bool valid_ = false;
};

}  // namespace

std::vector<double> cell_values(const Problem& p, const FitTerms& t, const double* x) {
  std::vector<double> r(p.geometry.cells.size());
  for (std::size_t k = 0; k < r.size(); ++k) r[k] = cell_value(p, t, k, x).r;
  return r;
}

std::vector<double> residuals_of(const Problem& p, const FitTerms& t, const double* x) {
  std::vector<double> res(p.n_residuals());
  assemble(p, x, cell_values(p, t, x), nullptr, res.data(), nullptr);
  return res;
}

double plain_cost(const Problem& p, const FitTerms& t, const double* x) {
  double sum = 0.0;
  for (double e : residuals_of(p, t, x)) sum += e * e;
  return 0.5 * sum;
}

std::unique_ptr<ceres::Problem> solve(const Problem& p, std::vector<double>& x, int max_iterations,
                                      ceres::Solver::Summary* summary, int* evaluations, const std::vector<int>& held) {
  const std::size_t np = p.n_params();
  auto problem = std::make_unique<ceres::Problem>();
  ceres::LossFunction* loss = nullptr;
  if (p.options.loss == FitLoss::huber) loss = new ceres::HuberLoss(p.options.loss_scale);
  if (p.options.loss == FitLoss::cauchy) loss = new ceres::CauchyLoss(p.options.loss_scale);
  problem->AddResidualBlock(new FitCost(p, evaluations), loss, x.data());
  for (std::size_t j = 0; j < np; ++j) {
    problem->SetParameterLowerBound(x.data(), static_cast<int>(j), p.lower(j));
    problem->SetParameterUpperBound(x.data(), static_cast<int>(j), p.upper(j));
  }
  if (!held.empty()) problem->SetManifold(x.data(), new ceres::SubsetManifold(static_cast<int>(np), held));
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.num_threads = 1;  // determinism (the model evaluations have their own, order-independent threads)
  so.max_num_iterations = max_iterations;
  so.function_tolerance = p.function_tolerance;
  so.parameter_tolerance = 1e-10;
  so.gradient_tolerance = 1e-12;
  // No projected line search when a step leaves the box: each of its points costs a Jacobian; the step is
  // projected onto the bounds instead.
  so.max_num_line_search_step_size_iterations = 0;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solve(so, problem.get(), summary);
  if (std::getenv("ROADBRDF_FIT_DEBUG")) fmt::print(stderr, "{}\n", summary->BriefReport());
  return problem;
}

void jacobian_at(const Problem& p, const std::vector<double>& x, std::vector<double>& residuals,
                 std::vector<double>& jacobian, int* evaluations) {
  const FitTerms t0 = terms_of(p, x.data());
  if (evaluations) ++*evaluations;
  std::vector<double> r, dr;
  cell_derivatives(p, x.data(), t0, r, dr, evaluations);
  residuals.assign(p.n_residuals(), 0.0);
  jacobian.assign(p.n_residuals() * p.n_params(), 0.0);
  assemble(p, x.data(), r, &dr, residuals.data(), jacobian.data());
}

BoundSide bound_side(const Problem& p, const double* x, std::size_t j) {
  const double tol = 1e-6 * (p.upper(j) - p.lower(j));
  if (x[j] - p.lower(j) < tol) return BoundSide::lower;
  if (p.upper(j) - x[j] < tol) return BoundSide::upper;
  return BoundSide::none;
}

std::vector<int> coordinates_at_bound(const Problem& p, const std::vector<double>& x) {
  std::vector<int> held;
  for (std::size_t j = 0; j < p.n_params(); ++j)
    if (bound_side(p, x.data(), j) != BoundSide::none) held.push_back(static_cast<int>(j));
  return held;
}

}  // namespace rb::fit_detail
