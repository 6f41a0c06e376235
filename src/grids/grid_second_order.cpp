#include "grids/grid_second_order.h"

#include <algorithm>
#include <cmath>

#include "model/geometry.h"
#include "parallel/threads.h"

namespace rb {

SecondOrderField grid_second_order_field(const EmbrechtsModel& model, const RhoSurfTable& rho_surf,
                                         const SecondOrderSettings& settings, double theta_max_deg,
                                         double theta_step_deg, double phi_step_deg, int threads,
                                         const SecondOrderCheckpoint& checkpoint) {
  const bool isotropic = model.slopes().is_isotropic();
  const SecondOrderFieldLimits limits =
      second_order_field_limits(theta_max_deg, theta_step_deg, phi_step_deg, isotropic);
  const bool volume = model.params().alpha_v > 0.0;  // (without it the job builds no rho_surf table)
  const FirstOrderFn first_order = [&](Vec3 w_i, Vec3 w_o) {
    return model.rough(w_i, w_o) + (volume ? model.volume(w_i, w_o, rho_surf.at(w_i), rho_surf.at(w_o)) : 0.0);
  };
  return estimate_second_order_field(model, first_order, settings, limits, threads,
                                     {checkpoint.store, kBrdfFieldTable, checkpoint.stop, checkpoint.ranks});
}

void add_brdf_second_order(BrdfGrid& g, const EmbrechtsModel& model, const RhoSurfTable& rho_surf,
                           const SecondOrderSettings& settings, const SecondOrderAlbedoCurve& rho_correction,
                           int threads, const SecondOrderCheckpoint& checkpoint) {
  const AngularAxes& axes = g.axes;
  const size_t ni = axes.theta_i_deg.size(), no = axes.theta_o_deg.size(), np = axes.phi_deg.size();
  const double theta_max = std::max(axes.theta_i_deg.back(), axes.theta_o_deg.back());
  const double theta_step = ni > 1 ? axes.theta_i_deg[1] - axes.theta_i_deg[0] : 90.0;
  const double phi_step = np > 1 ? axes.phi_deg[1] - axes.phi_deg[0] : 180.0;
  auto field = std::make_shared<SecondOrderField>(grid_second_order_field(
      model, rho_surf, settings, theta_max, theta_step, phi_step, threads, checkpoint));
  const SecondOrderEnergy energy(rho_surf, rho_correction);
  std::vector<double> guard_o(no);
  for (size_t o = 0; o < no; ++o) {
    const double th = deg_to_rad(axes.theta_o_deg[o]);
    g.volume_o[o] = energy.volume_factor(model, th);
    guard_o[o] = energy.guard(th);
  }
  g.second_order.assign(ni * no * np, 0.0);
  g.second_order_stderr.assign(ni * no * np, 0.0);
  double worst = 0.0;
  for (size_t i = 0; i < ni; ++i) {
    const double th = deg_to_rad(axes.theta_i_deg[i]);
    g.volume_i[i] = energy.volume_factor(model, th);
    const double guard_i = energy.guard(th);
    // As in compute_brdf_grid: w_i at azimuth 180 deg, so that phi is w_o's azimuth from the mirror direction.
    const SecondOrderField::Slice slice = field->slice(axes.theta_i_deg[i], 180.0);
    for (size_t o = 0; o < no; ++o) {
      const double f = guard_i * guard_o[o];
      for (size_t p = 0; p < np; ++p) {
        const size_t c = g.index(i, o, p);
        const SecondOrderField::Slice::Value v = slice.at(axes.theta_o_deg[o], axes.phi_deg[p]);
        g.second_order[c] = f * v.value;
        g.second_order_stderr[c] = f * v.std_error;
        const double first = g.rough[c] + g.volume(i, o, p);
        if (first > 0.0) worst = std::max(worst, g.second_order_stderr[c] / first);
      }
    }
  }
  g.second_order_worst_relative_std_error = worst;
  g.second_order_cells_at_budget = field->report().nodes_at_budget;
  g.second_order_field = std::move(field);
}

Grid4DSecondOrder grid4d_second_order(const EmbrechtsModel& model, const RhoSurfTable& rho_surf,
                                      const RhoSurfOnAxes& rho_on_axes, const SecondOrderSettings& settings,
                                      const SecondOrderAlbedoCurve& rho_correction, const Axes4D& axes, int threads,
                                      const SecondOrderCheckpoint& checkpoint) {
  const std::size_t nt = axes.theta_deg.size(), np = axes.phi_deg.size();
  const double theta_step = nt > 1 ? axes.theta_deg[1] - axes.theta_deg[0] : 90.0;
  const double phi_step = np > 1 ? axes.phi_deg[1] - axes.phi_deg[0] : 360.0;
  Grid4DSecondOrder out;
  out.field = std::make_shared<SecondOrderField>(grid_second_order_field(
      model, rho_surf, settings, axes.theta_deg.back(), theta_step, phi_step, threads, checkpoint));
  out.guard.resize(nt * np);
  out.reflected = rho_on_axes;
  for (std::size_t t = 0; t < nt; ++t)
    for (std::size_t p = 0; p < np; ++p) {
      const std::size_t c = t * np + p;
      // SecondOrderEnergy's g and reflected energy, with rho_surf as the grid has it on its axes (the values the
      // first-order planes use; the table may not exist without a volume term).
      const double a2 = rho_correction(deg_to_rad(axes.theta_deg[t]), deg_to_rad(axes.phi_deg[p]));
      out.guard[c] = second_order_guard(rho_on_axes.rho[c], a2);
      out.reflected.rho[c] = second_order_reflected(rho_on_axes.rho[c], a2);
    }
  return out;
}

double grid4d_block_second_order(const Grid4DSecondOrder& so, const Axes4D& axes, const Plane4D& block, int threads,
                                 std::vector<double>& value, std::vector<double>& std_error, std::vector<double>& q) {
  const std::size_t nt = axes.theta_deg.size(), np = axes.phi_deg.size(), lobe = nt * np;
  const std::size_t cells = block.n_lobes * lobe;
  value.resize(cells);
  std_error.resize(cells);
  q.resize(cells);
  const std::size_t ti = block.theta_i_index;
  double worst = 0.0;
  const int nthreads = resolve_threads(threads);
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads) reduction(max : worst)
  for (long k = 0; k < static_cast<long>(block.n_lobes); ++k) {
    const std::size_t pi = block.lobes[k];
    const double guard_i = so.guard[ti * np + pi];
    const SecondOrderField::Slice slice = so.field->slice(axes.theta_deg[ti], axes.phi_deg[pi]);
    for (std::size_t o = 0; o < nt; ++o)
      for (std::size_t p = 0; p < np; ++p) {
        const std::size_t c = static_cast<std::size_t>(k) * lobe + o * np + p;
        const double f = guard_i * so.guard[o * np + p];
        const SecondOrderField::Slice::Value v = slice.at(axes.theta_deg[o], axes.phi_deg[p]);
        value[c] = f * v.value;
        std_error[c] = f * v.std_error;
        q[c] = block.q[c] + value[c];
        if (block.q[c] > 0.0) worst = std::max(worst, std_error[c] / block.q[c]);
      }
  }
  return worst;
}

}  // namespace rb
