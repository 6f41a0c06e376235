#pragma once
// run_job with its result file built in a checkpoint (docs/checkpoints.md): for runs whose long part is the
// second order (r-tables with accuracy.second_order, the 3D grid with second_order.brdf). The per-cell estimates
// are kept in `<path>.partial` as they are made; a stop request ends the run after the running cells
// (Interrupted); a resumed run estimates only the cells not kept. The result's datasets are bit-identical to those
// of an uninterrupted run.
#include <chrono>
#include <string>

#include "io/checkpoint_file.h"
#include "io/scene.h"
#include "plan/job.h"

namespace rb {

// True when run_job of the scene spends its time in second-order estimates that a checkpoint can keep.
bool job_has_checkpoint_units(const Scene& scene);

struct CheckpointedJobReport {
  long cells_resumed = 0;  // second-order cells taken from the checkpoint
};

// run_job(scene) and the result file `path` (write_result_file's groups, with the spectral r-tables when the
// scene asks for them), built in the checkpoint of `request` (enabled is implied). `started` is the start of the
// command (the provenance's wall time). Throws CheckpointConflict, Interrupted (checkpoint closed consistently),
// or the errors of run_job and the writers (the checkpoint then stays for a resume).
JobResult run_checkpointed_job(const Scene& scene, const std::string& path, const CheckpointRequest& request,
                               std::chrono::steady_clock::time_point started, const ProgressFn& progress = {},
                               CheckpointedJobReport* report = nullptr);

}  // namespace rb
