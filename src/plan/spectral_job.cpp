#include "plan/spectral_job.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include <omp.h>

#include "integrate/rho_surf.h"
#include "io/scene_spectral.h"

namespace rb {

namespace {
using ModelKey = std::tuple<double, double, double>;  // (n, k, alpha_v)

// The photometric r of one level, [angle][cell].
std::vector<std::vector<double>> weighted_r(const std::vector<const std::vector<RTable>*>& tables,
                                            const std::vector<double>& weight) {
  std::vector<std::vector<double>> out(tables.front()->size());
  for (size_t a = 0; a < out.size(); ++a) {
    out[a].assign((*tables.front())[a].r.size(), 0.0);
    for (size_t j = 0; j < tables.size(); ++j)
      for (size_t c = 0; c < out[a].size(); ++c) out[a][c] += weight[j] * (*tables[j])[a].r[c];
  }
  return out;
}

// Richardson estimate of the interpolation error of the finer level (second-order convergence).
double estimated_error(const std::vector<std::vector<double>>& fine, const std::vector<std::vector<double>>& coarse) {
  double worst = 0;
  for (size_t a = 0; a < fine.size(); ++a) {
    double m = 0;
    for (double v : fine[a]) m = std::max(m, std::abs(v));
    const double floor = std::max(1e-3 * m, 1e-300);
    for (size_t c = 0; c < fine[a].size(); ++c)
      worst = std::max(worst, std::abs(fine[a][c] - coarse[a][c]) / 3.0 / std::max(std::abs(fine[a][c]), floor));
  }
  return worst;
}
}  // namespace

SpectralRTables compute_spectral_rtables(const Scene& scene, const std::vector<double>& angles_deg, int threads) {
  const SpectralSurface& sp = *scene.spectral;
  // Where an input is not spectral, scene.surface holds its scalar value.
  auto key_at = [&](double l) -> ModelKey {
    return {sp.n ? sp.n->at(l) : scene.surface.ior.n, sp.k ? sp.k->at(l) : scene.surface.ior.k,
            sp.alpha_v ? sp.alpha_v->at(l) : scene.surface.alpha_v};
  };
  const std::vector<double>& v_nodes = photopic_v_lambda().wavelength_nm;
  const double lo = v_nodes.front(), hi = v_nodes.back();
  std::vector<double> given;
  for (const auto* s : {&sp.n, &sp.k, &sp.alpha_v})
    if (*s)
      for (double l : (*s)->wavelength_nm)
        if (l > lo && l < hi) given.push_back(l);
  auto level_nodes = [&](double step) {
    std::vector<double> x = given;
    for (double l = lo; l <= hi + 1e-9; l += step) x.push_back(std::round(l * 1e6) / 1e6);
    std::sort(x.begin(), x.end());
    x.erase(std::unique(x.begin(), x.end()), x.end());
    return x;
  };

  std::map<ModelKey, std::vector<RTable>> models;
  const int nthreads = threads > 0 ? threads : omp_get_max_threads();
  // Computes the models of these wavelengths that are not known yet, in parallel over the models.
  auto ensure = [&](const std::vector<double>& x) {
    std::vector<ModelKey> todo;
    for (double l : x) {
      const ModelKey key = key_at(l);
      if (!models.count(key) && std::find(todo.begin(), todo.end(), key) == todo.end()) todo.push_back(key);
    }
    std::vector<std::vector<RTable>> computed(todo.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads)
    for (int t = 0; t < static_cast<int>(todo.size()); ++t) {
      SurfaceParams p = scene.surface;
      p.ior = {std::get<0>(todo[t]), std::get<1>(todo[t])};
      p.alpha_v = std::get<2>(todo[t]);
      const EmbrechtsModel model = scene.slopes ? EmbrechtsModel(p, scene.slopes) : EmbrechtsModel(p);
      // rho_surf enters the volume term only.
      const RhoSurfTable rho = p.alpha_v > 0 ? RhoSurfTable(model, scene.tolerance) : RhoSurfTable();
      for (double a : angles_deg) computed[t].push_back(compute_rtable(model, rho, a));
    }
    for (size_t t = 0; t < todo.size(); ++t) models.emplace(todo[t], std::move(computed[t]));
  };
  auto level_r = [&](const std::vector<double>& x) {
    std::vector<const std::vector<RTable>*> tables;
    for (double l : x) tables.push_back(&models.at(key_at(l)));
    return weighted_r(tables, photometric_weights(x, sp.source));
  };

  SpectralRTables out;
  std::vector<double> chosen;
  for (double step : {20.0, 10.0}) {
    const std::vector<double> x = level_nodes(step), coarse = level_nodes(2 * step);
    if (x.size() > v_nodes.size()) continue;
    ensure(x);
    const double e = estimated_error(level_r(x), level_r(coarse));
    if (e <= scene.tolerance) {
      chosen = x;
      out.step_nm = step;
      out.error_estimate = e;
      break;
    }
  }
  if (chosen.empty()) {
    chosen = v_nodes;  // the photometric sum itself: exact by the convention
    ensure(chosen);
    out.step_nm = 5.0;
    out.error_estimate = 0.0;
  }
  out.wavelength_nm = chosen;
  out.weight = photometric_weights(chosen, sp.source);
  for (double l : chosen) {
    const ModelKey key = key_at(l);
    out.n.push_back(std::get<0>(key));
    out.k.push_back(std::get<1>(key));
    out.alpha_v.push_back(std::get<2>(key));
    out.tables.push_back(models.at(key));
  }
  std::map<ModelKey, int> distinct;
  for (double l : chosen) distinct[key_at(l)] = 1;
  out.distinct_models = static_cast<int>(distinct.size());
  return out;
}

std::vector<RTable> photometric_rtables(const SpectralRTables& s) {
  bool one_model = true;
  for (size_t j = 1; j < s.tables.size(); ++j)
    one_model = one_model && s.n[j] == s.n[0] && s.k[j] == s.k[0] && s.alpha_v[j] == s.alpha_v[0];
  if (one_model) return s.tables.front();
  std::vector<RTable> out;
  const size_t nc = kStandardTanCount * kStandardBetaCount;
  for (size_t a = 0; a < s.tables.front().size(); ++a) {
    RTable t;
    t.observation_angle_deg = s.tables.front()[a].observation_angle_deg;
    t.rough.assign(nc, 0.0);
    t.volume.assign(nc, 0.0);
    t.r.resize(nc);
    for (size_t j = 0; j < s.tables.size(); ++j) {
      const RTable& x = s.tables[j][a];
      for (size_t c = 0; c < nc; ++c) {
        t.rough[c] += s.weight[j] * x.rough[c];
        t.volume[c] += s.weight[j] * x.volume[c];
      }
      t.exact.Q0 += s.weight[j] * x.exact.Q0;
      t.exact.Qd += s.weight[j] * x.exact.Qd;
    }
    for (size_t c = 0; c < nc; ++c) t.r[c] = t.rough[c] + t.volume[c];
    // The trapezoidal figures (S1, S2 are ratios, not linear) from the photometric table, staircase only.
    std::vector<double> masked(t.r);
    for (size_t i = 0; i < kStandardTanCount; ++i)
      for (size_t jb = 0; jb < kStandardBetaCount; ++jb)
        if (!standard_tabulated(i, jb)) masked[i * kStandardBetaCount + jb] = std::nan("");
    t.integrals = road_integrals_trapezoid(std::vector<double>(kStandardTanGamma.begin(), kStandardTanGamma.end()),
                                           std::vector<double>(kStandardBetaDeg.begin(), kStandardBetaDeg.end()), masked);
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace rb
