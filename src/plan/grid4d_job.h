#pragma once
// The 4D grid of a job (grids/brdf_grid4d.h), computed plane by plane and handed to a sink as it goes, so that
// memory stays bounded for any resolution: what `roadbrdf grid` computes when the slopes are anisotropic (or when
// asked). The job computes; the sink stores (io_out/grid4d_file.h keeps the planes in the result file and records
// them in its checkpoint).
#include <atomic>
#include <cstddef>

#include <memory>

#include "grids/brdf_grid4d.h"
#include "grids/second_order_field.h"
#include "plan/job.h"

namespace rb {

class Grid4DSink {
 public:
  virtual ~Grid4DSink() = default;
  // True when theta_i plane i is stored already (by an earlier, interrupted run): it is not computed again.
  virtual bool has_plane(std::size_t theta_i) const = 0;
  // A plane, or a block of its lobes (Plane4D::last_of_plane), in increasing theta_i; the arrays are valid during
  // the call only.
  virtual void write(const Plane4D& block) = 0;
  // Returns when everything handed over is stored: called before a stop request ends the computation.
  virtual void drain() = 0;
  // Every plane this process computes has been handed over (a distributed sink then waits for the other ranks').
  virtual void done() {}
  // The stop request as the sink sees it: for a distributed sink, the one all ranks agreed on at the last
  // exchange (so that every rank stops after the same plane); null: the job's own.
  virtual const std::atomic<bool>* agreed_stop() const { return nullptr; }
};

struct Grid4DRun {
  Grid4DStats stats;
  RhoSurfOnAxes rho;  // rho_surf on the grid's axes (first order: the volume term's input without second order)
  double rho_seconds = 0;
  std::size_t planes_skipped = 0;  // stored by an earlier run
  // Second order (grid4d_has_second_order): the field the planes' term is interpolated from, its time, and the
  // largest standard error relative to the first-order q over the cells this run computed.
  std::shared_ptr<const SecondOrderField> second_order_field;
  double second_order_seconds = 0;
  double second_order_worst_relative_std_error = 0;
};

// True when the 4D grid of this job carries the second-order term: second order is on for the job and the scene
// adds it to grids (accuracy.second_order.brdf).
bool grid4d_has_second_order(const JobResult& job, const Scene& scene);

// rho_surf on the axes (from the job's table where it serves within the scene's tolerance, else integrated), the
// second-order field when the grid has one (grids/grid_second_order.h: computed again by a resumed run, bit for
// bit the same), then every plane the sink does not have yet, with q = rough + volume (+ second order). When `stop` is set, the computation ends after the current plane, once
// the sink has stored it, with Interrupted.
// `ranks` (parallel/ranks.h; null: this process alone) share the second-order field's nodes; the planes are
// shared by the sink (has_plane is true for the planes of other ranks).
Grid4DRun stream_grid4d(const JobResult& job, const Scene& scene, const Axes4D& axes, Grid4DSink& sink,
                        const ProgressFn& progress = {}, const std::atomic<bool>* stop = nullptr,
                        const RankGroup* ranks = nullptr);

}  // namespace rb
