// roadbrdf grid SCENE -o FILE [--threads N] [--quiet]
#include <chrono>
#include <memory>

#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/common.h"
#include "cli/interrupt.h"
#include "io/checkpoint_file.h"
#include "plan/checkpointed_job.h"
#include "io/result_file.h"
#include "io/brdf_spectral.h"
#include "io/rtable_spectral.h"
#include "io/scene_spectral.h"
#include "io/scene.h"
#include "plan/grid4d_job.h"

namespace rb::cli {

Scene load_scene_or_default(const std::string& path);

namespace {
struct GridOptions {
  std::string scene_path, output;
  int threads = -1;
  bool quiet = false;
  double theta_step = 0, phi_step = 0;
  bool force_4d = false;
  int deflate = 1;
  bool resume = false, restart = false;
};

// What determines the grid file besides the scene as given (docs/checkpoints.md): the resolved steps, r-table
// angles and tolerance, and for the 4D grid the deflate level (its chunks are stored as compressed).
nlohmann::json fingerprint_settings(const Scene& scene, bool four_d, int deflate = 0) {
  nlohmann::json j = {{"theta_step_deg", scene.brdf->theta_step_deg},
                      {"phi_step_deg", scene.brdf->phi_step_deg},
                      {"observation_angles_deg", planned_observation_angles(scene)},
                      {"tolerance", scene.tolerance},
                      {"seed", scene.seed},
                      {"grid", four_d ? "4d" : "3d"}};
  if (four_d) j["deflate"] = deflate;
  return j;
}
}  // namespace

Action add_grid_command(CLI::App& app) {
  auto opt = std::make_shared<GridOptions>();
  app.add_option("scene", opt->scene_path, "scene JSON file")->required();
  app.add_option("-o,--output", opt->output, "HDF5 file to write")->required();
  app.add_option("--threads", opt->threads, "threads (0 = all cores)")->check(CLI::Range(0, 1024));
  app.add_option("--theta-step", opt->theta_step, "polar step in degrees (overrides the scene)")->check(CLI::Range(0.01, 45.0));
  app.add_option("--phi-step", opt->phi_step, "azimuth step in degrees (overrides the scene)")->check(CLI::Range(0.01, 90.0));
  app.add_flag("--quiet", opt->quiet, "no progress; only the summary line");
  app.add_flag("--4d", opt->force_4d, "write the 4D grid (/brdf4d) even for isotropic slopes (automatic for anisotropic)");
  app.add_option("--deflate", opt->deflate, "zlib level of the 4D grid (1..9; 0 = uncompressed chunks)")->check(CLI::Range(0, 9));
  app.add_flag("--resume", opt->resume,
               "continue the interrupted run whose checkpoint is OUTPUT.partial (4D grids, second order; see "
               "docs/checkpoints.md)");
  app.add_flag("--restart", opt->restart, "discard the checkpoint OUTPUT.partial of an interrupted run and start over");
  return [opt]() {
    const auto t0 = std::chrono::steady_clock::now();
    checkpoint_policy(opt->resume, opt->restart);  // both: bad input, before any work
    Scene scene = load_scene_or_default(opt->scene_path);
    if (!scene.brdf) scene.brdf = BrdfRequest{};
    if (opt->theta_step > 0) scene.brdf->theta_step_deg = opt->theta_step;
    if (opt->phi_step > 0) scene.brdf->phi_step_deg = opt->phi_step;
    if (!scene.rtable) scene.rtable = RTableRequest{};
    if (opt->threads >= 0) scene.threads = opt->threads;
    if (scene_has_spectral_index(scene))
      throw BadInput("grid: BRDF grids are not available with a spectral surface.n or surface.k (use roadbrdf rtable)");
    require_writable_output(opt->output);
    if (opt->force_4d || needs_4d_grid(scene)) {
      // The 3D defaults (0.5 deg, 1 deg) would make a 4D grid of 4.2e9 cells (50 GB): steps the scene and the
      // command line leave open default to 2 deg (6.6e7 cells) for the 4D grid.
      auto given = [&](const char* key) {
        const auto& j = scene.source;
        return j.contains("outputs") && j["outputs"].contains("brdf") && j["outputs"]["brdf"].contains(key);
      };
      if (!(opt->theta_step > 0) && !given("theta_step_deg")) scene.brdf->theta_step_deg = 2.0;
      if (!(opt->phi_step > 0) && !given("phi_step_deg")) scene.brdf->phi_step_deg = 2.0;
      // A 4D grid takes long: it is built in OUTPUT.partial plane by plane and can be resumed.
      Grid4DJobReport r;
      write_output(opt->output, [&] {
        r = run_grid4d_job(scene, opt->output, opt->deflate, make_progress(opt->quiet),
                           make_checkpoint_request(opt->resume, opt->restart,
                                                   run_fingerprint("grid4d", scene.source,
                                                                   fingerprint_settings(scene, true, opt->deflate))));
      });
      if (r.planes_resumed > 0)
        fmt::print(stderr, "roadbrdf: resumed {} of {} theta_i planes from the checkpoint\n", r.planes_resumed, r.n_theta);
      const double mb = 1e-6 * static_cast<double>(r.stored_bytes);
      fmt::print("grid4d {} x {} x {} x {} = {} cells ({} kernel, {} of {} lobes per plane computed, {} block{} per "
                 "plane): rho_surf {:.3f} s ({} integrals), compute {:.3f} s, "
                 "compress+write {:.3f} s, grid {:.3f} s ({:.3g} cells/s, {:.1f} MB/s stored, {:.1f} MB/s raw), "
                 "{:.1f} MB stored of {:.1f} MB raw, total {:.3f} s (r-tables {:.3f} s), {} threads, to {}\n",
                 r.n_theta, r.n_phi, r.n_theta, r.n_phi, r.cells, r.fast_kernel ? "fast" : "general", r.lobes_computed,
                 r.n_phi, r.blocks_per_plane, r.blocks_per_plane == 1 ? "" : "s", r.rho_seconds,
                 r.rho_evaluations, r.compute_seconds, r.write_seconds, r.grid_seconds,
                 static_cast<double>(r.cells) / r.grid_seconds, mb / r.grid_seconds,
                 1e-6 * static_cast<double>(r.raw_bytes) / r.grid_seconds, mb, 1e-6 * static_cast<double>(r.raw_bytes),
                 r.total_seconds, r.rtable_seconds, r.threads, opt->output);
      return kExitOk;
    }
    // Second order of the grid takes long: such a run keeps its estimates in OUTPUT.partial and can be resumed.
    if (job_has_checkpoint_units(scene)) {
      const auto t1 = std::chrono::steady_clock::now();
      CheckpointedJobReport report;
      const JobResult job = run_checkpointed_job(
          scene, opt->output,
          make_checkpoint_request(opt->resume, opt->restart,
                                  run_fingerprint("grid", scene.source, fingerprint_settings(scene, false))),
          t0, make_progress(opt->quiet), &report);
      if (report.cells_resumed > 0)
        fmt::print(stderr, "roadbrdf: resumed {} second-order cells from the checkpoint\n", report.cells_resumed);
      const double cells = static_cast<double>(job.brdf->axes.cells());
      fmt::print("grid {} x {} x {} = {:.0f} cells: computed and written in {:.3f} s ({} threads) to {}\n",
                 job.brdf->axes.theta_i_deg.size(), job.brdf->axes.theta_o_deg.size(), job.brdf->axes.phi_deg.size(),
                 cells, std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count(), job.threads,
                 opt->output);
      return kExitOk;
    }
    const JobResult job = run_job(scene, make_progress(opt->quiet));
    const auto t1 = std::chrono::steady_clock::now();
    Provenance prov{job.effects, scene.tolerance, job.threads, std::chrono::duration<double>(t1 - t0).count()};
    record_plan(job.plan, prov);
    write_output(opt->output, [&] {
      write_result_file(opt->output, scene, *job.model, job.rtables, &*job.brdf, prov, [&](const h5::Group& root) {
        if (wants_spectral_rtable(scene)) write_spectral_rtables(root, scene, job.rtables);
        if (wants_spectral_brdf(scene)) write_spectral_brdf(root, scene);
      });
    });
    const double write_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    const double cells = static_cast<double>(job.brdf->axes.cells());
    fmt::print("grid {} x {} x {} = {:.0f} cells: computed in {:.3f} s ({:.3g} cells/s, {} threads), written in {:.3f} s to {}\n",
               job.brdf->axes.theta_i_deg.size(), job.brdf->axes.theta_o_deg.size(), job.brdf->axes.phi_deg.size(),
               cells, job.brdf_seconds, cells / job.brdf_seconds, job.threads, write_s, opt->output);
    return kExitOk;
  };
}

}  // namespace rb::cli
