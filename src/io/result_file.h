#pragma once
// The HDF5 result file (layout: schemas/output-layout.json). Written to a temporary name in the target's
// folder and renamed when complete, so that a failure never leaves a partial file at the target name.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "grids/brdf_grid.h"
#include "grids/rtable.h"
#include "io/scene.h"
#include "model/embrechts.h"

namespace rb {

// The current time as ISO 8601 UTC, e.g. 2026-12-13T21:33:15Z (the provenance's created_utc).
std::string utc_timestamp();

struct Provenance {
  // Not an aggregate since the plan members were added, so that Provenance{effects, tolerance, threads, wall}
  // keeps working without -Wmissing-field-initializers.
  Provenance(std::vector<std::string> effects_ = {}, double tolerance_ = 1e-6, int threads_ = 1,
             double wall_time_s_ = 0)
      : effects(std::move(effects_)), tolerance(tolerance_), threads(threads_), wall_time_s(wall_time_s_) {}
  std::vector<std::string> effects;
  double tolerance = 1e-6;
  int threads = 1;
  double wall_time_s = 0;
  // The effect plan (plan/effect_plan.h, plan_to_json) as JSON text, written as /provenance/plan; empty: no plan
  // attributes are written.
  std::string plan_json;
  // The effects the plan left out, each with the bound that justified it (NaN if none): /provenance attributes
  // skipped_effects (JSON list of names), skipped_<name>_bound and skipped_<name>_bound_kind.
  struct SkippedEffect {
    std::string name;
    double bound = 0;
    std::string bound_kind;
  };
  std::vector<SkippedEffect> skipped;
};

// Throws std::runtime_error (with the HDF5 or system message) on failure; the target is then untouched.
void write_result_file(const std::string& path, const Scene& scene, const EmbrechtsModel& model,
                       const std::vector<RTable>& rtables, const BrdfGrid* brdf, const Provenance& provenance);

namespace h5 {
class Group;
}
// The same, and `extra(root)` is called after the r-tables and the 3D grid are written, before /surface and
// /provenance: groups streamed while they are computed (the 4D grid) go there. `provenance` is read after
// extra returns, so extra may complete it (e.g. the wall time).
void write_result_file(const std::string& path, const Scene& scene, const EmbrechtsModel& model,
                       const std::vector<RTable>& rtables, const BrdfGrid* brdf, const Provenance& provenance,
                       const std::function<void(const h5::Group& root)>& extra);

// /rtable alone, exactly as write_result_groups writes it (for a checkpoint that keeps the r-tables of a long
// job, plan/grid4d_job.cpp; write_result_groups is then called with no r-tables).
void write_rtable_group(const h5::Group& root, const Scene& scene, const std::vector<RTable>& rtables);

// The groups of write_result_file (/rtable, /brdf, extra's, /surface, /provenance) written into `root` of a file
// the caller owns, creates and commits: for runs that build their result in a checkpoint file
// (io/checkpoint_file.h). The group handles are closed when it returns. Throws like write_result_file.
void write_result_groups(const h5::Group& root, const Scene& scene, const EmbrechtsModel& model,
                         const std::vector<RTable>& rtables, const BrdfGrid* brdf, const Provenance& provenance,
                         const std::function<void(const h5::Group& root)>& extra);

}  // namespace rb
