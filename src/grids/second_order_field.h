#pragma once
// The second-order term of a BRDF grid, estimated on a coarse angular grid of its own and interpolated to the grid's
// cells. The term is smooth in angle; per-cell estimates on a fine grid would pay thousands of paths for values a
// multilinear interpolant of far fewer nodes gives within the target.
//
// Levels L = 0, 1, ... halve the steps: theta over [0, theta_max] in 4 * 2^L steps, and either phi over [0, 360) in
// 8 * 2^L steps for both directions (4D), or, for isotropic slopes, the azimuth of w_o from the mirror direction of
// w_i over [0, 180] in 4 * 2^L steps (3D). A level's nodes are estimated one by one, each to the grid's target
// max(absolute, relative * q1) with q1 the first-order value at the node. Level L + 1 is accepted when level L,
// interpolated at the nodes of L + 1, agrees with them within the target beyond 2 standard errors of the difference
// (at 99 % of the nodes): the measured error of level L then bounds that of L + 1 (docs/second-order.md, "Grids").
// Nodes that are images of each other under reciprocity (w_i <-> w_o) or the slopes' symmetries (central
// symmetry, a mirror plane that maps the level onto itself, isotropy; a normal direction's azimuth) are
// estimated once. Every node has its own
// counter-based stream: the field is bit-identical for any thread count. Values are A q_2 in sr^-1, before the
// energy guard (grids/second_order.h).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "grids/second_order.h"
#include "model/embrechts.h"

namespace rb {

struct SecondOrderFieldAxes {
  int level = 0;
  bool isotropic = true;
  std::vector<double> theta_deg;  // [0, theta_max], both directions
  std::vector<double> phi_deg;    // 4D: [0, 360), both directions; isotropic: azimuth from the mirror, [0, 180]
  std::size_t nodes() const;
  // Row-major node index: 4D ((ti * np + pi) * nt + to) * np + po; isotropic (ti * nt + to) * np + p.
  std::size_t index(std::size_t ti, std::size_t pi, std::size_t to, std::size_t po) const;
};
SecondOrderFieldAxes second_order_field_axes(int level, double theta_max_deg, bool isotropic);

// Where the field stops refining: at `max_level`, or before a level of more than `max_estimated_nodes` distinct
// nodes. min_level >= 1 (a level is accepted only against the one below it).
struct SecondOrderFieldLimits {
  double theta_max_deg = 90.0;
  int min_level = 1, max_level = 3;
  std::size_t max_estimated_nodes = 200000;
};

// The limits for a grid with the given fine steps: no level finer than the grid itself, none of more than
// max_nodes nodes (memory and time stay bounded whatever the steps).
SecondOrderFieldLimits second_order_field_limits(double theta_max_deg, double theta_step_deg, double phi_step_deg,
                                                 bool isotropic, std::size_t max_nodes = 300000);
// The checkpoint tables of a field within `limits`: (table id kBrdfFieldTable - level, nodes of that level).
std::vector<std::pair<int, long>> second_order_field_tables(const SecondOrderFieldLimits& limits, bool isotropic);

// The first-order value q1 (sr^-1) of a pair of directions: the reference of the relative target.
using FirstOrderFn = std::function<double(Vec3 w_i, Vec3 w_o)>;

struct SecondOrderFieldReport {
  int level = 0;                   // the accepted level
  std::size_t nodes = 0;           // of that level
  std::size_t estimated_nodes = 0; // distinct nodes estimated over all levels
  long total_paths = 0;
  int nodes_at_budget = 0;         // at the accepted level
  double worst_std_error_to_target = 0;  // max over the accepted level's estimated nodes of se / target (<= 1: met)
  // Interpolation error of the level below the accepted one, measured against it, in units of the target: the
  // 99th percentile and the maximum over the new nodes of max(0, |difference| - 2 se) / target.
  double interpolation_error_p99 = 0, interpolation_error_max = 0;
  bool converged = false;          // the p99 was <= 1 (else the limits stopped the refinement)
  double seconds = 0;
};

class SecondOrderField {
 public:
  SecondOrderField() = default;

  // The value of the field at an incidence direction, as a function of the outgoing one: the incidence is
  // interpolated once here, so that each outgoing direction costs one bilinear interpolation.
  class Slice {
   public:
    struct Value {
      double value = 0, std_error = 0;
    };
    // The nodes' values and standard errors on `axes` (kept by reference) at incidence (theta_i, phi_i), degrees.
    Slice(const SecondOrderFieldAxes& axes, const std::vector<double>& value, const std::vector<double>& std_error,
          double theta_i_deg, double phi_i_deg);
    // theta_o in [0, theta_max] (clamped), phi_o any azimuth in degrees (surface frame). The standard error is that
    // of the interpolant of independent node estimates.
    Value at(double theta_o_deg, double phi_o_deg) const;

   private:
    const SecondOrderFieldAxes* axes_;
    double mirror_phi_deg_;                 // isotropic: azimuth of the mirror direction of w_i
    std::vector<double> value_, variance_;  // (nt, np) over the outgoing nodes
  };
  Slice slice(double theta_i_deg, double phi_i_deg) const {
    return Slice(axes_, value_, std_error_, theta_i_deg, phi_i_deg);
  }

  const SecondOrderFieldAxes& axes() const { return axes_; }
  const std::vector<double>& values() const { return value_; }      // every node of the accepted level
  const std::vector<double>& std_errors() const { return std_error_; }
  const SecondOrderFieldReport& report() const { return report_; }

 private:
  friend SecondOrderField estimate_second_order_field(const EmbrechtsModel&, const FirstOrderFn&,
                                                      const SecondOrderSettings&, const SecondOrderFieldLimits&,
                                                      int, const SecondOrderCheckpoint&);
  SecondOrderFieldAxes axes_;
  std::vector<double> value_, std_error_;
  SecondOrderFieldReport report_;
};

// Estimates the field of a model's second order (isotropic slopes: the 3D form). Checkpoint: each level's nodes
// are table checkpoint.table - level of the store (kBrdfFieldTable - level for the jobs). threads <= 0: OpenMP's
// default.
SecondOrderField estimate_second_order_field(const EmbrechtsModel& model, const FirstOrderFn& first_order,
                                             const SecondOrderSettings& settings, const SecondOrderFieldLimits& limits,
                                             int threads, const SecondOrderCheckpoint& checkpoint = {});
inline constexpr int kBrdfFieldTable = -16;  // level L is table -16 - L

// What estimating a level costs: its distinct nodes after the symmetries.
std::size_t second_order_field_distinct_nodes(int level, double theta_max_deg, const SlopeDistribution& slopes);

// A cheap look at a field before it is estimated (the planner's): every distinct level-0 node with `paths` paths
// (streams of the seed apart from the field's own).
struct SecondOrderFieldPilot {
  double size = 0;        // max over the nodes of (A q_2 + se) / q1: the term's size relative to the first order
  double resolution = 0;  // max over the nodes of se / q1 (what `paths` resolves)
  // Mean over the nodes of paths (se / q1)^2: a node needs about this / relative^2 paths for a relative target.
  double paths_for_unit_relative = 0;
  std::size_t nodes = 0;
  long total_paths = 0;
  double seconds = 0;
};
SecondOrderFieldPilot pilot_second_order_field(const EmbrechtsModel& model, const FirstOrderFn& first_order,
                                               std::uint64_t seed, double theta_max_deg, long paths, int threads,
                                               const RankGroup* ranks = nullptr);

}  // namespace rb
