#include "plan/effect_plan.h"

#include "parallel/shared_map.h"

#include <algorithm>
#include <chrono>
#include <fmt/format.h>
#include <omp.h>
#include <stdexcept>

#include "grids/brdf_grid.h"
#include "grids/brdf_grid4d.h"
#include "grids/rtable.h"
#include "grids/second_order.h"
#include "grids/second_order_field.h"
#include "parallel/stopwatch.h"
#include "plan/second_order_size_table.h"
#include "model/standard_grid.h"
#include "model/geometry.h"
#include "scatter/random_walk.h"
#include "parallel/threads.h"

namespace rb {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Streams of the pilot: far from those of the real estimate (r-table cells < 2^37, rho_surf 2^62 + k, grids
// 2^61 + c), so the pilot neither reuses nor predicts the paths of the run it plans.
constexpr std::uint64_t kPilotStreamBase = std::uint64_t{1} << 60;
constexpr std::uint64_t kPilotSeedSalt = 0x5049'4C4F'5421ull;  // "PILOT!"

EffectDecision decision(const char* name, bool enabled, std::string reason, double bound = kNaN,
                        std::string bound_kind = {}) {
  EffectDecision d;
  d.name = name;
  d.enabled = enabled;
  d.reason = std::move(reason);
  d.bound = bound;
  d.bound_kind = std::move(bound_kind);
  return d;
}

// Largest |r(beta) - r(-beta)| of the rough term over the cells, relative to the largest r of the table: how far
// the beta in [0, 180] half of the r-table is from the whole for anisotropic slopes (0 for isotropic ones).
double rtable_mirror_asymmetry(const EmbrechtsModel& model, const std::vector<double>& angles_deg) {
  double worst = 0.0;
  for (double a : angles_deg) {
    const Vec3 w_o = road_observer_direction(deg_to_rad(a));
    double max_r = 0.0, max_diff = 0.0;
    for (double t : kStandardTanGamma)
      for (double b : kStandardBetaDeg) {
        const double beta = deg_to_rad(b);
        const Vec3 plus = road_light_direction_tan(t, beta), minus = road_light_direction_tan(t, -beta);
        const double c3 = plus.z * plus.z * plus.z;
        const double rp = model.rough(plus, w_o) * c3, rm = model.rough(minus, w_o) * c3;
        max_r = std::max({max_r, rp, rm});
        max_diff = std::max(max_diff, std::abs(rp - rm));
      }
    if (max_r > 0.0) worst = std::max(worst, max_diff / max_r);
  }
  return worst;
}
}  // namespace

const EffectDecision& EffectPlan::at(std::string_view name) const {
  for (const EffectDecision& d : effects)
    if (d.name == name) return d;
  throw std::out_of_range("effect plan: no effect '" + std::string(name) + "'");
}

std::vector<std::string> EffectPlan::skipped() const {
  std::vector<std::string> out;
  for (const EffectDecision& d : effects)
    if (!d.enabled) out.push_back(d.name);
  return out;
}

double rtable_mirror_distance_deg(double alpha_deg, int* cell) {
  // The light direction whose mirror image is the observer w_o = (-cos a, 0, sin a): w_m = (cos a, 0, sin a),
  // i.e. beta = 0 and gamma = 90 deg - alpha (docs/conventions.md, road-lighting geometry).
  const double a = deg_to_rad(alpha_deg);
  const Vec3 w_m{std::cos(a), 0.0, std::sin(a)};
  double best = 1e300;
  int best_cell = -1;
  for (size_t i = 0; i < kStandardTanCount; ++i)
    for (size_t j = 0; j < kStandardBetaCount; ++j) {
      const Vec3 w_i = road_light_direction_tan(kStandardTanGamma[i], deg_to_rad(kStandardBetaDeg[j]));
      // The angle from |cross| and dot (atan2): accurate for small angles, where acos(dot) is not.
      const double d = std::atan2(length(cross(w_i, w_m)), dot(w_i, w_m));
      if (d < best) {
        best = d;
        best_cell = static_cast<int>(i * kStandardBetaCount + j);
      }
    }
  if (cell) *cell = best_cell;
  return rad_to_deg(best);
}

double estimate_second_order_size(const Scene& scene, const RhoSurfTable& rho_surf,
                                  const std::vector<double>& observation_angles_deg, long paths_per_cell,
                                  int threads, double se_margin, double* resolution, const RankGroup* ranks) {
  if (resolution) *resolution = 0.0;
  const auto model = make_model(scene);
  const double amplitude = model->rough_amplitude();
  if (amplitude == 0.0) return 0.0;
  const WalkSurface surface = walk_surface_of(*model);
  const int nthreads = resolve_threads(threads);
  const std::uint64_t seed = scene.seed ^ kPilotSeedSalt;
  const bool volume = scene.surface.alpha_v > 0.0;
  // The rho_surf correction, coarse: 7 nodes (15 deg apart) of 4096 paths, plus the margin on its error.
  SecondOrderAlbedoCurve curve;
  double curve_margin = 0.0;
  if (volume) {
    curve = SecondOrderAlbedoCurve(*model, seed, 7, 4096, nthreads, ranks);
    curve_margin = se_margin * curve.max_std_error();
  }
  const int n = static_cast<int>(kStandardTanCount * kStandardBetaCount);
  double worst = 0.0;
  for (double alpha_deg : observation_angles_deg) {
    const double alpha = deg_to_rad(alpha_deg);
    const Vec3 w_o = road_observer_direction(alpha);
    const double theta_o = 0.5 * kPi - alpha;
    const double rho_o = volume ? rho_surf(theta_o) : 0.0;
    const double c_o = volume ? curve(theta_o) + curve_margin : 0.0;
    std::vector<double> cells(2 * static_cast<std::size_t>(n));  // (size, resolution) per cell
    shared_map(ranks, n, 2, nthreads, cells.data(), [&](long cl, double* out) {
      const int c = static_cast<int>(cl);
      const size_t i = static_cast<size_t>(c) / kStandardBetaCount, j = static_cast<size_t>(c) % kStandardBetaCount;
      const double t = kStandardTanGamma[i], beta = deg_to_rad(kStandardBetaDeg[j]);
      const RCell first = rtable_cell(*model, rho_surf, alpha, t, beta);
      const Vec3 w_i = road_light_direction_tan(t, beta);
      const double cos3 = w_i.z * w_i.z * w_i.z;
      const CounterRng stream(seed, kPilotStreamBase + second_order_stream(alpha_deg, c));
      const OrderEstimate e = estimate_orders(surface, w_i, w_o, 2, stream, paths_per_cell, WalkOptions{false});
      const double r2 = amplitude * e.mean[1] * cos3, se = amplitude * e.std_error[1] * cos3;
      double dv = 0.0;
      if (volume) {
        // Volume term with rho + A a_2 at both directions instead of rho (grids/second_order.h).
        const double gamma = std::atan(t);
        const double rho_i = rho_surf(gamma), c_i = curve(gamma) + curve_margin;
        const double ratio = std::max(0.0, 1.0 - rho_i - c_i) * std::max(0.0, 1.0 - rho_o - c_o) /
                             ((1.0 - rho_i) * (1.0 - rho_o));
        dv = first.volume * std::abs(1.0 - ratio);
      }
      const double change = std::abs(r2) + se_margin * se + dv;
      const double r1 = first.total();
      out[0] = r1 > 0.0 ? change / r1 : (change > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
      out[1] = r1 > 0.0 ? se / r1 : 0.0;
    });
    for (std::size_t c = 0; c < static_cast<std::size_t>(n); ++c) {
      worst = std::max(worst, cells[2 * c]);
      if (resolution) *resolution = std::max(*resolution, cells[2 * c + 1]);
    }
  }
  return worst;
}

std::string symmetry_description(const Scene& scene, bool grid_4d) {
  const bool iso = !scene.slopes || scene.slopes->is_isotropic();
  std::string s =
      "r-table: each of the 580 cells once; beta in [0, 180] only (the CIE table's mirror symmetry about the plane "
      "of observation, exact for isotropic slopes); rho_surf once per tan(gamma) row and once at the observer. ";
  s += iso ? "rho_surf: slope azimuth over [0, pi] doubled (symmetry about the plane of incidence). "
           : "rho_surf: a 2D table over the incidence azimuth in [0, pi) (period pi: central symmetry of the slopes). ";
  if (scene.brdf && !grid_4d)
    s += "3D grid: isotropy (q depends on phi_o - phi_i only: 3 angles, not 4); phi in [0, 180] (mirror symmetry "
         "about the plane of incidence); the volume term stored as two 1D factors (separable); masking once per "
         "(theta_i, theta_o) row; reciprocity not used (every row is computed).";
  if (scene.brdf && grid_4d)
    s += "4D grid: central symmetry of the slopes (the lobe of phi_i + 180 is the lobe of phi_i turned by 180 deg, "
         "when the phi axis is half-turn symmetric); rho_surf on the axes reduced by the half turn and, for the "
         "anisotropic Gaussian, by its mirror planes; not used: reciprocity, mirror planes for the lobes.";
  return s;
}

namespace {

// What every decision of the plan needs to know of the scene.
struct PlanContext {
  const Scene& scene;
  const PlanOptions& options;
  std::shared_ptr<EmbrechtsModel> model;
  std::vector<double> angles;  // the r-tables' observation angles
  bool grid = false, four_d = false;
  int threads = 0;
};

// rough, volume: their amplitudes.
void decide_amplitudes(const PlanContext& c, EffectPlan& plan) {
  const double amplitude = c.model->rough_amplitude();
  plan.effects.push_back(
      amplitude > 0.0
          ? decision("rough", true, fmt::format("rough amplitude alpha_sc/alpha_sc_ref = {:.4g} > 0", amplitude))
          : decision("rough", false, "alpha_sc = 0: the rough term is exactly zero", 0.0,
                     "amplitude alpha_sc/alpha_sc_ref"));
  const double alpha_v = c.scene.surface.alpha_v;
  plan.effects.push_back(alpha_v > 0.0 ? decision("volume", true, fmt::format("alpha_v = {:.4g} > 0", alpha_v))
                                       : decision("volume", false, "alpha_v = 0: the volume term is exactly zero", 0.0,
                                                  "amplitude alpha_v"));
}

// specular: does any output cell see the mirror direction?
void decide_specular(const PlanContext& c, EffectPlan& plan) {
  const char* kind = "angular distance (deg) from the nearest output cell (r-table or grid) to the mirror direction";
  if (!(c.scene.surface.alpha_s > 0.0)) {
    plan.effects.push_back(decision("specular", false, "alpha_s = 0: no coherent lobe", 0.0, "amplitude alpha_s"));
    return;
  }
  if (c.grid) {
    plan.effects.push_back(decision(
        "specular", true,
        fmt::format("the {} grid contains theta_o = theta_i, phi = 0 for every theta_i: the lobe is stored as its "
                    "albedo alpha_s rho_s(theta_i)",
                    c.four_d ? "4D" : "3D"),
        0.0, kind));
    return;
  }
  double nearest = 1e300, nearest_alpha = 0.0;
  int cell = -1;
  for (double a : c.angles) {
    int k = -1;
    const double d = rtable_mirror_distance_deg(a, &k);
    if (d < nearest) nearest = d, cell = k, nearest_alpha = a;
  }
  if (nearest < 1e-9) {
    const size_t i = static_cast<size_t>(cell) / kStandardBetaCount;
    plan.effects.push_back(decision(
        "specular", true,
        fmt::format("the cell tan(gamma) = {}, beta = 0 at alpha = {} deg is the mirror direction: it holds the "
                    "Dirac lobe of albedo alpha_s rho_s = {:.4g}, which no finite r can represent; r there keeps "
                    "the finite terms and the lobe is this record",
                    kStandardTanGamma[i], nearest_alpha, c.model->specular_albedo(std::sin(deg_to_rad(nearest_alpha)))),
        nearest, kind));
  } else {
    plan.effects.push_back(decision(
        "specular", false,
        fmt::format("the lobe is a Dirac at beta = 0, tan(gamma) = cot(alpha); no r-table cell is that direction "
                    "(tan(gamma) <= 12, i.e. gamma <= 85.24 deg); nearest cell {:.3g} deg away (alpha = {} deg); "
                    "its albedo still enters rho_surf",
                    nearest, nearest_alpha),
        nearest, kind));
  }
}

// The pilot's estimate of second order's size (file comment), with its resolution and time in the plan.
double pilot_estimate(const PlanContext& c, const RhoSurfTable* rho_surf, EffectPlan& plan) {
  const auto t0 = std::chrono::steady_clock::now();
  RhoSurfTable own;
  const RhoSurfTable* rho = rho_surf;
  if (!rho) {
    own = RhoSurfTable(*c.model, std::max(c.scene.tolerance, 1e-4), c.threads, c.options.ranks);
    rho = &own;
  }
  const double size = estimate_second_order_size(c.scene, *rho, c.angles, c.options.pilot_paths, c.threads,
                                                 c.options.pilot_se_margin, &plan.second_order_pilot_resolution,
                                                 c.options.ranks);
  plan.second_order_piloted = true;
  plan.pilot_seconds = seconds_since(t0);
  return size;
}

// Second order over the grid: the field's level-0 pilot (its size and the paths a node needs) and the cost of
// each level the field may reach (grids/second_order_field.h).
GridSecondOrderPlan plan_grid_second_order(const PlanContext& c, const RhoSurfTable* rho_surf) {
  const Scene& scene = c.scene;
  const SecondOrderSettings& so = scene.second_order;
  GridSecondOrderPlan g;
  g.four_d = c.four_d;
  const BrdfRequest& b = *scene.brdf;
  const double theta_step = b.theta_step(c.four_d), phi_step = b.phi_step(c.four_d);
  // The grid's largest polar angle, as the grid's own axes have it.
  if (c.four_d) {
    g.theta_max_deg = uniform_axes_4d(theta_step, phi_step).theta_deg.back();
  } else {
    const AngularAxes a = uniform_isotropic_axes(theta_step, phi_step);
    g.theta_max_deg = std::max(a.theta_i_deg.back(), a.theta_o_deg.back());
  }
  RhoSurfTable own;
  const RhoSurfTable* rho = rho_surf;
  const bool volume = scene.surface.alpha_v > 0.0;
  if (volume && !rho) {
    own = RhoSurfTable(*c.model, std::max(scene.tolerance, 1e-4), c.threads, c.options.ranks);
    rho = &own;
  }
  const EmbrechtsModel& model = *c.model;
  const FirstOrderFn first = [&](Vec3 w_i, Vec3 w_o) {
    return model.rough(w_i, w_o) + (volume ? model.volume(w_i, w_o, rho->at(w_i), rho->at(w_o)) : 0.0);
  };
  g.pilot = pilot_second_order_field(model, first, scene.seed ^ kPilotSeedSalt, g.theta_max_deg, c.options.pilot_paths,
                                     c.threads, c.options.ranks);
  g.paths_per_second = g.pilot.seconds > 0.0 ? static_cast<double>(g.pilot.total_paths) / g.pilot.seconds : 0.0;
  const bool iso = model.slopes().is_isotropic();
  const SecondOrderFieldLimits limits = second_order_field_limits(g.theta_max_deg, theta_step, phi_step, iso);
  const double wanted = g.pilot.paths_for_unit_relative / (so.relative * so.relative);
  const double per_node =
      std::clamp(wanted, static_cast<double>(so.field_min_paths), static_cast<double>(so.max_paths));
  for (int level = limits.min_level; level <= limits.max_level; ++level) {
    GridSecondOrderPlan::Level L;
    L.level = level;
    L.nodes = second_order_field_axes(level, g.theta_max_deg, iso).nodes();
    L.distinct_nodes = second_order_field_distinct_nodes(level, g.theta_max_deg, model.slopes());
    L.paths_per_node = per_node;
    L.seconds = g.paths_per_second > 0.0 ? static_cast<double>(L.distinct_nodes) * per_node / g.paths_per_second : 0.0;
    g.levels.push_back(L);
    if (L.distinct_nodes * (iso ? 8 : 16) > limits.max_estimated_nodes) break;
  }
  return g;
}

// second order: the user's explicit choice, the planner's (from the pilot's estimate), or off.
void decide_second_order(const PlanContext& c, const RhoSurfTable* rho_surf, EffectPlan& plan) {
  const Scene& scene = c.scene;
  const SecondOrderSettings& so = scene.second_order;
  plan.second_order_tolerance = so.relative;
  const double tau = so.relative;
  const char* kind = "estimated max over r-table cells of (|r_2| + se + |change of volume term|) / r_1 (pilot walk)";
  EffectDecision d = decision("second_order", false, "", kNaN, kind);
  if (c.model->rough_amplitude() == 0.0) {
    d.reason = "no rough facets (alpha_sc = 0): no inter-facet paths";
    d.bound = 0.0;
    d.enabled = d.user_choice = so.enabled && scene.second_order_explicit;
    plan.effects.push_back(d);
    return;
  }
  const bool planner_decides = !scene.second_order_explicit && (so.enabled || scene.auto_effects);
  // The planner's own decision reads the shipped table where it covers the scene (microseconds); the pilot runs
  // elsewhere, or when only asked to record the estimate.
  const std::optional<SecondOrderSizeLookup> table =
      planner_decides ? SecondOrderSizeTable::shipped().lookup(scene) : std::nullopt;
  if (table) {
    d.bound = table->bound();
    plan.second_order_from_table = true;
    d.bound_kind = fmt::format("{} (from the shipped table tables/second-order-size.csv: {:.3g} interpolated + "
                               "{:.3g} its measured interpolation error)",
                               kind, table->size, table->interpolation_error);
  } else if (planner_decides || c.options.pilot_always || (so.enabled && c.options.pilot_explicit)) {
    d.bound = pilot_estimate(c, rho_surf, plan);
  }
  // A grid: second order's size over the grid too (its field's pilot), when it is on or left to the planner.
  if (c.grid && (so.enabled || scene.auto_effects) && (planner_decides || c.options.pilot_always)) {
    plan.grid_second_order = plan_grid_second_order(c, rho_surf);
    if (planner_decides && !(d.bound >= plan.grid_second_order->pilot.size)) {
      d.bound = plan.grid_second_order->pilot.size;
      d.bound_kind = "estimated max over the grid's level-0 field nodes of (A q_2 + se) / q_1 (pilot walk)";
    }
  }
  const bool large = d.bound > tau;  // false for NaN
  if (scene.second_order_explicit) {
    d.enabled = so.enabled;
    d.user_choice = true;
    d.reason = fmt::format("{} explicitly (accuracy.second_order.enabled or --second-order); estimated size {:.3g} "
                           "{} tau_2 = {:.3g}",
                           so.enabled ? "requested" : "switched off", d.bound, large ? ">" : "<=", tau);
  } else if (planner_decides) {
    d.enabled = large;
    const double resolution = plan.second_order_pilot_resolution;
    d.reason = large ? fmt::format("estimated size {:.3g} exceeds tau_2 = accuracy.second_order.relative = {:.3g}{}",
                                   d.bound, tau,
                                   resolution > tau ? fmt::format(" (the pilot resolves only {:.3g}: kept on the safe "
                                                                  "side)", resolution)
                                                    : std::string())
                     : fmt::format("estimated size {:.3g} is below tau_2 = accuracy.second_order.relative = {:.3g}: "
                                   "skipped",
                                   d.bound, tau);
  } else {
    d.reason = "not requested (no accuracy.second_order; accuracy.effects = requested): the paper's first-order model";
    if (large)
      d.reason += fmt::format("; its estimated size {:.3g} exceeds {:.3g}: set accuracy.effects = \"auto\" or "
                              "accuracy.second_order to include it",
                              d.bound, tau);
    else if (std::isnan(d.bound))
      d.bound_kind += " (not estimated: the pilot runs only when second order is requested)";
  }
  if (d.enabled && so.brdf && c.grid) d.reason += "; also added to the grid (accuracy.second_order.brdf)";
  plan.effects.push_back(d);
}

// spectral (scene/scene.h): an n or k spectrum runs the model per wavelength; an alpha_v spectrum alone is exact
// through its photometric average unless spectral output is asked for.
void decide_spectral(const PlanContext& c, EffectPlan& plan) {
  const Scene& scene = c.scene;
  if (!scene_is_spectral(scene)) {
    plan.effects.push_back(decision("spectral", false, "alpha_v, n and k are numbers: nothing depends on wavelength",
                                    0.0, "exact (no spectral input)"));
  } else if (scene_has_spectral_index(scene)) {
    plan.effects.push_back(decision("spectral", true, "surface.n or surface.k is a spectrum: the model is evaluated "
                                                      "per wavelength and weighted by S V (plan/spectral_job.h)"));
  } else if (wants_spectral_rtable(scene) || wants_spectral_brdf(scene)) {
    plan.effects.push_back(decision("spectral", true, "spectral output requested with a spectral alpha_v: the volume "
                                                      "term per wavelength of the spectrum"));
  } else {
    plan.effects.push_back(decision(
        "spectral", false,
        fmt::format("the alpha_v spectrum is reduced to its photometric average alpha_v,eff = {:.4g} for the scene's "
                    "light source; exact for photometric results (the volume term is linear in alpha_v); no "
                    "spectral output requested",
                    scene.surface.alpha_v),
        0.0, "exact reduction (error 0)"));
  }
}

void decide_grid_4d(const PlanContext& c, EffectPlan& plan) {
  if (!c.grid) {
    plan.effects.push_back(decision("grid_4d", false, "no BRDF grid requested (outputs.brdf)", kNaN, "not applicable"));
  } else if (c.four_d) {
    plan.effects.push_back(decision("grid_4d", true,
                                    needs_4d_grid(c.scene) ? "anisotropic slopes: q depends on both azimuths"
                                                           : "forced (--4d) although the slopes are isotropic"));
  } else {
    plan.effects.push_back(decision("grid_4d", false,
                                    "isotropic slopes: q depends on phi_o - phi_i only, the 3D grid is exact", 0.0,
                                    "exact (isotropy)"));
  }
}

// symmetry: a record of what the computation exploits, with what the r-table's half leaves out for anisotropic
// slopes.
void decide_symmetry(const PlanContext& c, EffectPlan& plan) {
  EffectDecision d = decision("symmetry", true, symmetry_description(c.scene, c.four_d), 0.0,
                              "exact symmetries (error 0)");
  if (c.scene.slopes && !c.scene.slopes->is_isotropic()) {
    d.bound = rtable_mirror_asymmetry(*c.model, c.angles);
    d.bound_kind = "max over cells |r(beta) - r(-beta)| / max r of the rough term: what the r-table's beta >= 0 "
                   "half leaves out for these anisotropic slopes";
  }
  plan.effects.push_back(d);
}

}  // namespace

EffectPlan plan_effects(const Scene& scene, const PlanOptions& options, const RhoSurfTable* rho_surf) {
  const bool grid = scene.brdf.has_value();
  const PlanContext c{scene,
                      options,
                      make_model(scene),
                      rtable_angles(scene),
                      grid,
                      grid && (options.force_4d || needs_4d_grid(scene)),
                      options.threads > 0 ? options.threads : (scene.threads > 0 ? scene.threads : 0)};
  EffectPlan plan;
  plan.policy = scene.auto_effects ? "auto" : "requested";
  decide_amplitudes(c, plan);
  decide_specular(c, plan);
  decide_second_order(c, rho_surf, plan);
  decide_spectral(c, plan);
  decide_grid_4d(c, plan);
  decide_symmetry(c, plan);
  return plan;
}

nlohmann::json plan_to_json(const EffectPlan& plan) {
  nlohmann::json effects = nlohmann::json::array();
  for (const EffectDecision& d : plan.effects) {
    nlohmann::json e = {{"name", d.name},
                        {"enabled", d.enabled},
                        {"reason", d.reason},
                        {"bound_kind", d.bound_kind},
                        {"user_choice", d.user_choice}};
    if (std::isfinite(d.bound))
      e["bound"] = d.bound;
    else
      e["bound"] = nullptr;
    effects.push_back(e);
  }
  nlohmann::json out = {{"policy", plan.policy},
                        {"second_order_tolerance", plan.second_order_tolerance},
                        {"second_order_piloted", plan.second_order_piloted},
                        {"second_order_from_table", plan.second_order_from_table},
                        {"pilot_seconds", plan.pilot_seconds},
                        {"second_order_pilot_resolution", plan.second_order_pilot_resolution},
                        {"effects", effects}};
  if (const auto& g = plan.grid_second_order) {
    nlohmann::json levels = nlohmann::json::array();
    for (const auto& L : g->levels)
      levels.push_back({{"level", L.level}, {"nodes", L.nodes}, {"distinct_nodes", L.distinct_nodes},
                        {"paths_per_node", L.paths_per_node}, {"estimated_seconds", L.seconds}});
    out["grid_second_order"] = {{"grid", g->four_d ? "4d" : "3d"},
                                {"theta_max_deg", g->theta_max_deg},
                                {"estimated_size", g->pilot.size},
                                {"pilot_resolution", g->pilot.resolution},
                                {"pilot_nodes", g->pilot.nodes},
                                {"pilot_seconds", g->pilot.seconds},
                                {"paths_per_second", g->paths_per_second},
                                {"levels", levels}};
  }
  return out;
}

}  // namespace rb
