#include "fit/fit_file.h"

#include <algorithm>
#include <stdexcept>

#include "grids/rtable.h"
#include "integrate/rho_surf.h"
#include "io_out/dataset_writing.h"
#include "io_out/result_file.h"
#include "plan/effect_plan.h"

namespace rb {

namespace {

// The tables of a fit stacked on their common grid; std::invalid_argument if their grids differ.
void check_common_grid(const FitResult& fit) {
  if (fit.tables.empty()) throw std::invalid_argument("write_fit_file: the fit has no table");
  const MeasuredTable& a = fit.tables.front().measured;
  for (const FitTableReport& t : fit.tables)
    if (t.measured.tan_gamma != a.tan_gamma || t.measured.beta_deg != a.beta_deg)
      throw std::invalid_argument("write_fit_file: the fitted tables have different grids (one file holds one grid; "
                                  "write one fit per grid)");
}

// The per-table datasets [n_alpha, n_tan, n_beta].
void write_tables(const h5::Group& g, const FitResult& fit) {
  const MeasuredTable& m = fit.tables.front().measured;
  const hsize_t na = fit.tables.size(), nt = m.n_tan(), nb = m.n_beta();
  std::vector<double> angles;
  for (const FitTableReport& t : fit.tables) angles.push_back(t.measured.observation_angle_deg);
  const h5::Dataset d_a = write_scale_1d(g, "observation_angle_deg", angles, "deg");
  const h5::Dataset d_t = write_scale_1d(g, "tan_gamma", m.tan_gamma, "1");
  const h5::Dataset d_b = write_scale_1d(g, "beta_deg", m.beta_deg, "deg");
  auto scales = [&](const h5::Dataset& d) {
    h5::attach_scale(d, 0, d_a);
    h5::attach_scale(d, 1, d_t);
    h5::attach_scale(d, 2, d_b);
  };
  auto stacked = [&](const char* name, auto field, const char* units) {
    std::vector<double> v;
    for (const FitTableReport& t : fit.tables) {
      const std::vector<double>& x = field(t);
      v.insert(v.end(), x.begin(), x.end());
    }
    h5::Dataset d = h5::write_dataset(g, name, {na, nt, nb}, v.data());
    d.set_units(units);
    scales(d);
  };
  stacked("measured", [](const FitTableReport& t) -> const std::vector<double>& { return t.measured.r; }, "sr^-1");
  stacked("fitted", [](const FitTableReport& t) -> const std::vector<double>& { return t.fitted.r; }, "sr^-1");
  stacked("relative_residual", [](const FitTableReport& t) -> const std::vector<double>& { return t.relative_residual; },
          "1");
  std::vector<std::uint8_t> used;
  for (const FitTableReport& t : fit.tables) used.insert(used.end(), t.used.begin(), t.used.end());
  scales(h5::write_dataset(g, "used", {na, nt, nb}, used.data()));
  // Per-table figures over the angle axis.
  auto per_table = [&](const h5::Group& into, const char* name, auto value, const char* units) {
    std::vector<double> v;
    for (const FitTableReport& t : fit.tables) v.push_back(value(t));
    h5::Dataset d = h5::write_dataset(into, name, {na}, v.data());
    d.set_units(units);
    h5::attach_scale(d, 0, d_a);
  };
  const h5::Group gt = g.create_group("table_errors");
  per_table(gt, "rms_log_error", [](const FitTableReport& t) { return t.rms_log_error; }, "1");
  per_table(gt, "rms_relative_error", [](const FitTableReport& t) { return t.rms_relative_error; }, "1");
  per_table(gt, "max_relative_error", [](const FitTableReport& t) { return t.max_relative_error; }, "1");
  per_table(gt, "holdout_rms_log_error", [](const FitTableReport& t) { return t.holdout_rms_log_error; }, "1");
  const h5::Group gi = g.create_group("integrals");
  for (auto [suffix, measured] : {std::pair{"_measured", true}, std::pair{"_fitted", false}}) {
    auto I = [measured](const FitTableReport& t) -> const RoadIntegrals& {
      return measured ? t.measured_integrals : t.fitted_integrals;
    };
    per_table(gi, (std::string("Q0") + suffix).c_str(), [&](const FitTableReport& t) { return I(t).Q0; }, "sr^-1");
    per_table(gi, (std::string("Qd") + suffix).c_str(), [&](const FitTableReport& t) { return I(t).Qd; }, "sr^-1");
    per_table(gi, (std::string("S1") + suffix).c_str(), [&](const FitTableReport& t) { return I(t).S1; }, "1");
    per_table(gi, (std::string("S2") + suffix).c_str(), [&](const FitTableReport& t) { return I(t).S2; }, "1");
    nlohmann::json cr = nlohmann::json::array(), cc = nlohmann::json::array();
    for (const FitTableReport& t : fit.tables) {
      cr.push_back(I(t).class_R);
      cc.push_back(I(t).class_C);
    }
    gi.set_attribute(std::string("class_R") + suffix, cr.dump());
    gi.set_attribute(std::string("class_C") + suffix, cc.dump());
  }
  if (std::all_of(fit.tables.begin(), fit.tables.end(), [](const FitTableReport& t) { return t.road.has_value(); })) {
    const h5::Group gr = g.create_group("road_luminance");
    gr.set_attribute("road", fit.tables.front().road->road);
    gr.set_attribute("method", std::string("standard: each table's r at every point, fitted / measured - 1"));
    per_table(gr, "delta_L_avg", [](const FitTableReport& t) { return t.road->delta_L_avg; }, "1");
    per_table(gr, "delta_U0", [](const FitTableReport& t) { return t.road->delta_U0; }, "1");
    per_table(gr, "delta_Ul", [](const FitTableReport& t) { return t.road->delta_Ul; }, "1");
  }
}

// The learned density's samples with their uncertainties, and the knot counts tried.
void write_density(const h5::Group& g, const FitResult& fit) {
  if (fit.knots.empty()) return;
  const h5::Group gd = g.create_group("density");
  const hsize_t k = fit.knots.size();
  std::vector<double> w(k, 0.0), sw(k, 0.0);
  for (const FitParameter& p : fit.parameters)
    if (p.name.rfind("w_", 0) == 0) {
      const std::size_t j = std::stoul(p.name.substr(2));
      w[j] = p.value;
      sw[j] = p.sigma;
    }
  const h5::Dataset d_r = write_scale_1d(gd, "slope", fit.knots, "1");
  for (auto [name, v] : {std::pair{"density", &w}, std::pair{"density_sigma", &sw}}) {
    h5::Dataset d = h5::write_dataset(gd, name, {k}, v->data());
    d.set_units("1");
    h5::attach_scale(d, 0, d_r);
  }
  if (fit.knot_candidates.empty()) return;
  const h5::Group gk = g.create_group("knot_candidates");
  const hsize_t nk = fit.knot_candidates.size();
  std::vector<std::int64_t> ks;
  std::vector<double> rms, held, peff, crit, secs;
  for (const KnotCandidate& c : fit.knot_candidates) {
    ks.push_back(c.knots);
    rms.push_back(c.rms_log_error);
    held.push_back(c.holdout_rms_log_error);
    peff.push_back(c.effective_parameters);
    crit.push_back(c.criterion);
    secs.push_back(c.seconds);
  }
  h5::write_dataset(gk, "knots", {nk}, ks.data());
  h5::write_dataset(gk, "rms_log_error", {nk}, rms.data());
  h5::write_dataset(gk, "holdout_rms_log_error", {nk}, held.data());
  h5::write_dataset(gk, "effective_parameters", {nk}, peff.data());
  h5::write_dataset(gk, "criterion", {nk}, crit.data());
  h5::write_dataset(gk, "seconds", {nk}, secs.data());
}

// The /fit group: the fit's figures, the measured and fitted tables, the residuals, the covariance and the starts.
void write_fit_group(const h5::Group& root, const FitResult& fit) {
  const h5::Group g = root.create_group("fit");
  const FitOptions& o = fit.options;
  g.set_attribute("table_name", fit.tables.front().measured.name);
  g.set_attribute("slope_model", fit.slope_model);
  g.set_attribute("volume", volume_lobe_name(o.volume));
  g.set_attribute("volume_single_scattering", static_cast<std::int64_t>(o.single_scattering ? 1 : 0));
  g.set_attribute("volume_single_scattering_dropped",
                  static_cast<std::int64_t>(fit.single_scattering_dropped ? 1 : 0));
  g.set_attribute("density_steps", std::string(o.free_density_steps ? "free" : "monotone"));
  g.set_attribute("volume_roughness_dropped", static_cast<std::int64_t>(fit.volume_roughness_dropped ? 1 : 0));
  g.set_attribute("volume_phase_asymmetry", static_cast<std::int64_t>(o.phase_asymmetry ? 1 : 0));
  g.set_attribute("volume_phase_asymmetry_dropped", static_cast<std::int64_t>(fit.phase_asymmetry_dropped ? 1 : 0));
  g.set_attribute("residual", fit_residual_name(o.residual));
  g.set_attribute("loss", fit_loss_name(o.loss));
  g.set_attribute("loss_scale", o.loss_scale);
  g.set_attribute("weight_s1", o.weight_s1);
  g.set_attribute("weight_q0", o.weight_q0);
  g.set_attribute("holdout", static_cast<std::int64_t>(o.holdout));
  g.set_attribute("n_residuals", static_cast<std::int64_t>(fit.n_residuals));
  g.set_attribute("cost", fit.cost);
  g.set_attribute("residual_variance", fit.residual_variance);
  g.set_attribute("rms_log_error", fit.rms_log_error);
  g.set_attribute("max_relative_error", fit.max_relative_error);
  g.set_attribute("covariance_ok", static_cast<std::int64_t>(fit.covariance_ok ? 1 : 0));
  g.set_attribute("best_start", static_cast<std::int64_t>(fit.best_start));
  g.set_attribute("model_evaluations", static_cast<std::int64_t>(fit.model_evaluations));
  g.set_attribute("wall_time_s", fit.wall_time_s);
  g.set_attribute("parameter_names", nlohmann::json(fit.covariance_names).dump());
  g.set_attribute("parameters_at_bound", nlohmann::json(fit.parameters_at_bound()).dump());
  write_tables(g, fit);
  const hsize_t p = fit.covariance_names.size();
  h5::write_dataset(g, "covariance", {p, p}, fit.covariance.data());

  const h5::Group gp = g.create_group("parameters");
  for (const FitParameter& q : fit.parameters) {
    gp.set_attribute(q.name, q.value);
    gp.set_attribute(q.name + "_sigma", q.sigma);
    gp.set_attribute(q.name + "_at_bound", static_cast<std::int64_t>(q.at_bound ? 1 : 0));
  }
  write_density(g, fit);
  const h5::Group gs = g.create_group("starts");
  const hsize_t ns = fit.starts.size(), nx = ns ? fit.starts.front().x0.size() : 0;
  std::vector<double> x0, c0, c1, it;
  for (const FitStart& s : fit.starts) {
    std::vector<double> x = s.x0;
    x.resize(nx, std::nan(""));  // the starts of different knot counts have different lengths
    x0.insert(x0.end(), x.begin(), x.end());
    c0.push_back(s.initial_cost);
    c1.push_back(s.final_cost);
    it.push_back(s.iterations);
  }
  h5::write_dataset(gs, "x0", {ns, nx}, x0.data());
  h5::write_dataset(gs, "initial_cost", {ns}, c0.data());
  h5::write_dataset(gs, "final_cost", {ns}, c1.data());
  h5::write_dataset(gs, "iterations", {ns}, it.data());
}

// The plan of the fitted surface's r-tables (the fit runs no second order: no pilot).
EffectPlan fit_plan(const Scene& scene) {
  PlanOptions options;
  options.pilot_always = false;
  options.threads = 1;
  return plan_effects(scene, options);
}

std::vector<std::string> fit_effects(const Scene& scene) {
  std::vector<std::string> effects{"rough"};
  if (scene.surface.alpha_v > 0) effects.push_back("volume");
  return effects;
}

}  // namespace

Scene fit_scene(const FitResult& fit, const std::vector<double>& observation_angles_deg) {
  Scene scene = default_scene();
  const std::string name = fit.tables.empty() ? std::string("table") : fit.tables.front().measured.name;
  scene.name = name + "-" + fit.slope_model;
  if (fit.surface.volume.type != VolumeLobeType::lambertian)
    scene.name.append("-").append(volume_lobe_name(fit.surface.volume.type));
  if (fit.options.single_scattering) scene.name.append("-single_scattering");
  if (fit.options.phase_asymmetry) scene.name.append("-hg");
  scene.name.append("-fit");
  scene.surface = fit.surface;
  if (fit.slope_model != "gaussian") scene.slopes = fit.slopes;
  scene.rtable = RTableRequest{observation_angles_deg};
  return scene;
}

nlohmann::json fit_scene_json(const FitResult& fit, const std::vector<double>& observation_angles_deg) {
  return scene_to_json(fit_scene(fit, observation_angles_deg));
}

void write_fit_file(const std::string& path, const FitResult& fit, const std::string& source) {
  check_common_grid(fit);
  std::vector<double> angles;
  for (const FitTableReport& t : fit.tables) angles.push_back(t.measured.observation_angle_deg);
  const Scene scene = fit_scene(fit, angles);
  const EmbrechtsModel model = fit.model();
  const EffectPlan plan = fit_plan(scene);
  RunRecord record{scene, model, plan, fit_effects(scene), fit.options.threads, fit.wall_time_s, {}};
  record.source = source;
  ResultContent content;
  content.groups = [&](const h5::Group& root) { write_fit_group(root, fit); };
  write_result_file(path, record, content);
}

void write_fit_rtables(const std::string& path, const FitResult& fit, const std::vector<double>& observation_angles_deg) {
  const Scene scene = fit_scene(fit, observation_angles_deg);
  const EmbrechtsModel model = fit.model();
  const RhoSurfTable rho(model);
  std::vector<RTable> tables;
  for (double a : observation_angles_deg) tables.push_back(compute_rtable(model, rho, a));
  const EffectPlan plan = fit_plan(scene);
  ResultContent content;
  content.rtables = &tables;
  write_result_file(path, RunRecord{scene, model, plan, fit_effects(scene), 1, fit.wall_time_s, {}}, content);
}

}  // namespace rb
