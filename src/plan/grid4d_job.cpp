#include "plan/grid4d_job.h"

#include <chrono>

#include "grids/brdf_grid4d.h"
#include "io/brdf4d_file.h"
#include "io/result_file.h"
#include "io/rtable_spectral.h"
#include "model/geometry.h"

namespace rb {

bool needs_4d_grid(const Scene& scene) { return scene.slopes && !scene.slopes->is_isotropic(); }

Grid4DJobReport run_grid4d_job(const Scene& scene_in, const std::string& path, int deflate_level,
                               const ProgressFn& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  Scene scene = scene_in;
  const BrdfRequest request = scene.brdf ? *scene.brdf : BrdfRequest{};
  scene.brdf.reset();  // run_job computes the r-tables only
  const JobResult job = run_job(scene, progress);
  Grid4DJobReport rep;
  rep.rtable_seconds = since(t0);
  rep.threads = job.threads;
  const Axes4D axes = uniform_axes_4d(request.theta_step_deg, request.phi_step_deg);
  rep.n_theta = axes.theta_deg.size();
  rep.n_phi = axes.phi_deg.size();
  rep.cells = axes.cells();
  std::vector<std::string> effects = job.effects;
  effects.push_back("brdf4d");
  Provenance prov{effects, scene.tolerance, job.threads, 0.0};
  write_result_file(path, scene_in, *job.model, job.rtables, nullptr, prov, [&](const h5::Group& root) {
    if (wants_spectral_rtable(scene_in)) write_spectral_rtables(root, scene_in, job.rtables);
    const auto tg = std::chrono::steady_clock::now();
    Brdf4DWriter writer(root, axes, Brdf4DStorage{deflate_level, job.threads});
    std::vector<double> spec(axes.theta_deg.size());
    const auto tr = std::chrono::steady_clock::now();
    // The r-tables' rho_surf table (built whenever there is a volume term) serves the grid too, within its
    // tolerance; without a volume term rho_surf is only reported, integrated on the axes.
    const bool table_ready = job.rho_surf.depends_on_azimuth() && job.rho_surf.tolerance() <= scene.tolerance;
    const RhoSurfOnAxes rho = table_ready ? rho_surf_on_axes(job.rho_surf, axes)
                                          : rho_surf_on_axes(*job.model, axes, scene.tolerance, job.threads);
    const double rho_seconds = since(tr);
    const Grid4DStats st = compute_brdf_grid4d(
        *job.model, axes, scene.tolerance, job.threads,
        [&](const Plane4D& plane) {
          spec[plane.theta_i_index] = plane.specular_albedo[0];
          writer.write_plane(plane);
        },
        progress ? [&](double f) { progress("brdf4d", f); } : std::function<void(double)>{}, false, &rho);
    writer.finish(rho, spec);
    rep.rho_seconds = rho_seconds;
    rep.compute_seconds = st.compute_seconds;
    rep.write_seconds = st.sink_seconds;
    rep.rho_evaluations = st.rho_evaluations;
    rep.fast_kernel = st.fast_kernel;
    rep.raw_bytes = writer.raw_bytes();
    rep.stored_bytes = writer.stored_bytes();
    rep.grid_seconds = since(tg);
    prov.wall_time_s = since(t0);
  });
  rep.total_seconds = since(t0);
  return rep;
}

}  // namespace rb
