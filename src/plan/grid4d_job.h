#pragma once
// The 4D grid job: what `roadbrdf grid` does when the scene's slopes are anisotropic (or when asked): the
// scene's r-tables (run_job without the 3D grid), then the 4D grid computed plane by plane and streamed into the
// result file's /brdf4d group (io/brdf4d_file.h), so that memory stays bounded for any resolution.
//
// Checkpoints (docs/checkpoints.md): with a CheckpointRequest the file is built in `<path>.partial`; every
// theta_i plane is recorded there when written (chunks, flush, flag, flush), a stop request ends the job after the
// current plane (Interrupted), and a resumed job computes only the planes not recorded. The result's datasets are
// bit-identical to those of an uninterrupted run.
#include <string>

#include "io/checkpoint_file.h"
#include "io/scene.h"
#include "plan/job.h"

namespace rb {

// True when the scene's grid must be 4D: its slopes are anisotropic.
bool needs_4d_grid(const Scene& scene);

struct Grid4DJobReport {
  std::size_t n_theta = 0, n_phi = 0, cells = 0;
  double rtable_seconds = 0;  // run_job: rho_surf cache and r-tables
  double rho_seconds = 0;     // rho_surf on the grid's axes
  double compute_seconds = 0; // the 4D kernel
  double write_seconds = 0;   // compression and H5Dwrite_chunk
  double grid_seconds = 0;    // rho + compute + write: the grid alone
  double total_seconds = 0;
  std::size_t raw_bytes = 0, stored_bytes = 0;  // of the planes written by this run
  std::size_t rho_evaluations = 0;
  std::size_t planes_resumed = 0;  // theta_i planes taken from the checkpoint (not computed by this run)
  bool fast_kernel = false;
  std::size_t lobes_computed = 0;    // lobes per plane computed (the others are symmetric copies)
  std::size_t blocks_per_plane = 1;  // lobe blocks per plane (memory budget, grids/brdf_grid4d.h)
  int threads = 1;
};

// Computes and writes the result file `path` (atomically) with /rtable, /brdf4d, /surface, /provenance. The
// scene's brdf request gives the steps (theta_step_deg over [0, 90), phi_step_deg over [0, 360)). With
// checkpoint.enabled the run checkpoints as above (CheckpointConflict if the policy forbids the existing
// checkpoint; Interrupted on a stop request: the checkpoint is then closed consistently).
Grid4DJobReport run_grid4d_job(const Scene& scene, const std::string& path, int deflate_level,
                               const ProgressFn& progress = {}, const CheckpointRequest& checkpoint = {});

}  // namespace rb
