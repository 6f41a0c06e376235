#include "grids/rtable.h"

#include <cmath>

#include "model/geometry.h"

namespace rb {

RCell rtable_cell(const EmbrechtsModel& model, const RhoSurfTable& rho_surf, double alpha_obs, double tan_gamma,
                  double beta) {
  const Vec3 w_o = road_observer_direction(alpha_obs);
  const Vec3 w_i = road_light_direction_tan(tan_gamma, beta);
  const double cos_gamma = w_i.z;
  const double cos3 = cos_gamma * cos_gamma * cos_gamma;
  RCell cell;
  cell.rough = model.rough(w_i, w_o) * cos3;
  if (model.params().alpha_v > 0.0) {
    // Anisotropic slopes: rho_surf depends on the azimuths of w_i and w_o (2D table, rho_surf.h).
    const bool iso = !rho_surf.depends_on_azimuth();
    const double rho_i = iso ? rho_surf(std::atan(tan_gamma)) : rho_surf.at(w_i);
    const double rho_o = iso ? rho_surf(0.5 * kPi - alpha_obs) : rho_surf.at(w_o);
    cell.volume = model.volume(w_i, w_o, rho_i, rho_o) * cos3;
  }
  return cell;
}

std::vector<unsigned char> standard_tabulated_mask() {
  std::vector<unsigned char> mask(kStandardTanCount * kStandardBetaCount);
  for (size_t i = 0; i < kStandardTanCount; ++i)
    for (size_t j = 0; j < kStandardBetaCount; ++j) mask[i * kStandardBetaCount + j] = standard_tabulated(i, j);
  return mask;
}

RTable rtable_cells(const EmbrechtsModel& model, const RhoSurfTable& rho_surf, double observation_angle_deg) {
  RTable t;
  t.observation_angle_deg = observation_angle_deg;
  const double alpha_obs = deg_to_rad(observation_angle_deg);
  const size_t n = kStandardTanCount * kStandardBetaCount;
  t.r.resize(n);
  t.rough.resize(n);
  t.volume.resize(n);
  for (size_t i = 0; i < kStandardTanCount; ++i) {
    for (size_t j = 0; j < kStandardBetaCount; ++j) {
      const RCell c = rtable_cell(model, rho_surf, alpha_obs, kStandardTanGamma[i], deg_to_rad(kStandardBetaDeg[j]));
      const size_t k = i * kStandardBetaCount + j;
      t.rough[k] = c.rough;
      t.volume[k] = c.volume;
      t.r[k] = c.total();
    }
  }
  return t;
}

RTable compute_rtable(const EmbrechtsModel& model, const RhoSurfTable& rho_surf, double observation_angle_deg) {
  RTable t = rtable_cells(model, rho_surf, observation_angle_deg);
  const double alpha_obs = deg_to_rad(observation_angle_deg);
  // Published-table figures: only the staircase counts.
  std::vector<double> masked(t.r);
  for (size_t i = 0; i < kStandardTanCount; ++i)
    for (size_t j = 0; j < kStandardBetaCount; ++j)
      if (!standard_tabulated(i, j)) masked[i * kStandardBetaCount + j] = std::nan("");
  t.integrals = road_integrals_trapezoid(std::vector<double>(kStandardTanGamma.begin(), kStandardTanGamma.end()),
                                         std::vector<double>(kStandardBetaDeg.begin(), kStandardBetaDeg.end()), masked);
  // The exact integrals visit each tan(gamma) node for a run of beta nodes: rho_surf(gamma) and rho_surf at the
  // observer are computed once per run instead of once per point (isotropic slopes; the others take the cell).
  if (!rho_surf.depends_on_azimuth() && model.slopes().is_isotropic()) {
    const Vec3 w_o = road_observer_direction(alpha_obs);
    const bool volume = model.params().alpha_v > 0.0;
    const double rho_o = volume ? rho_surf(0.5 * kPi - alpha_obs) : 0.0;
    const Masking m_o = model.slopes().masking(w_o);
    double last_t = -1.0, last_rho_i = 0.0, last_cos3 = 0.0;
    Masking m_i;
    t.exact = road_integrals_exact([&](double tan_gamma, double beta) {
      if (tan_gamma != last_t) {
        last_t = tan_gamma;
        const double cos_gamma = 1.0 / std::sqrt(1.0 + tan_gamma * tan_gamma);
        last_cos3 = cos_gamma * cos_gamma * cos_gamma;
        m_i = model.slopes().masking(road_light_direction_tan(tan_gamma, 0.0));
        last_rho_i = volume ? rho_surf(std::atan(tan_gamma)) : 0.0;
      }
      const Vec3 w_i = road_light_direction_tan(tan_gamma, beta);
      const double v = volume ? model.volume(w_i, w_o, last_rho_i, rho_o) : 0.0;
      return (model.rough(w_i, w_o, m_i, m_o) + v) * last_cos3;
    });
  } else {
    t.exact = road_integrals_exact(
        [&](double tan_gamma, double beta) { return rtable_cell(model, rho_surf, alpha_obs, tan_gamma, beta).total(); });
  }
  return t;
}

}  // namespace rb
