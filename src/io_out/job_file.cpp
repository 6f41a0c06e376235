#include "io_out/job_file.h"

#include <optional>

#include "grids/second_order_field.h"
#include "grids/brdf_grid.h"
#include "io_out/result_file.h"
#include "io_out/shared_outcome.h"
#include "model/standard_grid.h"
#include "parallel/stopwatch.h"

namespace rb {

namespace {

// What determines the file besides the scene as run: the grid's resolved steps.
nlohmann::json fingerprint_settings(const Scene& scene) {
  if (!scene.brdf) return {{"grid", "none"}};
  return {{"grid", "3d"}, {"theta_step_deg", scene.brdf->theta_step(false)}, {"phi_step_deg", scene.brdf->phi_step(false)}};
}

// The job in its checkpoint: the cell sets are one per r-table and the 3D grid's second order when asked.
JobResult run_checkpointed(const Scene& scene, const std::string& path, const CheckpointRequest& request,
                           std::chrono::steady_clock::time_point started, const ProgressFn& progress,
                           JobFileReport& report, const RankGroup& ranks) {
  std::vector<CheckpointSecondOrderStore::Table> tables;
  const long rtable_cells = static_cast<long>(kStandardTanCount * kStandardBetaCount);
  const std::vector<double> angles = rtable_angles(scene);
  for (size_t a = 0; a < angles.size(); ++a) tables.push_back({static_cast<int>(a), rtable_cells});
  if (scene.brdf && scene.second_order.brdf) {
    const AngularAxes axes = uniform_isotropic_axes(scene.brdf->theta_step(false), scene.brdf->phi_step(false));
    const SecondOrderFieldLimits limits = second_order_field_limits(
        axes.theta_i_deg.back(), scene.brdf->theta_step(false), scene.brdf->phi_step(false), true);
    for (const auto& [id, nodes] : second_order_field_tables(limits, true)) tables.push_back({id, nodes});
  }
  // Rank 0 alone opens the checkpoint (or refuses it) and tells the others.
  std::optional<CheckpointFile> checkpoint;
  run_on_root_shared(ranks, [&] {
    checkpoint.emplace(path, run_fingerprint(scene.brdf ? "grid" : "rtable", scene, fingerprint_settings(scene)),
                       scene_to_json(scene).dump(), request.policy, request.note,
                       [&tables](const h5::Group& root) { return CheckpointSecondOrderStore::check_tables(root, tables); });
  });
  if (!ranks.is_root()) return run_job(scene, progress, JobCheckpoint{nullptr, request.stop, &ranks});
  CheckpointFile& cp = *checkpoint;
  if (cp.resumed()) cp.clear_results();
  std::optional<JobResult> job;
  {
    CheckpointSecondOrderStore store(cp, tables, scene.second_order);
    if (!cp.resumed()) cp.mark_ready();
    report.cells_resumed = store.known_cells();
    if (store.rejected_cells() > 0 && request.note)
      request.note("checkpoint '" + cp.path().string() + "': " + std::to_string(store.rejected_cells()) +
                   " recorded second-order cells fail their checksum or are inconsistent: they are estimated again");
    try {
      job = run_job(scene, progress, JobCheckpoint{&store, request.stop, &ranks});
    } catch (...) {
      // Interrupted or failed: keep what was estimated, close the checkpoint consistently, pass the error on.
      try {
        store.flush();
        store.release();
        cp.close();
      } catch (...) {
      }
      throw;
    }
    store.flush();
    store.release();
  }
  write_result_groups(cp.root(), record_of(scene, *job, seconds_since(started)), content_of(*job));
  cp.commit();
  return std::move(*job);
}

}  // namespace

JobResult run_job_to_file(const Scene& scene, const std::string& path, const CheckpointRequest& checkpoint,
                          std::chrono::steady_clock::time_point started, const ProgressFn& progress,
                          JobFileReport* report, const RankGroup& ranks) {
  JobFileReport local;
  JobFileReport& rep = report ? *report : local;
  if (job_has_checkpoint_units(scene)) {
    rep.checkpointed = true;
    return run_checkpointed(scene, path, checkpoint, started, progress, rep, ranks);
  }
  // A first-order job: the ranks share the grid's rows (every rank ends with the whole job), rank 0 writes.
  JobResult job = run_job(scene, progress, JobCheckpoint{nullptr, nullptr, &ranks});
  if (!ranks.is_root()) return job;
  const auto t1 = std::chrono::steady_clock::now();
  write_result_file(path, record_of(scene, job, seconds_since(started)), content_of(job));
  rep.write_seconds = seconds_since(t1);
  return job;
}

}  // namespace rb
