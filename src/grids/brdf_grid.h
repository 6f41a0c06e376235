#pragma once
// Dense isotropic BRDF grid q(theta_i, theta_o, phi) of the first-order model, phi in [0, 180] deg the model
// azimuth (0 = forward). Stored per term: q = rough + volume (the coherent lobe is a Dirac and is stored only as
// its directional albedo per theta_i).
//
// Computation is row by row over (theta_i, theta_o); every cell depends on its own angles only, so the result is
// bit-identical for any number of threads.
#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

#include "grids/large_buffer.h"
#include "integrate/rho_surf.h"
#include "model/embrechts.h"

#include "parallel/ranks.h"

namespace rb {

class SecondOrderField;

struct AngularAxes {
  std::vector<double> theta_i_deg, theta_o_deg, phi_deg;
  std::size_t cells() const { return theta_i_deg.size() * theta_o_deg.size() * phi_deg.size(); }
};

// theta in [0, 90) with the given step (e.g. 0.5 -> 180 values), phi in [0, 180] inclusive (1 -> 181 values).
AngularAxes uniform_isotropic_axes(double theta_step_deg, double phi_step_deg);

struct BrdfGrid {
  AngularAxes axes;
  // The rough term, row-major [(i * n_theta_o + o) * n_phi + p], sr^-1.
  LargeBuffer rough;
  // The volume term, alpha_v (1 - rho_surf(theta_i)) (1 - rho_surf(theta_o)) L / pi, is kept as its factors and
  // expanded only when written (the grid's memory is one array, not three): the rho_surf factors per axis value
  // and the lobe L of the model (model/volume_lobe.h; 1 for eq. (1)'s Lambertian term) from the cell's directions.
  std::vector<double> volume_i, volume_o;  // sqrt(alpha_v/pi) (1 - rho_surf) per axis value
  VolumeLobe volume_lobe;
  std::vector<double> specular_albedo;     // alpha_s rho_s(theta_i), per theta_i

  // Second order (grids/second_order.h, add_brdf_second_order): empty unless computed; then q includes it and the
  // volume factors use the corrected rho_surf.
  std::vector<double> second_order, second_order_stderr;
  int second_order_cells_at_budget = 0;  // nodes of the field at the path budget
  double second_order_worst_relative_std_error = 0;
  std::shared_ptr<const SecondOrderField> second_order_field;  // the coarse field the term is interpolated from

  std::size_t index(std::size_t i, std::size_t o, std::size_t p) const {
    return (i * axes.theta_o_deg.size() + o) * axes.phi_deg.size() + p;
  }
  // The cell's directions: w_i at azimuth pi (its mirror direction at azimuth 0), w_o at the model azimuth phi
  // (from the axes' sines and cosines, filled by compute_brdf_grid).
  std::vector<double> sin_i, cos_i, sin_o, cos_o, cos_phi, sin_phi;
  Vec3 incidence(std::size_t i) const { return {-sin_i[i], 0.0, cos_i[i]}; }
  Vec3 outgoing(std::size_t o, std::size_t p) const { return {sin_o[o] * cos_phi[p], sin_o[o] * sin_phi[p], cos_o[o]}; }
  double volume(std::size_t i, std::size_t o, std::size_t p) const {
    const double v = volume_i[i] * volume_o[o];
    return volume_lobe.is_lambertian() ? v : v * volume_lobe.factor(incidence(i), outgoing(o, p));
  }
  double q(std::size_t i, std::size_t o, std::size_t p) const {
    const std::size_t c = index(i, o, p);
    return rough[c] + volume(i, o, p) + (second_order.empty() ? 0.0 : second_order[c]);
  }
};

// threads <= 0: OpenMP's default. progress (optional) is called from one thread with the fraction of rows done.
// `ranks` (parallel/ranks.h; collective; null: this process alone) share the rows; every rank gets the whole grid.
BrdfGrid compute_brdf_grid(const EmbrechtsModel& model, const RhoSurfTable& rho_surf, const AngularAxes& axes,
                           int threads, const std::function<void(double)>& progress = {},
                           const RankGroup* ranks = nullptr);

}  // namespace rb
