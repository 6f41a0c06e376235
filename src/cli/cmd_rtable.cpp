// roadbrdf rtable [SCENE] [-o FILE] [--alpha DEG...] [--tolerance X] [--threads N] [--quiet] [--all-cells]
#include <chrono>
#include <cmath>
#include <memory>

#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/common.h"
#include "cli/interrupt.h"
#include "plan/checkpointed_job.h"
#include "io/result_file.h"
#include "io/rtable_spectral.h"
#include "io/scene.h"

namespace rb::cli {

namespace {
struct RTableOptions {
  std::string scene_path, output;
  std::vector<double> alphas;
  double tolerance = 0;
  int threads = -1;
  bool quiet = false, all_cells = false;
  bool second_order = false;
  double second_order_relative = 0;
  long long seed = -1;
  bool resume = false, restart = false;
};

// Command-line overrides of the scene, with the same ranges as the schema.
void apply_overrides(Scene& scene, const std::vector<double>& alphas, double tolerance, int threads) {
  if (!alphas.empty()) {
    for (double a : alphas)
      if (!(a > 0.0 && a < 90.0))
        throw BadInput(fmt::format("--alpha {} is out of range: allowed 0 < alpha < 90 (degrees)", a));
    scene.rtable = RTableRequest{alphas};
  }
  if (tolerance != 0) {
    if (!(tolerance >= 1e-12 && tolerance <= 0.1))
      throw BadInput(fmt::format("--tolerance {} is out of range: allowed 1e-12 <= tolerance <= 0.1", tolerance));
    scene.tolerance = tolerance;
  }
  if (threads >= 0) scene.threads = threads;
  if (!scene.rtable) scene.rtable = RTableRequest{};
}
}  // namespace

Scene load_scene_or_default(const std::string& path) { return path.empty() ? default_scene() : load_scene_file(path); }

Action add_rtable_command(CLI::App& app) {
  auto opt = std::make_shared<RTableOptions>();
  app.add_option("scene", opt->scene_path, "scene JSON file (omit for the built-in default surface)");
  app.add_option("-o,--output", opt->output, "write the result to this HDF5 file");
  app.add_option("--alpha", opt->alphas, "observation angle(s) in degrees (default 1)");
  app.add_option("--tolerance", opt->tolerance, "relative tolerance of the quadratures (default 1e-6)");
  app.add_option("--threads", opt->threads, "threads (0 = all cores)")->check(CLI::Range(0, 1024));
  app.add_flag("--quiet", opt->quiet, "no progress and no table; only the summary line");
  app.add_flag("--all-cells", opt->all_cells, "print cells outside the CIE staircase too");
  app.add_flag("--second-order", opt->second_order,
               "add second-order inter-facet reflections (scene's accuracy.second_order, else its defaults)");
  app.add_option("--second-order-relative", opt->second_order_relative,
                 "standard-error target of second order relative to each cell's first-order r (implies --second-order)")
      ->check(CLI::Range(1e-6, 1.0));
  app.add_option("--seed", opt->seed, "seed of the random estimates (overrides the scene)")
      ->check(CLI::Range(0LL, 9007199254740991LL));
  app.add_flag("--resume", opt->resume,
               "continue the interrupted run whose checkpoint is OUTPUT.partial (second order; see docs/checkpoints.md)");
  app.add_flag("--restart", opt->restart, "discard the checkpoint OUTPUT.partial of an interrupted run and start over");
  return [opt]() {
    const auto t0 = std::chrono::steady_clock::now();
    if ((opt->resume || opt->restart) && opt->output.empty()) throw BadInput("--resume and --restart need -o FILE");
    checkpoint_policy(opt->resume, opt->restart);  // both: bad input, before any work
    Scene scene = load_scene_or_default(opt->scene_path);
    apply_overrides(scene, opt->alphas, opt->tolerance, opt->threads);
    if (opt->seed >= 0) scene.seed = scene.second_order.seed = static_cast<unsigned long long>(opt->seed);
    if (opt->second_order || opt->second_order_relative > 0)
      scene.second_order.enabled = scene.second_order_explicit = true;  // the planner keeps an explicit choice
    if (opt->second_order_relative > 0) scene.second_order.relative = opt->second_order_relative;
    if (opt->seed >= 0) scene.source["seed"] = opt->seed;
    // The provenance records what was run, not only what the file said (a choice left to the effect planner is
    // recorded in /provenance/plan instead).
    if (scene.second_order.enabled && scene.second_order_explicit) {
      const SecondOrderSettings& so = scene.second_order;
      scene.source["accuracy"]["second_order"] = {{"enabled", true},          {"absolute", so.absolute},
                                                  {"relative", so.relative},  {"min_paths", so.min_paths},
                                                  {"max_paths", so.max_paths}, {"rho_surf_nodes", so.rho_nodes},
                                                  {"rho_surf_paths", so.rho_paths}};
    }
    scene.brdf.reset();  // rtable computes tables only; `grid` computes grids
    if (!opt->output.empty()) require_writable_output(opt->output);
    // Second order takes long: such a run keeps its estimates in OUTPUT.partial and can be resumed.
    const bool checkpointed = !opt->output.empty() && job_has_checkpoint_units(scene);
    JobResult job;
    if (checkpointed) {
      const nlohmann::json settings = {{"observation_angles_deg", planned_observation_angles(scene)},
                                       {"tolerance", scene.tolerance},
                                       {"seed", scene.seed}};
      CheckpointedJobReport report;
      job = run_checkpointed_job(
          scene, opt->output,
          make_checkpoint_request(opt->resume, opt->restart, run_fingerprint("rtable", scene.source, settings)), t0,
          make_progress(opt->quiet), &report);
      if (report.cells_resumed > 0)
        fmt::print(stderr, "roadbrdf: resumed {} second-order cells from the checkpoint\n", report.cells_resumed);
    } else {
      job = run_job(scene, make_progress(opt->quiet));
    }
    if (!opt->output.empty() && !checkpointed) {
      Provenance prov{job.effects, scene.tolerance, job.threads,
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
      record_plan(job.plan, prov);
      write_output(opt->output, [&] {
        write_result_file(opt->output, scene, *job.model, job.rtables, nullptr, prov, [&](const h5::Group& root) {
          if (wants_spectral_rtable(scene))
            write_spectral_rtables(root, scene, job.rtables, job.spectral_rtables ? &*job.spectral_rtables : nullptr);
        });
      });
    }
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
