#pragma once
// The second-order term of the product: per-cell estimates A q_2 of Smith's microsurface random walk
// (scatter/random_walk.h) added to the first-order r-table or BRDF grid under error control, and the matching
// correction rho_surf + A a_2 in the volume term of eq. (1) (A = alpha_sc / alpha_sc_ref, the amplitude of eq. (5)).
// The first order keeps eq. (4). Every cell has its own counter-based stream, so a table is bit-identical for any
// thread count and any order of the cells. What is added and why: docs/second-order.md.
#include <atomic>
#include <cstdint>
#include <optional>
#include <vector>

#include "grids/brdf_grid.h"
#include "grids/rtable.h"
#include "grids/second_order_terms.h"
#include "integrate/rho_surf.h"
#include "model/embrechts.h"
#include "scatter/random_walk.h"

#include "parallel/ranks.h"

namespace rb {

// The walk's microsurface for a model: the model's slope distribution (any) and refractive index.
WalkSurface walk_surface_of(const EmbrechtsModel& model);

// The stream label of cell `cell` (row-major index, < 2^10) of the r-table at observation angle alpha_deg:
// unique per (angle to 1e-6 deg, cell), and independent of which other angles a job computes.
std::uint64_t second_order_stream(double alpha_deg, int cell);

// A a_2(theta, phi): the rho_surf correction of order 2, tabulated at n nodes theta_k = k 90/(n-1) deg and, for
// slopes that are not isotropic, at kAzimuths azimuths phi_j = j 180/kAzimuths deg (a_2 is centrally symmetric
// because the slope density is: a_2(phi + 180) = a_2(phi)); linear in theta, periodic-linear in phi.
class SecondOrderAlbedoCurve {
 public:
  static constexpr int kAzimuths = 8;
  SecondOrderAlbedoCurve() = default;  // zero everywhere
  // Estimates a_2 at the nodes with `paths` paths each (streams 2^62 + 2^20 j + k of the seed), nodes in parallel.
  // threads <= 0: OpenMP's default. nodes >= 2. `ranks` share the nodes (collective; null: this process alone).
  SecondOrderAlbedoCurve(const EmbrechtsModel& model, std::uint64_t seed, int nodes, long paths, int threads,
                         const RankGroup* ranks = nullptr);

  // A a_2 at polar angle theta (radians, clamped to [0, pi/2]) and azimuth phi (radians; ignored for isotropic
  // slopes); 0 for a default-constructed curve.
  double operator()(double theta, double phi = 0.0) const;
  double max_std_error() const;  // largest standard error of A a_2 over the nodes
  int azimuths() const { return n_phi_; }  // 1 for isotropic slopes
  const std::vector<double>& theta_deg() const { return theta_deg_; }
  // [j * n_theta + k]: azimuth j, theta k.
  const std::vector<double>& values() const { return value_; }
  const std::vector<double>& std_errors() const { return std_error_; }

 private:
  double along_theta(int j, double theta) const;
  int n_phi_ = 1;
  std::vector<double> theta_deg_, value_, std_error_;
};

// Energy that adds up (docs/second-order.md, "Energy"). The walk's order 2 is added to the first order of eq. (4),
// which is not the walk's own order 1: for strong reflectors at grazing incidence the two together can exceed the
// incident energy (by up to 3 %). The term of a pair is therefore g(theta_i) g(theta_o) A q_2, with
//   g(theta) = min(1, (1 - rho_surf(theta)) / (A a_2(theta))),
// and the volume term sees reflected(theta) = rho_surf + g A a_2 <= 1. The directional albedo of all terms is then
// at most 1 up to the statistical error of a_2; g = 1 wherever the orders fit (road dielectrics).
class SecondOrderEnergy {
 public:
  // Both kept by reference. A default curve (no a_2) gives g = 1 and reflected = rho_surf.
  SecondOrderEnergy(const RhoSurfTable& rho_surf, const SecondOrderAlbedoCurve& albedo_2);
  double guard(double theta) const;      // g(theta), in [0, 1]
  double reflected(double theta) const;  // rho_surf(theta) + g(theta) A a_2(theta), clamped to [0, 1]
  // sqrt(alpha_v / pi) (1 - reflected(theta)) for a model: the factor of the volume term at theta, >= 0.
  double volume_factor(const EmbrechtsModel& model, double theta) const;
  // The same for a direction of azimuth phi (radians, surface frame): slopes that are not isotropic.
  double guard(double theta, double phi) const;
  double reflected(double theta, double phi) const;

