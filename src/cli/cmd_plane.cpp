// roadbrdf plane (--s S --n N [--slopes JSON] | --scene FILE) --theta1 DEG [--step DEG] [--relative X]
//                [--max-paths P] [--seed X] [--threads N] -o FILE
// Luminance factor beta_L = pi q in the plane of incidence, first and second order separately (the paper's
// figures 2 and 3), written to an HDF5 file (group /plane, see docs/second-order-validation.md) and printed. Any
// slope distribution of the scene schema; the plane of incidence is the xz-plane of the surface frame (turn
// anisotropic slopes with their orientation_deg).
#include <chrono>
#include <cmath>
#include <memory>

#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/common.h"
#include "cli/slopes_option.h"
#include "cli/validators.h"
#include "grids/plane_cut.h"
#include "io_out/result_file.h"
#include "parallel/stopwatch.h"
#include "parallel/threads.h"
#include "plan/effect_plan.h"

namespace rb::cli {

namespace {
struct PlaneOptions {
  double s = 1, n = 1.5, theta1 = 30, step = 1, relative = 0.01, absolute_fraction = 1e-3;
  long max_paths = 1L << 22;
  unsigned long long seed = 1;
  int threads = 0;
  std::string output;
  bool quiet = false;
  SlopesOption slopes;
};
}  // namespace

Action add_plane_command(CLI::App& app) {
  auto opt = std::make_shared<PlaneOptions>();
  auto* s_option = app.add_option("--s", opt->s, "roughness parameter s > 0 (of the Gaussian slopes, or the s of --slopes)");
  auto* n_option = app.add_option("--n", opt->n, "refractive index n >= 1");
  add_slopes_options(app, opt->slopes);
  app.add_option("--theta1", opt->theta1, "incidence angle, degrees [0, 90)")->required();
  app.add_option("--step", opt->step, "step of theta2 in degrees (theta2 from -90 to 90)")->check(finite_range(0.01, 45.0));
  app.add_option("--relative", opt->relative, "stderr target of second order relative to first order")->check(finite_range(1e-6, 1.0));
  app.add_option("--absolute-fraction", opt->absolute_fraction, "stderr floor as a fraction of the largest first order")
      ->check(finite_range(0.0, 1.0));
  app.add_option("--max-paths", opt->max_paths, "path budget per point")->check(CLI::Range(16L, 1L << 40));
  app.add_option("--seed", opt->seed, "seed");
  app.add_option("--threads", opt->threads, "threads (0 = all cores)")->check(CLI::Range(0, 1024));
  app.add_option("-o,--output", opt->output, "HDF5 file to write")->check(non_empty_path());
  app.add_flag("--quiet", opt->quiet, "no table on stdout");
  return [opt, s_option, n_option]() {
    if (opt->slopes.scene_file.empty() &&
        (n_option->count() == 0 || (s_option->count() == 0 && opt->slopes.slopes_json.empty())))
      throw BadInput("plane: give --s and --n (or --slopes and --n for other slope distributions), or --scene FILE");
    if (!opt->slopes.scene_file.empty() && (s_option->count() > 0 || n_option->count() > 0))
      throw BadInput("plane: --scene FILE gives the surface; --s and --n do not apply");
    if (!(opt->s > 0)) throw BadInput(fmt::format("--s {} is out of range: allowed s > 0", opt->s));
    if (!(opt->n >= 1)) throw BadInput(fmt::format("--n {} is out of range: allowed n >= 1", opt->n));
    if (!(opt->theta1 >= 0 && opt->theta1 < 90))
      throw BadInput(fmt::format("--theta1 {} is out of range: allowed 0 <= theta1 < 90", opt->theta1));
    if (!opt->output.empty()) require_writable_output(opt->output);
    const auto t0 = std::chrono::steady_clock::now();
    // The surface as a scene: the rough term alone, with second order (what the cut shows).
    const Scene surface = scene_of_slopes_option(
        opt->slopes, s_option->count() > 0 ? std::optional<double>(opt->s) : std::nullopt, opt->n);
    Scene scene = default_scene();
    scene.name = "plane cut";
    scene.surface = SurfaceParams{};
    scene.surface.s = surface.surface.s;
    scene.surface.ior = surface.surface.ior;
    scene.surface_s_given = surface.surface_s_given;
    scene.slopes = surface.slopes;  // a spectral index of a scene file: its photometric average, as in /surface
    scene.seed = scene.second_order.seed = opt->seed;
    scene.second_order.enabled = scene.second_order_given = scene.second_order_explicit = true;
    scene.second_order.relative = opt->relative;
    scene.second_order.max_paths = opt->max_paths;
    scene.threads = opt->threads;
    const std::shared_ptr<EmbrechtsModel> model_ptr = make_model(scene);
    const EmbrechtsModel& model = *model_ptr;
    std::vector<double> theta2;
    const int steps = static_cast<int>(std::lround(180.0 / opt->step));
    for (int k = 0; k <= steps; ++k) theta2.push_back(k == steps ? 90.0 : -90.0 + k * opt->step);
    const PlaneCut cut = compute_plane_cut(model, opt->theta1, theta2, opt->relative, opt->absolute_fraction,
                                           opt->max_paths, opt->seed, opt->threads);
    if (!opt->quiet) {
      fmt::print("# s = {:g}, n = {:g}, slopes {}, theta1 = {:g} deg; beta_L in the plane of incidence (theta2 > 0: "
                 "forward)\n",
                 scene.surface.s, scene.surface.ior.n, model.slopes().description(), opt->theta1);
      fmt::print("theta2_deg,first,second,second_stderr,paths\n");
      for (size_t k = 0; k < theta2.size(); ++k)
        fmt::print("{:g},{:.6g},{:.6g},{:.3g},{}\n", theta2[k], cut.first[k], cut.second[k], cut.second_std_error[k],
                   cut.paths[k]);
    }
    fmt::print(stderr, "plane: {} of {} points at the path budget\n", cut.points_at_budget, theta2.size());
    if (!opt->output.empty()) {
      PlanOptions plan_options;
      plan_options.pilot_always = plan_options.pilot_explicit = false;
      const EffectPlan plan = plan_effects(scene, plan_options);
      const double wall = seconds_since(t0);
      ResultContent content;
      content.plane = &cut;
      write_output(opt->output, [&] {
        write_result_file(opt->output, RunRecord{scene, model, plan, {"rough", "second_order"}, resolve_threads(opt->threads), wall, {}},
                          content);
      });
    }
    return kExitOk;
  };
}

}  // namespace rb::cli
