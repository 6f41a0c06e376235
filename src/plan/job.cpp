#include "plan/job.h"

#include <algorithm>
#include <chrono>

#include "grids/grid_second_order.h"
#include "grids/interrupt.h"
#include "parallel/stopwatch.h"
#include "plan/spectral_job.h"
#include "parallel/threads.h"

namespace rb {

namespace {
// Second order (grids/second_order.h): the rho_surf correction once per job, then the table under error control.
RTable rtable_with_second_order(const Scene& scene, JobResult& out, double angle_deg, const SecondOrderCheckpoint& ck) {
  if (std::find(out.effects.begin(), out.effects.end(), "second_order") == out.effects.end()) {
    const auto t0 = std::chrono::steady_clock::now();
    const SecondOrderSettings& so = scene.second_order;
    // The albedo of order 2 corrects rho_surf in the volume term and bounds the term's energy (SecondOrderEnergy).
    out.rho_surf_second_order =
        SecondOrderAlbedoCurve(*out.model, so.seed, so.rho_nodes, so.rho_paths, out.threads, ck.ranks);
    out.rho_surf_second_order_seconds = seconds_since(t0);
    out.effects.push_back("second_order");
  }
  return compute_rtable_second_order(*out.model, out.rho_surf, angle_deg, scene.second_order,
                                     out.rho_surf_second_order, out.threads, ck);
}
void add_second_order_to_grid(const Scene& scene, JobResult& out, const SecondOrderCheckpoint& ck) {
  if (out.rho_surf_second_order.values().empty()) {
    const SecondOrderSettings& so = scene.second_order;
    out.rho_surf_second_order =
        SecondOrderAlbedoCurve(*out.model, so.seed, so.rho_nodes, so.rho_paths, out.threads, ck.ranks);
  }
  if (std::find(out.effects.begin(), out.effects.end(), "second_order") == out.effects.end())
    out.effects.push_back("second_order");
  add_brdf_second_order(*out.brdf, *out.model, out.rho_surf, scene.second_order, out.rho_surf_second_order,
                        out.threads, ck);
}
}  // namespace

bool job_builds_rho_surf_table(const Scene& scene, const EmbrechtsModel& model) {
  // Second order needs rho_surf for its energy guard (grids/second_order.h) even without a volume term.
  return (model.slopes().is_isotropic() || scene.surface.alpha_v > 0 || scene.second_order.enabled) &&
         !scene_has_spectral_index(scene);
}

bool grid_wants_second_order(const Scene& scene) { return scene.second_order.enabled && scene.second_order.brdf; }

void mark_second_order_outputs(std::vector<std::string>& effects, bool grid_has_second_order) {
  if (grid_has_second_order) return;
  for (std::string& e : effects)
    if (e == "second_order") e = "second_order_rtable_only";
}

bool job_has_checkpoint_units(const Scene& scene) { return scene.second_order.enabled; }

JobResult prepare_job(const Scene& scene, const RankGroup* ranks) {
  JobResult out;
  out.threads = resolve_threads(scene.threads);
  out.model = make_model(scene);
  const auto t0 = std::chrono::steady_clock::now();
  // rho_surf only enters the volume term. The 2D table of anisotropic slopes costs tens of seconds: skip it when
  // there is no volume term (the dense grid, which reads rho_surf regardless, is refused for them).
  // A spectral n or k builds its own tables per wavelength (plan/spectral_job.h): the averaged index has no use.
  if (job_builds_rho_surf_table(scene, *out.model))
    out.rho_surf = RhoSurfTable(*out.model, scene.tolerance, out.threads, ranks);
  out.rho_surf_seconds = seconds_since(t0);
  return out;
}

JobResult run_job(const Scene& scene, const ProgressFn& progress, const JobCheckpoint& checkpoint) {
  // Between stages; with several ranks, agreed, so that every rank stops at the same stage.
  auto check_stop = [&](const char* stage) {
    const bool stop = stop_requested(checkpoint.stop);
    if (checkpoint.ranks ? checkpoint.ranks->any(stop) : stop) throw Interrupted(std::string("interrupted ") + stage);
  };
  // Fail before any work: the photometric grid of a spectral index is not separable like the volume factors.
  if (scene.brdf && scene_has_spectral_index(scene))
    throw SceneError("outputs.brdf: the BRDF grid is not available with a spectral surface.n or surface.k (allowed: "
                     "outputs.rtable, or scalar n and k)");
  if (progress) progress("rho_surf", 0.0);
  JobResult out = prepare_job(scene, checkpoint.ranks);
  const bool have_rho = job_builds_rho_surf_table(scene, *out.model);
  check_stop("after the rho_surf table");
  {
    // The effect plan (plan/effect_plan.h). Its second-order pilot runs only when the decision or the record
    // needs it (second order requested or left to the planner), so a first-order table does not pay for it.
    PlanOptions plan_options;
    plan_options.pilot_always = false;
    plan_options.threads = out.threads;
    plan_options.ranks = checkpoint.ranks;
    out.plan = plan_effects(scene, plan_options, have_rho ? &out.rho_surf : nullptr);
  }
  const bool second_order = out.plan.enabled("second_order");
  out.effects.push_back("rough");
  if (scene.surface.alpha_v > 0) out.effects.push_back("volume");
  if (scene.surface.alpha_s > 0) out.effects.push_back("specular_albedo");
  if (scene_is_spectral(scene)) out.effects.push_back("spectral");  // nothing spectral is computed otherwise

  {
    // Every result file carries the r-table (the product); at 1 deg when the scene asks only for grids.
    auto t0 = std::chrono::steady_clock::now();
    // One table per distinct angle, in increasing order (the file's angle axis is a strictly increasing scale).
    const std::vector<double> angles = rtable_angles(scene);
    if (scene_has_spectral_index(scene)) {  // n(lambda), k(lambda): the model per wavelength, then weighted
      if (progress) progress("rtable (spectral)", 0.0);
      out.spectral_rtables = compute_spectral_rtables(scene, angles, out.threads);
      out.rtables = photometric_rtables(*out.spectral_rtables);
    }
    for (size_t a = 0; a < angles.size() && !out.spectral_rtables; ++a) {
      if (progress) progress("rtable", static_cast<double>(a) / angles.size());
      const SecondOrderCheckpoint ck{checkpoint.second_order, static_cast<int>(a), checkpoint.stop, checkpoint.ranks};
      out.rtables.push_back(second_order ? rtable_with_second_order(scene, out, angles[a], ck)
                                                       : compute_rtable(*out.model, out.rho_surf, angles[a]));
      if (a + 1 < angles.size()) check_stop("between r-tables");
    }
    if (wants_spectral_rtable(scene) && !out.spectral_rtables)
      out.spectral_rtables = alpha_v_spectral_rtables(scene, out.rtables);
    out.rtable_seconds = seconds_since(t0);
  }
  if (wants_spectral_brdf(scene)) out.spectral_brdf = spectral_brdf_scales(scene);
  if (scene.brdf) {
    const auto t0 = std::chrono::steady_clock::now();
    const AngularAxes axes = uniform_isotropic_axes(scene.brdf->theta_step(false), scene.brdf->phi_step(false));
    out.brdf = compute_brdf_grid(*out.model, out.rho_surf, axes, out.threads,
                                 progress ? [&](double f) { progress("brdf", f); } : std::function<void(double)>{},
                                 checkpoint.ranks);
    if (second_order && scene.second_order.brdf) {
      check_stop("after the first-order grid");
      add_second_order_to_grid(scene, out, {checkpoint.second_order, kBrdfFieldTable, checkpoint.stop, checkpoint.ranks});
    }
    mark_second_order_outputs(out.effects, second_order && scene.second_order.brdf);
    out.brdf_seconds = seconds_since(t0);
  }
  if (progress) progress("done", 1.0);
  return out;
}

}  // namespace rb
