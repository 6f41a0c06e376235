#include "plan/checkpointed_job.h"

#include <optional>

#include "grids/brdf_grid.h"
#include "grids/standard_grid.h"
#include "io/result_file.h"
#include "io/rtable_spectral.h"

namespace rb {

bool job_has_checkpoint_units(const Scene& scene) { return scene.second_order.enabled; }

JobResult run_checkpointed_job(const Scene& scene, const std::string& path, const CheckpointRequest& request,
                               std::chrono::steady_clock::time_point started, const ProgressFn& progress,
                               CheckpointedJobReport* report) {
  CheckpointFile cp(path, request.fingerprint, scene.source.dump(), request.policy, request.note);
  if (cp.resumed()) cp.clear_results();
  // The cell sets: one per r-table, and the 3D grid's second order when asked.
  std::vector<CheckpointSecondOrderStore::Table> tables;
  const long rtable_cells = static_cast<long>(kStandardTanCount * kStandardBetaCount);
  const std::vector<double> angles = planned_observation_angles(scene);
  if (scene.second_order.enabled)
    for (size_t a = 0; a < angles.size(); ++a) tables.push_back({static_cast<int>(a), rtable_cells});
  if (scene.brdf && scene.second_order.enabled && scene.second_order.brdf)
    tables.push_back({kBrdfSecondOrderTable,
                      static_cast<long>(uniform_isotropic_axes(scene.brdf->theta_step_deg, scene.brdf->phi_step_deg).cells())});
  std::optional<JobResult> job;
  {
    CheckpointSecondOrderStore store(cp, tables);
    if (!cp.resumed()) cp.mark_ready();
    if (report) report->cells_resumed = store.known_cells();
    try {
      job = run_job(scene, progress, JobCheckpoint{&store, request.stop});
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
  const Provenance prov{job->effects, scene.tolerance, job->threads,
                        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()};
  write_result_groups(cp.root(), scene, *job->model, job->rtables, job->brdf ? &*job->brdf : nullptr, prov,
                      [&](const h5::Group& root) {
                        if (wants_spectral_rtable(scene)) write_spectral_rtables(root, scene, job->rtables);
                      });
  cp.commit();
  return std::move(*job);
}

}  // namespace rb
