#include "grids/second_order.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <omp.h>
#include <stdexcept>

#include "grids/interrupt.h"
#include "grids/second_order_cells.h"
#include "model/geometry.h"
#include "parallel/shared_map.h"
#include "parallel/stopwatch.h"
#include "parallel/threads.h"

namespace rb {


WalkSurface walk_surface_of(const EmbrechtsModel& model) {
  WalkSurface w;
  w.slopes = model.slopes_ptr();
  w.ior = model.params().ior;
  return w;
}

std::uint64_t second_order_stream(double alpha_deg, int cell) {
  const auto micro_deg = static_cast<std::uint64_t>(std::llround(alpha_deg * 1e6));
  return (micro_deg << 10) | static_cast<std::uint64_t>(cell & 1023);
}

// ---- rho_surf correction ----------------------------------------------------------------------------------

SecondOrderAlbedoCurve::SecondOrderAlbedoCurve(const EmbrechtsModel& model, std::uint64_t seed, int nodes,
                                               long paths, int threads, const RankGroup* ranks) {
  nodes = std::max(2, nodes);
  n_phi_ = model.slopes().is_isotropic() ? 1 : kAzimuths;
  const double amplitude = model.rough_amplitude();
  theta_deg_.resize(nodes);
  value_.assign(static_cast<std::size_t>(nodes) * n_phi_, 0.0);
  std_error_.assign(value_.size(), 0.0);
  for (int k = 0; k < nodes; ++k) theta_deg_[k] = 90.0 * k / (nodes - 1);
  if (amplitude == 0.0) return;
  const WalkSurface surface = walk_surface_of(model);
  const int total = nodes * n_phi_;
  std::vector<double> estimates(2 * static_cast<std::size_t>(total));  // (value, std error) per node
  shared_map(ranks, total, 2, threads, estimates.data(), [&](long c, double* out) {
    const int j = static_cast<int>(c) / nodes, k = static_cast<int>(c) % nodes;
    // cos exactly 0 at the last node: the walk's grazing limit.
    const double th = deg_to_rad(theta_deg_[k]), ph = deg_to_rad(180.0 * j / n_phi_);
    const double sin_t = k == nodes - 1 ? 1.0 : std::sin(th), cos_t = k == nodes - 1 ? 0.0 : std::cos(th);
    const Vec3 w_i = j == 0 ? Vec3{sin_t, 0.0, cos_t} : Vec3{sin_t * std::cos(ph), sin_t * std::sin(ph), cos_t};
    const Vec3 w_o{0.0, 0.0, 1.0};  // the albedo does not depend on w_o
    const std::uint64_t label = (std::uint64_t{1} << 62) + (static_cast<std::uint64_t>(j) << 20) + k;
    const OrderEstimate e = estimate_orders(surface, w_i, w_o, 2, CounterRng(seed, label), paths, WalkOptions{true});
    out[0] = amplitude * e.albedo[1];
    out[1] = amplitude * e.albedo_std_error[1];
  });
  for (int c = 0; c < total; ++c) {
    value_[c] = estimates[2 * static_cast<std::size_t>(c)];
    std_error_[c] = estimates[2 * static_cast<std::size_t>(c) + 1];
  }
}

double SecondOrderAlbedoCurve::along_theta(int j, double theta) const {
  const int n = static_cast<int>(theta_deg_.size());
  const double x = std::clamp(rad_to_deg(theta), 0.0, 90.0) / 90.0 * (n - 1);
  const int k = std::min(n - 2, static_cast<int>(x));
  const double f = x - k;
  const double* v = value_.data() + static_cast<std::size_t>(j) * n;
  return (1.0 - f) * v[k] + f * v[k + 1];
}

double SecondOrderAlbedoCurve::operator()(double theta, double phi) const {
  if (value_.empty()) return 0.0;
  if (n_phi_ == 1) return along_theta(0, theta);
  // Period 180 deg (central symmetry): phi in [0, pi) in units of the azimuth step.
  double y = std::fmod(phi, kPi);
  if (y < 0.0) y += kPi;
  y *= n_phi_ / kPi;
  const int j = std::min(n_phi_ - 1, static_cast<int>(y));
  const double f = y - j;
  return (1.0 - f) * along_theta(j, theta) + f * along_theta((j + 1) % n_phi_, theta);
}

double SecondOrderAlbedoCurve::max_std_error() const {
  double m = 0.0;
  for (double e : std_error_) m = std::max(m, e);
  return m;
}

// ---- energy ----------------------------------------------------------------------------------------------

SecondOrderEnergy::SecondOrderEnergy(const RhoSurfTable& rho_surf, const SecondOrderAlbedoCurve& albedo_2)
    : rho_surf_(rho_surf), albedo_2_(albedo_2) {}

double second_order_guard(double rho_surf, double albedo_2) {
  if (!(albedo_2 > 0.0)) return 1.0;
  const double room = 1.0 - rho_surf;  // what the first order leaves
  return room >= albedo_2 ? 1.0 : std::max(0.0, room) / albedo_2;
}

double second_order_reflected(double rho_surf, double albedo_2) {
  return std::clamp(rho_surf + second_order_guard(rho_surf, albedo_2) * albedo_2, 0.0, 1.0);
}

double SecondOrderEnergy::guard(double theta) const { return second_order_guard(rho_surf_(theta), albedo_2_(theta)); }

double SecondOrderEnergy::reflected(double theta) const {
  return second_order_reflected(rho_surf_(theta), albedo_2_(theta));
}

double SecondOrderEnergy::guard(double theta, double phi) const {
  return second_order_guard(rho_surf_(theta, phi), albedo_2_(theta, phi));
}

double SecondOrderEnergy::reflected(double theta, double phi) const {
  return second_order_reflected(rho_surf_(theta, phi), albedo_2_(theta, phi));
}

double SecondOrderEnergy::volume_factor(const EmbrechtsModel& model, double theta) const {
  return std::sqrt(model.params().alpha_v * kInvPi) * (1.0 - reflected(theta));
}

// ---- per-pair estimate ------------------------------------------------------------------------------------

AdaptiveEstimate second_order_q(const EmbrechtsModel& model, Vec3 w_i, Vec3 w_o, const CounterRng& stream,
                                double absolute_q, double relative, double reference_q, long min_paths,
                                long max_paths) {
  const double amplitude = model.rough_amplitude();
  AdaptiveEstimate out;
  if (amplitude == 0.0) {
    out.converged = true;
    return out;
  }
  // The walk estimates q_2 without the amplitude: divide the targets by it and scale the result back.
  AdaptiveTarget target;
  target.order = 2;
  target.absolute = absolute_q / amplitude;
  target.relative = relative;
  target.reference = reference_q / amplitude;
  target.min_paths = min_paths;
  target.max_paths = max_paths;
  out = estimate_order_adaptive(walk_surface_of(model), w_i, w_o, stream, target);
  out.value *= amplitude;
  out.std_error *= amplitude;
  return out;
}

// ---- r-table ----------------------------------------------------------------------------------------------

namespace {

// The order-2 estimate of every cell, to max(absolute, relative * first) in r units, into `so`.
void estimate_rtable_cells(const EmbrechtsModel& model, double observation_angle_deg,
                           const SecondOrderSettings& settings, const std::vector<double>& first, int threads,
                           const SecondOrderCheckpoint& checkpoint, SecondOrderTerms& so) {
  const Vec3 w_o = road_observer_direction(deg_to_rad(observation_angle_deg));
  const int n = static_cast<int>(first.size());
  so.value.assign(n, 0.0);
  so.std_error.assign(n, 0.0);
  so.paths.assign(n, 0);
  so.at_budget.assign(n, 0);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<SecondOrderCell> cells =
      estimate_cells(n, resolve_threads(threads), checkpoint, "second-order r-table interrupted", [&](long c) {
        const size_t i = static_cast<size_t>(c) / kStandardBetaCount, j = static_cast<size_t>(c) % kStandardBetaCount;
        const Vec3 w_i = road_light_direction_tan(kStandardTanGamma[i], deg_to_rad(kStandardBetaDeg[j]));
        const double cos3 = w_i.z * w_i.z * w_i.z;
        // Targets in q units: r = q cos^3(gamma).
        const CounterRng stream(settings.seed, second_order_stream(observation_angle_deg, static_cast<int>(c)));
        const AdaptiveEstimate e = second_order_q(model, w_i, w_o, stream, settings.absolute / cos3,
                                                  settings.relative, first[c] / cos3, settings.min_paths,
                                                  settings.max_paths);
        return SecondOrderCell{e.value * cos3, e.std_error * cos3, e.paths, !e.converged};
      });
  for (int c = 0; c < n; ++c) {
    so.value[c] = cells[c].value;
    so.std_error[c] = cells[c].std_error;
    so.paths[c] = cells[c].paths;
    so.at_budget[c] = cells[c].at_budget ? 1 : 0;
  }
  so.seconds = seconds_since(t0);
}

// The summary: the worst cell by relative standard error, the cells at the budget, the paths.
void summarise_cells(const std::vector<double>& first, SecondOrderTerms& so) {
  for (int c = 0; c < static_cast<int>(first.size()); ++c) {
    so.total_paths += so.paths[c];
    so.cells_at_budget += so.at_budget[c];
    if (first[c] > 0.0) {
      const double rel = so.std_error[c] / first[c];
      if (rel > so.worst_relative_std_error || so.worst_cell < 0) {
        so.worst_relative_std_error = rel;
        so.worst_cell = c;
      }
    }
  }
}

// v with NaN outside the standard staircase (road_integrals_trapezoid skips cells with a NaN corner).
std::vector<double> staircase_only(const std::vector<double>& v) {
  std::vector<double> m(v);
  for (size_t i = 0; i < kStandardTanCount; ++i)
    for (size_t j = 0; j < kStandardBetaCount; ++j)
      if (!standard_tabulated(i, j)) m[i * kStandardBetaCount + j] = std::nan("");
  return m;
}

// The volume term of a road direction with the reflected energy rho_surf + g A a_2 at both directions
// (SecondOrderEnergy), times cos^3 gamma. Isotropic slopes: the same arithmetic as rtable_cell, so that a zero
// correction reproduces the first-order table exactly; otherwise at the directions' own azimuths.
double corrected_volume(const EmbrechtsModel& model, const SecondOrderEnergy& energy, bool by_direction,
                        double alpha_obs, double tan_gamma, double beta) {
  if (!(model.params().alpha_v > 0.0)) return 0.0;
  const Vec3 w_i = road_light_direction_tan(tan_gamma, beta), w_o = road_observer_direction(alpha_obs);
  if (!by_direction) {
    const double c = w_i.z;
    return model.volume(w_i, w_o, energy.reflected(std::atan(tan_gamma)), energy.reflected(0.5 * kPi - alpha_obs)) *
           (c * c * c);
  }
  const double rho_i = energy.reflected(std::atan(tan_gamma), std::atan2(w_i.y, w_i.x));
  const double rho_o = energy.reflected(0.5 * kPi - alpha_obs, std::atan2(w_o.y, w_o.x));
  return model.volume(w_i, w_o, rho_i, rho_o) * (w_i.z * w_i.z * w_i.z);
}

// The energy guard on each cell's term, and the volume term with the reflected energy at both directions
// (SecondOrderEnergy): isotropic slopes, where both depend on the polar angles only.
void guard_cells_isotropic(const EmbrechtsModel& model, const SecondOrderEnergy& energy,
                           const SecondOrderAlbedoCurve& rho_correction, double observation_angle_deg, RTable& t) {
  SecondOrderTerms& so = t.second_order;
  const double alpha_obs = deg_to_rad(observation_angle_deg);
  const double theta_obs = 0.5 * kPi - alpha_obs;
  const double guard_obs = energy.guard(theta_obs);
  for (size_t i = 0; i < kStandardTanCount; ++i) {
    const double g = guard_obs * energy.guard(std::atan(kStandardTanGamma[i]));
    if (g == 1.0) continue;
    for (size_t j = 0; j < kStandardBetaCount; ++j) {
      so.value[i * kStandardBetaCount + j] *= g;
      so.std_error[i * kStandardBetaCount + j] *= g;
    }
  }
  so.rho_surf_correction_observer = guard_obs * rho_correction(theta_obs);
  so.rho_surf_correction_max_std_error = rho_correction.max_std_error();
  for (size_t i = 0; i < kStandardTanCount; ++i) {
    for (size_t j = 0; j < kStandardBetaCount; ++j) {
      const size_t c = i * kStandardBetaCount + j;
      // Per cell: the volume lobe (surface.volume) depends on beta.
      const double vol =
          corrected_volume(model, energy, false, alpha_obs, kStandardTanGamma[i], deg_to_rad(kStandardBetaDeg[j]));
      t.volume[c] = vol;
      t.r[c] = t.rough[c] + vol + so.value[c];
    }
  }
}

// The same for slopes that are not isotropic: guard and reflected energy at each cell's own azimuths.
void guard_cells_by_direction(const EmbrechtsModel& model, const SecondOrderEnergy& energy,
                              const SecondOrderAlbedoCurve& rho_correction, double observation_angle_deg, RTable& t) {
  SecondOrderTerms& so = t.second_order;
  const double alpha_obs = deg_to_rad(observation_angle_deg);
  const Vec3 w_o = road_observer_direction(alpha_obs);
  const double theta_o = std::acos(std::clamp(w_o.z, -1.0, 1.0)), phi_o = std::atan2(w_o.y, w_o.x);
  const double guard_o = energy.guard(theta_o, phi_o);
  so.rho_surf_correction_observer = guard_o * rho_correction(theta_o, phi_o);
  so.rho_surf_correction_max_std_error = rho_correction.max_std_error();
  for (size_t i = 0; i < kStandardTanCount; ++i)
    for (size_t j = 0; j < kStandardBetaCount; ++j) {
      const size_t c = i * kStandardBetaCount + j;
      const Vec3 w_i = road_light_direction_tan(kStandardTanGamma[i], deg_to_rad(kStandardBetaDeg[j]));
      const double theta_i = std::atan(kStandardTanGamma[i]), phi_i = std::atan2(w_i.y, w_i.x);
      const double g = guard_o * energy.guard(theta_i, phi_i);
      so.value[c] *= g;
      so.std_error[c] *= g;
      t.volume[c] = corrected_volume(model, energy, true, alpha_obs, kStandardTanGamma[i],
                                     deg_to_rad(kStandardBetaDeg[j]));
      t.r[c] = t.rough[c] + t.volume[c] + so.value[c];
    }
}

}  // namespace

RTable compute_rtable_second_order(const EmbrechtsModel& model, const RhoSurfTable& rho_surf,
                                   double observation_angle_deg, const SecondOrderSettings& settings,
                                   const SecondOrderAlbedoCurve& rho_correction, int threads,
                                   const SecondOrderCheckpoint& checkpoint) {
  RTable t = rtable_cells(model, rho_surf, observation_angle_deg);  // the road integrals are redone at the end
  const std::vector<double> first = t.r;  // the first-order table: the reference of the relative target
  SecondOrderTerms& so = t.second_order;
  estimate_rtable_cells(model, observation_angle_deg, settings, first, threads, checkpoint, so);

  const SecondOrderEnergy energy(rho_surf, rho_correction);
  const bool by_direction = rho_surf.depends_on_azimuth();
  const double alpha_obs = deg_to_rad(observation_angle_deg);
  if (by_direction)
    guard_cells_by_direction(model, energy, rho_correction, observation_angle_deg, t);
  else
    guard_cells_isotropic(model, energy, rho_correction, observation_angle_deg, t);
  summarise_cells(first, so);

  // Road figures of the new table.
  const std::vector<double> tans(kStandardTanGamma.begin(), kStandardTanGamma.end());
  const std::vector<double> betas(kStandardBetaDeg.begin(), kStandardBetaDeg.end());
  t.integrals = road_integrals_trapezoid(tans, betas, staircase_only(t.r));
  const RoadIntegrals second_integrals = road_integrals_trapezoid(tans, betas, staircase_only(so.value));
  const Vec3 w_o = road_observer_direction(alpha_obs);
  t.exact = road_integrals_exact([&](double tan_gamma, double beta) {
    return model.rough(road_light_direction_tan(tan_gamma, beta), w_o) * std::pow(1.0 + tan_gamma * tan_gamma, -1.5) +
           corrected_volume(model, energy, by_direction, alpha_obs, tan_gamma, beta);
  });
  t.exact.Q0 += second_integrals.Q0;
  t.exact.Qd += second_integrals.Qd;
  return t;
}

}  // namespace rb
