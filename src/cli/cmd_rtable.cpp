// roadbrdf rtable [SCENE] [-o FILE] [--alpha DEG...] [--tolerance X] [--threads N] [--quiet] [--all-cells]
//                 [--second-order] [--second-order-relative X] [--seed N] [--resume | --restart]
#include <chrono>
#include <memory>

#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/common.h"
#include "cli/validators.h"
#include "cli/interrupt.h"
#include "io_out/job_file.h"
#include "scene/overrides.h"

namespace rb::cli {

namespace {
struct RTableOptions {
  std::string scene_path, output;
  bool quiet = false, all_cells = false;
  bool resume = false, restart = false;
  SceneOverrides overrides;
};
}  // namespace

Action add_rtable_command(CLI::App& app) {
  auto opt = std::make_shared<RTableOptions>();
  SceneOverrides& o = opt->overrides;
  app.add_option("scene", opt->scene_path, "scene JSON file (omit for the built-in default surface)")->check(non_empty_path());
  app.add_option("-o,--output", opt->output, "write the result to this HDF5 file")->check(non_empty_path());
  app.add_option("--alpha", o.observation_angles_deg, "observation angle(s) in degrees (default 1)");
  app.add_option("--tolerance", o.tolerance, "relative tolerance of the quadratures (default 1e-6)");
  app.add_option("--threads", o.threads, "threads (0 = all cores)");
  app.add_flag("--quiet", opt->quiet, "no progress and no table; only the summary line");
  app.add_flag("--all-cells", opt->all_cells, "print cells outside the CIE staircase too");
  app.add_flag("--second-order", o.second_order,
               "add second-order inter-facet reflections (scene's accuracy.second_order, else its defaults)");
  app.add_option("--second-order-relative", o.second_order_relative,
                 "standard-error target of second order relative to each cell's first-order r (implies --second-order)");
  app.add_option("--seed", o.seed, "seed of the random estimates (overrides the scene)");
  app.add_flag("--resume", opt->resume,
               "continue the interrupted run whose checkpoint is OUTPUT.partial (second order; see docs/checkpoints.md)");
  app.add_flag("--restart", opt->restart, "discard the checkpoint OUTPUT.partial of an interrupted run and start over");
  return [opt]() {
    const auto t0 = std::chrono::steady_clock::now();
    const RankGroup& ranks = *g_ranks;
    const bool quiet = opt->quiet || !ranks.is_root();  // rank 0 alone shows progress and prints
    if ((opt->resume || opt->restart) && opt->output.empty()) throw BadInput("--resume and --restart need -o FILE");
    checkpoint_policy(opt->resume, opt->restart);  // both: bad input, before any work
    Scene scene = load_scene_or_default(opt->scene_path);
    apply_overrides(scene, opt->overrides);
    scene.brdf.reset();  // rtable computes tables only; `grid` computes grids
    JobResult job;
    if (opt->output.empty()) {
      job = run_job(scene, make_progress(quiet), JobCheckpoint{nullptr, nullptr, &ranks});
    } else {
      require_writable_output(opt->output);
      JobFileReport report;
      write_output(opt->output, [&] {
        // The stop handlers only for the runs that checkpoint (the others end at the first Ctrl-C).
        const CheckpointRequest checkpoint = job_has_checkpoint_units(scene)
                                                 ? make_checkpoint_request(opt->resume, opt->restart)
                                                 : CheckpointRequest{};
        job = run_job_to_file(scene, opt->output, checkpoint, t0, make_progress(quiet), &report, ranks);
      });
      if (report.cells_resumed > 0 && ranks.is_root())
        fmt::print(stderr, "roadbrdf: resumed {} second-order cells from the checkpoint\n", report.cells_resumed);
    }
    if (!ranks.is_root()) return kExitOk;
    for (const RTable& t : job.rtables) {
      if (!opt->quiet) fmt::print("{}\n", format_rtable(t, opt->all_cells));
      fmt::print("{}\n", format_rtable_summary(t));
      if (!t.second_order.empty()) fmt::print("{}\n", format_second_order_summary(t));
    }
    if (!opt->output.empty() && !opt->quiet) fmt::print("wrote {}\n", opt->output);
    return kExitOk;
  };
}

}  // namespace rb::cli
