#include "plan/grid4d_job.h"

#include <chrono>
#include <optional>

#include <algorithm>
#include <vector>

#include "grids/grid_second_order.h"
#include "grids/interrupt.h"
#include "parallel/stopwatch.h"

namespace rb {


bool grid4d_has_second_order(const JobResult& job, const Scene& scene) {
  return grid_wants_second_order(scene) &&
         std::find(job.effects.begin(), job.effects.end(), "second_order") != job.effects.end();
}

Grid4DRun stream_grid4d(const JobResult& job, const Scene& scene, const Axes4D& axes, Grid4DSink& sink,
                        const ProgressFn& progress, const std::atomic<bool>* job_stop, const RankGroup* ranks) {
  Grid4DRun run;
  const RankGroup& group = ranks ? *ranks : single_process();
  const std::atomic<bool>* stop = sink.agreed_stop() ? sink.agreed_stop() : job_stop;
  const auto t0 = std::chrono::steady_clock::now();
  // The r-tables' rho_surf table (built whenever there is a volume term) serves the grid too, within its
  // tolerance; without a volume term rho_surf is only reported, integrated on the axes.
  const bool table_ready = job.rho_surf.depends_on_azimuth() && job.rho_surf.tolerance() <= scene.tolerance;
  run.rho = table_ready ? rho_surf_on_axes(job.rho_surf, axes)
                        : rho_surf_on_axes(*job.model, axes, scene.tolerance, job.threads);
  run.rho_seconds = seconds_since(t0);
  if (group.any(stop_requested(job_stop))) throw Interrupted("interrupted before the 4D grid");
  std::optional<Grid4DSecondOrder> second;
  if (grid4d_has_second_order(job, scene)) {
    const auto t1 = std::chrono::steady_clock::now();
    if (progress) progress("brdf4d second order", 0.0);
    second = grid4d_second_order(*job.model, job.rho_surf, run.rho, scene.second_order, job.rho_surf_second_order,
                                 axes, job.threads, {nullptr, kBrdfFieldTable, job_stop, ranks});
    run.second_order_field = second->field;
    run.second_order_seconds = seconds_since(t1);
  }
  for (std::size_t i = 0; i < axes.theta_deg.size(); ++i) run.planes_skipped += sink.has_plane(i);
  std::vector<double> so_value, so_se, so_q;
  const auto to_sink = [&](const Plane4D& block) {
    if (!second) return sink.write(block);
    Plane4D with = block;
    const double worst = grid4d_block_second_order(*second, axes, block, job.threads, so_value, so_se, so_q);
    run.second_order_worst_relative_std_error = std::max(run.second_order_worst_relative_std_error, worst);
    with.q = so_q.data();
    with.second_order = so_value.data();
    with.second_order_stderr = so_se.data();
    with.second_order_worst_relative_std_error = worst;
    sink.write(with);
  };
  run.stats = compute_brdf_grid4d(
      *job.model, axes, scene.tolerance, job.threads,
      [&](const Plane4D& block) {
        to_sink(block);
        if (block.last_of_plane && stop_requested(stop)) {
          sink.drain();  // the plane and its record are stored before the run stops
          throw Interrupted("4D grid interrupted");
        }
      },
      progress ? [&](double f) { progress("brdf4d", f); } : std::function<void(double)>{}, false,
      second ? &second->reflected : &run.rho, [&](std::size_t i) { return sink.has_plane(i); });
  sink.done();
  // A distributed sink may agree on a stop while this rank waits for the others' last planes.
  if (sink.agreed_stop() && stop_requested(stop)) throw Interrupted("4D grid interrupted");
  return run;
}

}  // namespace rb
