// roadbrdf grid SCENE -o FILE [--theta-step DEG] [--phi-step DEG] [--4d] [--deflate N] [--threads N] [--quiet]
//               [--resume | --restart]
#include <chrono>
#include <memory>

#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/common.h"
#include "cli/validators.h"
#include "cli/interrupt.h"
#include "io_out/grid4d_file.h"
#include "io_out/job_file.h"
#include "io_out/preflight.h"
#include "parallel/stopwatch.h"
#include "scene/overrides.h"

namespace rb::cli {

namespace {
struct GridOptions {
  std::string scene_path, output;
  bool quiet = false;
  bool force_4d = false;
  int deflate = 1;
  bool resume = false, restart = false;
  SceneOverrides overrides;
};

void print_grid4d_summary(const Grid4DJobReport& r, const std::string& output) {
  if (r.planes_resumed > 0)
    fmt::print(stderr, "roadbrdf: resumed {} of {} theta_i planes from the checkpoint\n", r.planes_resumed, r.n_theta);
  const double mb = 1e-6 * static_cast<double>(r.stored_bytes);
  fmt::print("grid4d {} x {} x {} x {} = {} cells ({} kernel, {} of {} lobes per plane computed, {} block{} per "
             "plane): rho_surf {:.3f} s ({} integrals), compute {:.3f} s, "
             "compress+write {:.3f} s (storing {:.3f} s on the writer thread), grid {:.3f} s ({:.3g} cells/s, {:.1f} MB/s stored, {:.1f} MB/s raw), "
             "{:.1f} MB stored of {:.1f} MB raw, total {:.3f} s (r-tables {:.3f} s), {} threads, to {}\n",
             r.n_theta, r.n_phi, r.n_theta, r.n_phi, r.cells, r.fast_kernel ? "fast" : "general", r.lobes_computed,
             r.n_phi, r.blocks_per_plane, r.blocks_per_plane == 1 ? "" : "s", r.rho_seconds, r.rho_evaluations,
             r.compute_seconds, r.write_seconds, r.store_seconds, r.grid_seconds, static_cast<double>(r.cells) / r.grid_seconds,
             mb / r.grid_seconds, 1e-6 * static_cast<double>(r.raw_bytes) / r.grid_seconds, mb,
             1e-6 * static_cast<double>(r.raw_bytes), r.total_seconds, r.rtable_seconds,
             r.ranks > 1 ? fmt::format("{} ranks x {}", r.ranks, r.threads) : std::to_string(r.threads), output);
  if (r.ranks > 1)
    fmt::print("distributed: {} ranks; rank 0: encode {:.3f} s, exchange {:.3f} s (transfers and waiting for the "
               "slowest rank) ({:.1f} MB received from the other ranks)\n",
               r.ranks, r.encode_seconds, r.exchange_seconds, 1e-6 * static_cast<double>(r.bytes_received));
  if (r.second_order)
    fmt::print("{}\n", format_field_summary(r.second_order_field, r.second_order_worst_relative_std_error));
}

void print_grid_summary(const JobResult& job, const JobFileReport& report, double seconds, const std::string& output) {
  if (report.cells_resumed > 0)
    fmt::print(stderr, "roadbrdf: resumed {} second-order cells from the checkpoint\n", report.cells_resumed);
  const AngularAxes& axes = job.brdf->axes;
  const double cells = static_cast<double>(axes.cells());
  if (report.checkpointed)
    fmt::print("grid {} x {} x {} = {:.0f} cells: computed and written in {:.3f} s ({} threads) to {}\n",
               axes.theta_i_deg.size(), axes.theta_o_deg.size(), axes.phi_deg.size(), cells, seconds, job.threads,
               output);
  else
    fmt::print("grid {} x {} x {} = {:.0f} cells: computed in {:.3f} s ({:.3g} cells/s, {} threads), written in "
               "{:.3f} s to {}\n",
               axes.theta_i_deg.size(), axes.theta_o_deg.size(), axes.phi_deg.size(), cells, job.brdf_seconds,
               cells / job.brdf_seconds, job.threads, report.write_seconds, output);
  if (job.brdf->second_order_field)
    fmt::print("{}\n", format_field_summary(job.brdf->second_order_field->report(),
                                            job.brdf->second_order_worst_relative_std_error));
}
}  // namespace

Action add_grid_command(CLI::App& app) {
  auto opt = std::make_shared<GridOptions>();
  SceneOverrides& o = opt->overrides;
  app.add_option("scene", opt->scene_path, "scene JSON file")->check(non_empty_path())->required();
  app.add_option("-o,--output", opt->output, "HDF5 file to write")->check(non_empty_path())->required();
  app.add_option("--threads", o.threads, "threads (0 = all cores)");
  app.add_option("--theta-step", o.theta_step_deg, "polar step in degrees (overrides the scene)");
  app.add_option("--phi-step", o.phi_step_deg, "azimuth step in degrees (overrides the scene)");
  app.add_flag("--quiet", opt->quiet, "no progress; only the summary line");
  app.add_flag("--4d", opt->force_4d, "write the 4D grid (/brdf4d) even for isotropic slopes (automatic for anisotropic)");
  app.add_option("--deflate", opt->deflate, "zlib level of the 4D grid (1..9; 0 = uncompressed chunks)")->check(CLI::Range(0, 9));
  app.add_flag("--resume", opt->resume,
               "continue the interrupted run whose checkpoint is OUTPUT.partial (4D grids, second order; see "
               "docs/checkpoints.md)");
  app.add_flag("--restart", opt->restart, "discard the checkpoint OUTPUT.partial of an interrupted run and start over");
  return [opt]() {
    const auto t0 = std::chrono::steady_clock::now();
    const RankGroup& ranks = *g_ranks;
    const bool quiet = opt->quiet || !ranks.is_root();  // rank 0 alone shows progress
    checkpoint_policy(opt->resume, opt->restart);  // both: bad input, before any work
    Scene scene = load_scene_or_default(opt->scene_path);
    if (!scene.brdf) scene.brdf = BrdfRequest{};
    apply_overrides(scene, opt->overrides);
    if (!scene.rtable) scene.rtable = RTableRequest{};
    if (scene_has_spectral_index(scene))
      throw BadInput("grid: BRDF grids are not available with a spectral surface.n or surface.k (use roadbrdf rtable)");
    require_writable_output(opt->output);
    const bool four_d = opt->force_4d || needs_4d_grid(scene);
    try {
      check_grid_resources(scene, four_d, opt->deflate, opt->output);
    } catch (const ResourceLimit& e) {
      throw BadInput(e.what());
    }
    // The stop handlers only for the runs that checkpoint (the others end at the first Ctrl-C).
    const CheckpointRequest checkpoint = four_d || job_has_checkpoint_units(scene)
                                             ? make_checkpoint_request(opt->resume, opt->restart)
                                             : CheckpointRequest{};
    if (four_d) {
      // A 4D grid takes long: it is built in OUTPUT.partial plane by plane and can be resumed.
      Grid4DJobReport r;
      write_output(opt->output, [&] {
        r = run_grid4d_to_file(scene, opt->output, opt->deflate, make_progress(quiet), checkpoint, ranks);
      });
      if (ranks.is_root()) print_grid4d_summary(r, opt->output);
      return kExitOk;
    }
    // Second order of the grid takes long: such a run keeps its estimates in OUTPUT.partial and can be resumed.
    JobFileReport report;
    JobResult job;
    const auto t1 = std::chrono::steady_clock::now();
    write_output(opt->output, [&] {
      job = run_job_to_file(scene, opt->output, checkpoint, t0, make_progress(quiet), &report, ranks);
    });
    if (ranks.is_root())
      print_grid_summary(job, report, seconds_since(t1), opt->output);
    return kExitOk;
  };
}

}  // namespace rb::cli
