#pragma once
// A job: everything a scene asks for, computed in order (rho_surf cache, then r-tables, then grids). The job
// layer knows the scene and the evaluators; it knows nothing of files or terminals (progress goes through a
// callback).
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grids/brdf_grid.h"
#include "grids/rtable.h"
#include "grids/second_order.h"
#include "integrate/rho_surf.h"
#include "model/embrechts.h"
#include "plan/effect_plan.h"
#include "plan/spectral_job.h"
#include "scene/scene.h"

namespace rb {

// Called with a stage name and the fraction done in [0, 1].
using ProgressFn = std::function<void(const std::string& stage, double fraction)>;

struct JobResult {
  std::shared_ptr<EmbrechtsModel> model;
  RhoSurfTable rho_surf;
  std::vector<RTable> rtables;  // one per observation angle, in the scene's order
  std::optional<BrdfGrid> brdf;
  // The tables per wavelength (plan/spectral_job.h): with a spectral n or k always (rtables are then their
  // photometric sum), with an alpha_v spectrum when the scene asks for spectral r-tables.
  std::optional<SpectralRTables> spectral_rtables;
  std::optional<SpectralBrdfScales> spectral_brdf;  // a grid with an alpha_v spectrum, when the scene asks
  std::vector<std::string> effects;  // what was simulated, for the provenance
  double rho_surf_seconds = 0, rtable_seconds = 0, brdf_seconds = 0;
  SecondOrderAlbedoCurve rho_surf_second_order;  // A a_2(theta) added to rho_surf (zero when second order is off)
  double rho_surf_second_order_seconds = 0;
  int threads = 1;
  EffectPlan plan;  // what the job simulated and why (plan/effect_plan.h); run_job follows it
};

// Checkpoint hooks of a job (docs/checkpoints.md): the store of the second-order estimates (table a = the a-th
// r-table in increasing angle, kBrdfFieldTable - level = a level of the grid's second-order field) and the stop request
// (grids/interrupt.h), checked between the stages and between second-order cells; run_job then throws
// Interrupted. Both null: no checkpoint, no interruption.
// `ranks`: the processes that share the second-order cells (parallel/ranks.h; null: this one alone); with
// several, rank 0 alone has the store and every rank ends with the whole result.
struct JobCheckpoint {
  SecondOrderCellStore* second_order = nullptr;
  const std::atomic<bool>* stop = nullptr;
  const RankGroup* ranks = nullptr;
};

// Follows the effect plan of the scene (plan_effects, computed here with the job's rho_surf table): second order
// runs when the plan enables it (which is scene.second_order.enabled unless the planner decides, see
// plan/effect_plan.h).
JobResult run_job(const Scene& scene, const ProgressFn& progress = {}, const JobCheckpoint& checkpoint = {});

// True when run_job of the scene spends its time in second-order estimates that a checkpoint can keep
// (SecondOrderCellStore).
bool job_has_checkpoint_units(const Scene& scene);

// What run_job builds before its tables: the thread count, the model and the rho_surf table (deterministic: a job
// whose r-tables come from a checkpoint rebuilds them and continues exactly as an uninterrupted one).
// `ranks` share the rho_surf table's integrals (collective; null: this process alone).
JobResult prepare_job(const Scene& scene, const RankGroup* ranks = nullptr);

// The observation angles of the job's r-tables, in the order of JobResult::rtables, are rtable_angles(scene).

// True when run_job builds the scene's rho_surf table (JobResult::rho_surf): the slopes are isotropic, or there
// is a volume term or second order (its energy guard), and n and k are not spectra (those build one table per wavelength, plan/spectral_job.h).
bool job_builds_rho_surf_table(const Scene& scene, const EmbrechtsModel& model);

// True when the scene adds second order to its grids (3D or 4D): accuracy.second_order on, and .brdf (default).
bool grid_wants_second_order(const Scene& scene);
// A file never claims an effect its grid lacks: with a grid that has no second order, the effect "second_order"
// of the r-tables becomes "second_order_rtable_only".
void mark_second_order_outputs(std::vector<std::string>& effects, bool grid_has_second_order);

}  // namespace rb
