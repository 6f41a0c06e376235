// The fit's report: parameters, bounds, knots tried, and per table what users judge a table by.
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "fit/fit_rtable.h"

namespace rb {

void compare_road_luminance(FitResult& fit, const RoadLuminanceCompare& compare) {
  if (!compare) return;
  for (FitTableReport& t : fit.tables) t.road = compare(t.fitted, t.measured);
}

namespace {

std::string header(const FitResult& fit) {
  std::string angles;
  for (const FitTableReport& t : fit.tables)
    angles += (angles.empty() ? "" : ", ") + fmt::format("{}", t.measured.observation_angle_deg);
  const FitOptions& o = fit.options;
  std::string out = fmt::format(
      "fit of '{}' (alpha_obs = {} deg): slope model {}, volume {}, residual {}, loss {}{}\n",
      fit.tables.empty() ? std::string() : fit.tables.front().measured.name, angles, fit.slope_model,
      fit_volume_name(fit), fit_residual_name(o.residual), fit_loss_name(o.loss),
      o.loss == FitLoss::none ? "" : fmt::format(" (scale {})", o.loss_scale));
  if (o.weight_s1 > 0 || o.weight_q0 > 0)
    out += fmt::format("  objective weights: S1 {}, Q0 {}\n", o.weight_s1, o.weight_q0);
  return out;
}

std::string parameters(const FitResult& fit) {
  std::string out;
  for (const FitParameter& p : fit.parameters)
    out += fmt::format("  {:<16} = {:<12.6g} +- {:<10.3g}{}\n", p.name, p.value, p.sigma,
                       p.at_bound ? fmt::format("  (at the {})", p.bound_note) : "");
  const std::vector<std::string> at = fit.parameters_at_bound();
  std::string list;
  for (const std::string& a : at) list += (list.empty() ? "" : ", ") + a;
  out += fmt::format("  parameters at a bound: {}\n", at.empty() ? "none" : list);
  if (!fit.knots.empty()) {
    out += "  knots r_j (slopes):";
    for (double r : fit.knots) out += fmt::format(" {:.4g}", r);
    out += "\n";
  }
  if (!fit.knot_candidates.empty()) {
    out += fmt::format("  {:>6} {:>10} {:>12} {:>8} {:>10} {:>8}\n", "knots", "rms (log)", "held out", "p_eff",
                       "AICc", "s");
    for (const KnotCandidate& k : fit.knot_candidates)
      out += fmt::format("  {:>6} {:>9.2f}% {:>11.2f}% {:>8.2f} {:>10.2f} {:>8.3f}{}\n", k.knots, 100 * k.rms_log_error,
                         100 * k.holdout_rms_log_error, k.effective_parameters, k.criterion, k.seconds,
                         static_cast<std::size_t>(k.knots) == fit.knots.size() ? "  <- chosen" : "");
  }
  out += fmt::format("  cells {}, residual variance {:.4g}, starts {} (best #{}), model evaluations {}, {:.3f} s\n",
                     fit.n_residuals, fit.residual_variance, fit.starts.size(), fit.best_start, fit.model_evaluations,
                     fit.wall_time_s);
  return out;
}

std::string table_figures(const FitTableReport& t) {
  std::string out = fmt::format("  table '{}' at alpha_obs = {} deg:\n", t.measured.name, t.measured.observation_angle_deg);
  out += fmt::format("  rms relative error (log) {:.2f} %, rms relative error {:.2f} %, max relative error {:.1f} %\n",
                     100 * t.rms_log_error, 100 * t.rms_relative_error, 100 * t.max_relative_error);
  if (t.n_holdout > 0)
    out += fmt::format("  held-out cells {}: rms relative error (log) {:.2f} %\n", t.n_holdout,
                       100 * t.holdout_rms_log_error);
  const RoadIntegrals& m = t.measured_integrals;
  const RoadIntegrals& f = t.fitted_integrals;
  out += fmt::format("  {:<9} {:>10} {:>10} {:>9}\n", "", "measured", "fitted", "diff");
  auto line = [&](const char* name, double a, double b) {
    out += fmt::format("  {:<9} {:>10.4f} {:>10.4f} {:>8.1f}%\n", name, a, b, 100 * (b / a - 1));
  };
  line("Q0", m.Q0, f.Q0);
  line("Qd", m.Qd, f.Qd);
  line("S1", m.S1, f.S1);
  line("S2", m.S2, f.S2);
  out += fmt::format("  class     {:>10} {:>10}\n", m.class_R + "/" + m.class_C, f.class_R + "/" + f.class_C);
  if (t.road)
    out += fmt::format("  road luminance ({}): delta L_avg {:+.1f} %, delta U0 {:+.1f} %, delta Ul {:+.1f} %\n",
                       t.road->road, 100 * t.road->delta_L_avg, 100 * t.road->delta_U0, 100 * t.road->delta_Ul);
  return out;
}

std::string residual_map(const FitTableReport& t) {
  std::string out = "  relative residual fitted/measured - 1 in % (rows tan gamma, columns beta in deg; h = held out):\n";
  out += fmt::format("  {:>5}", "tan");
  for (double b : t.measured.beta_deg) out += fmt::format("{:>5g}", b);
  out += "\n";
  for (std::size_t i = 0; i < t.measured.n_tan(); ++i) {
    out += fmt::format("  {:>5g}", t.measured.tan_gamma[i]);
    for (std::size_t j = 0; j < t.measured.n_beta(); ++j) {
      const std::size_t k = i * t.measured.n_beta() + j;
      const double v = t.relative_residual[k];
      if (std::isnan(v)) out += fmt::format("{:>5}", ".");
      else if (t.used[k] == 2) out += fmt::format("{:>5}", fmt::format("h{:.0f}", 100 * v));
      else out += fmt::format("{:>5.0f}", 100 * v);
    }
    out += "\n";
  }
  return out;
}

}  // namespace

std::string format_fit_report(const FitResult& fit, bool brief) {
  std::string out = header(fit) + parameters(fit);
  for (const FitTableReport& t : fit.tables) {
    out += table_figures(t);
    if (!brief) out += residual_map(t);
  }
  return out;
}

}  // namespace rb
