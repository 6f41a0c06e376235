#pragma once
// The effect planner: which physical effects a job simulates (rough, volume, specular, second_order, spectral,
// grid_4d, symmetry, in that order), each with the reason and, for an effect left out, the bound that justifies
// it. Second order is the user's explicit choice, or the planner's from a pilot walk's estimate of its size against
// accuracy.second_order.relative. Pure (no I/O) and deterministic (seeded by the scene's seed). How each effect is
// decided and what the pilot estimates: docs/effect-plan.md.
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "grids/second_order_field.h"
#include "integrate/rho_surf.h"
#include "scene/scene.h"

namespace rb {

struct EffectDecision {
  std::string name;
  bool enabled = false;
  std::string reason;  // one sentence a person reads: why on, or why skipping is safe
  // The number that justified the decision (NaN if none), and what it measures (its units included).
  double bound = std::numeric_limits<double>::quiet_NaN();
  std::string bound_kind;
  bool user_choice = false;  // decided by an explicit request of the scene or the command line, not by the planner
};

// Second order over a grid, as the planner sees it before the run (grids/second_order_field.h): a pilot on the
// distinct level-0 nodes of the field, and per level of the field its nodes and estimated time.
struct GridSecondOrderPlan {
  bool four_d = false;
  double theta_max_deg = 0;
  SecondOrderFieldPilot pilot;
  struct Level {
    int level = 0;
    std::size_t nodes = 0, distinct_nodes = 0;
    double paths_per_node = 0;  // expected, for the relative target (clamped to min_paths .. max_paths)
    double seconds = 0;         // distinct_nodes * paths_per_node / the pilot's paths per second
  };
  std::vector<Level> levels;  // from min_level to the last the limits allow
  double paths_per_second = 0;
};

struct EffectPlan {
  std::vector<EffectDecision> effects;  // rough, volume, specular, second_order, spectral, grid_4d, symmetry
  double second_order_tolerance = 0.01;  // tau_2 (see the file comment)
  bool second_order_piloted = false;     // the pilot estimate ran
  double pilot_seconds = 0;              // its wall time
  double second_order_pilot_resolution = 0;  // max over cells of the pilot's se / r1 (estimate_second_order_size)
  std::string policy = "requested";      // accuracy.effects: "requested" or "auto"
  // The second-order decision came from the shipped size table (plan/second_order_size_table.h), not a pilot.
  bool second_order_from_table = false;
  // With a grid and second order on (or left to the planner): its size and cost over the grid.
  std::optional<GridSecondOrderPlan> grid_second_order;

  // The decision of an effect; throws std::out_of_range for an unknown name.
  const EffectDecision& at(std::string_view name) const;
  bool enabled(std::string_view name) const { return at(name).enabled; }
  // Names of the effects that are off, in plan order.
  std::vector<std::string> skipped() const;
};

struct PlanOptions {
  // Run the second-order pilot even when the decision does not depend on it (to record the estimate). The job
  // turns this off when second order is neither requested nor decided by the planner, so that a first-order
  // r-table does not pay for the pilot; `roadbrdf plan` leaves it on.
  bool pilot_always = true;
  // Run the pilot when the scene's choice of second order is explicit (only to record the estimate). Off for jobs
  // that estimate second order themselves at once (the plane cut).
  bool pilot_explicit = true;
  long pilot_paths = 1024;       // per cell (the cost is mostly per cell: ~0.1 ms each, then 5e6 paths/s per core)
  double pilot_se_margin = 1.0;  // standard errors added to each cell's estimate
  bool force_4d = false;   // the grid command's --4d
  int threads = 0;         // <= 0: the scene's threads, else OpenMP's default
  // The processes that share the pilots' walks (parallel/ranks.h; collective then; null: this one alone).
  const RankGroup* ranks = nullptr;
};

// The plan of a scene. rho_surf (optional) is the scene's table, reused by the pilot; without it the pilot builds
// one at tolerance 1e-4 (enough for a size estimate).
EffectPlan plan_effects(const Scene& scene, const PlanOptions& options = {}, const RhoSurfTable* rho_surf = nullptr);

// The planner's second-order size estimate alone (see the file comment), max over the cells of the r-tables at
// the given observation angles; NaN if the slopes have no walk. se_margin multiplies the standard errors.
double estimate_second_order_size(const Scene& scene, const RhoSurfTable& rho_surf,
                                  const std::vector<double>& observation_angles_deg, long paths_per_cell,
                                  int threads, double se_margin = 1.0, double* resolution = nullptr,
                                  const RankGroup* ranks = nullptr);
// resolution (optional) receives max over cells of se_c / r1_c: what the pilot can resolve. Deciding that a term
// is below tau_2 needs a resolution below tau_2, i.e. about the paths of the real estimate at target tau_2; when
// the pilot is coarser the estimate leans high and the planner keeps second order (the safe side).

// The smallest angular distance (deg) between the mirror direction of the observer at elevation alpha_deg and
// the light directions of the 580 standard r-table cells (0 if a cell is exactly the mirror direction); the
// cell index (row-major) in *cell if given.
double rtable_mirror_distance_deg(double alpha_deg, int* cell = nullptr);

// What the grids exploit (read from grids/brdf_grid.cpp, brdf_grid4d.cpp, rtable.cpp and integrate/rho_surf.cpp).
std::string symmetry_description(const Scene& scene, bool grid_4d);

// The plan as JSON: {"policy", "second_order_tolerance", "pilot_seconds", "effects": [{name, enabled, reason,
// bound (null if NaN), bound_kind, user_choice}]}.
nlohmann::json plan_to_json(const EffectPlan& plan);

}  // namespace rb
