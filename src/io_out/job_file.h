#pragma once
// A job and its result file (io_out/result_file.h): what `roadbrdf rtable -o` and the 3D `roadbrdf grid` run. A
// job whose long part is second order (job_has_checkpoint_units) builds its file in the checkpoint
// `<path>.partial` (docs/checkpoints.md): the per-cell estimates are kept as they are made, a stop request ends the
// run after the running cells (Interrupted), a resumed run estimates only the cells not kept, and the datasets
// are bit-identical to those of an uninterrupted run. Other jobs compute, then write.
#include <chrono>
#include <string>

#include "io_out/checkpoint_file.h"
#include "parallel/ranks.h"
#include "plan/job.h"
#include "scene/scene.h"

namespace rb {

struct JobFileReport {
  bool checkpointed = false;
  long cells_resumed = 0;    // second-order cells taken from the checkpoint
  double write_seconds = 0;  // writing the file after the job (jobs without a checkpoint)
};

// `started` is the start of the command (the provenance's wall time); `checkpoint` applies to the jobs with
// checkpoint units (its `enabled` is implied for them and ignored otherwise). Throws CheckpointConflict,
// Interrupted (the checkpoint closed consistently) or the errors of the job and the writers (a checkpoint then
// stays for a resume).
// `ranks` (parallel/ranks.h) share the second-order cells; rank 0 alone keeps the checkpoint and writes the file,
// and every rank returns the whole job.
JobResult run_job_to_file(const Scene& scene, const std::string& path, const CheckpointRequest& checkpoint,
                          std::chrono::steady_clock::time_point started, const ProgressFn& progress = {},
                          JobFileReport* report = nullptr, const RankGroup& ranks = single_process());

}  // namespace rb
