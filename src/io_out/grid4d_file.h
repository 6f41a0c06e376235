#pragma once
// The 4D grid job and its result file: /rtable, /brdf4d streamed plane by plane as it is computed
// (plan/grid4d_job.h, io_out/brdf4d_file.h), /brdf4d/spectral when asked, /surface and /provenance.
//
// Checkpoints (docs/checkpoints.md): with CheckpointRequest::enabled the file is built in `<path>.partial`. Its
// layout: /checkpoint/brdf4d/planes_done (uint8 per theta_i plane) and /checkpoint/brdf4d/specular_albedo (per
// theta_i), written whole at set-up so that later writes touch raw data only; every plane is recorded when written
// (chunks, flush, flag, flush); /checkpoint attributes rtables_done and effects once the r-tables are kept. A stop
// request ends the job after the current plane (Interrupted), and a resumed job computes only the planes not
// recorded. The result's datasets are bit-identical to those of an uninterrupted run.
#include <cstddef>
#include <string>

#include "grids/second_order_field.h"
#include "io_out/checkpoint_file.h"
#include "parallel/ranks.h"
#include "plan/job.h"
#include "scene/scene.h"

namespace rb {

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
  // Second order of the grid (grids/grid_second_order.h): the field's report and time, the worst cell.
  bool second_order = false;
  double second_order_seconds = 0;
  SecondOrderFieldReport second_order_field;
  double second_order_worst_relative_std_error = 0;
  // A distributed run (parallel/ranks.h): the ranks, the time in the exchanges of planes, the encoded bytes rank 0
  // received.
  int ranks = 1;
  double exchange_seconds = 0;  // rank 0 in the exchanges: transfers, and waiting for the slowest rank
  double encode_seconds = 0;    // rank 0 encoding its own blocks
  double store_seconds = 0;     // rank 0's writer thread storing every rank's chunks (beside the computation)
  std::size_t bytes_received = 0;
};

// Computes and writes the result file `path` (atomically). The steps are the scene's brdf request (4D defaults,
// scene/scene.h). deflate_level: the chunks' zlib level (io_out/brdf4d_file.h). Throws CheckpointConflict if the
// policy forbids an existing checkpoint, Interrupted on a stop request (the checkpoint closed consistently).
// `ranks`: the processes that share the work (parallel/ranks.h); rank 0 alone writes the file (and its
// checkpoint, which a distributed run always keeps); the others return their share's figures.
Grid4DJobReport run_grid4d_to_file(const Scene& scene, const std::string& path, int deflate_level,
                                   const ProgressFn& progress = {}, const CheckpointRequest& checkpoint = {},
                                   const RankGroup& ranks = single_process());

}  // namespace rb