 private:
  const RhoSurfTable& rho_surf_;
  const SecondOrderAlbedoCurve& albedo_2_;
};

// g and the reflected energy rho_surf + g A a_2 (clamped to [0, 1]) at one direction, from rho_surf and A a_2 there.
double second_order_guard(double rho_surf, double albedo_2);
double second_order_reflected(double rho_surf, double albedo_2);

// ---- checkpoints (docs/checkpoints.md) ---------------------------------------------------------------------
// A cell's estimate is a pure function of the scene and the cell's stream, so an estimate kept by an interrupted
// run is exactly the one a new run would make: a resumed table is bit-identical to an uninterrupted one.

// One cell's estimate as a checkpoint keeps it: value and standard error (r units, sr^-1, for r-tables; q units
// for grids), paths spent, and whether the budget stopped it.
struct SecondOrderCell {
  double value = 0, std_error = 0;
  long paths = 0;
  bool at_budget = false;
};

// Where a run keeps its per-cell estimates (io_out/checkpoint_file.h has the HDF5 one). `table` names a set of
// cells: the index of the r-table in the job's order of angles (0, 1, ...), or a level of a grid's coarse field
// (kBrdfFieldTable - level, grids/second_order_field.h).
class SecondOrderCellStore {
 public:
  virtual ~SecondOrderCellStore() = default;
  // The estimate of `cell` if an earlier run recorded it. Called from the calling thread before the estimates.
  virtual std::optional<SecondOrderCell> known(int table, long cell) const = 0;
  // Records a new estimate; called by one thread at a time (under a lock), cells in any order. May throw (e.g.
  // the disk is full): the computation then stops starting cells and rethrows after the running ones finish.
  virtual void record(int table, long cell, const SecondOrderCell& estimate) = 0;
};

// The checkpoint hooks of one table: no store means nothing known and nothing kept. When `stop` is set
// (grids/interrupt.h), no new cell starts; once the running ones are recorded the function throws Interrupted.
// `ranks`: the processes that share the cells (parallel/ranks.h; null or one: this process alone). With several,
// rank 0 alone has the store, and every rank ends with every cell.
struct SecondOrderCheckpoint {
  SecondOrderCellStore* store = nullptr;
  int table = 0;
  const std::atomic<bool>* stop = nullptr;
  const RankGroup* ranks = nullptr;
};

// The r-table of compute_rtable with the second-order term added under error control (see the file comment):
// r = rough + volume (with corrected rho_surf) + second order; RTable::second_order receives the per-cell
// estimates and the summary. Q0, Qd, S1, S2 are those of the new r (trapezoidal rule); Q0_exact and Qd_exact are the exact
// integrals of rough + corrected volume plus the trapezoidal integrals of the second-order term (the walk
// cannot be evaluated at the Gauss points at table cost). threads <= 0: OpenMP's default.
RTable compute_rtable_second_order(const EmbrechtsModel& model, const RhoSurfTable& rho_surf,
                                   double observation_angle_deg, const SecondOrderSettings& settings,
                                   const SecondOrderAlbedoCurve& rho_correction, int threads,
                                   const SecondOrderCheckpoint& checkpoint = {});

// One adaptive estimate of the order-2 luminance coefficient A q_2 (sr^-1) for a pair of directions, with
// standard error target max(absolute_q, relative * reference_q) in q units. For the tools (plane cuts).
AdaptiveEstimate second_order_q(const EmbrechtsModel& model, Vec3 w_i, Vec3 w_o, const CounterRng& stream,
                                double absolute_q, double relative, double reference_q, long min_paths,
                                long max_paths);

}  // namespace rb
