#include "cli/atlas_starts.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <fmt/format.h>

#include "cli/common.h"
#include "integrate/road_integrals.h"
#include "io_in/atlas_h5.h"
#include "io_in/rtable_formats.h"
#include "model/standard_grid.h"

namespace rb::cli {

namespace {

// What of the atlas's base surface the fit's model cannot change must be what the fit assumes.
void check_compatible(const AtlasData& a, const std::string& path, ShadowingCombination shadowing) {
  auto refuse = [&](const std::string& what) {
    throw BadInput(fmt::format("--atlas {}: {} (allowed: an atlas of the fit's model: Gaussian slopes, k = 0, "
                               "alpha_s = 0, a Lambertian volume, shadowing {}; axes n, s, alpha_v, alpha_sc_fraction, "
                               "observation_angle_deg)", path, what, shadowing_name(shadowing)));
  };
  for (const AtlasAxisData& axis : a.axes)
    if (axis.name != "n" && axis.name != "s" && axis.name != "alpha_v" && axis.name != "alpha_sc_fraction" &&
        axis.name != "observation_angle_deg")
      refuse("its axis " + axis.name + " is not a parameter of the fit");
  const nlohmann::json& base = a.base_scene;
  if (!base.is_object() || !base.contains("surface") || !base["surface"].is_object())
    refuse("its /provenance/scene_json has no surface");
  const nlohmann::json& s = base["surface"];
  auto number = [&](const char* key, double fallback) {
    return s.contains(key) && s[key].is_number() ? s[key].get<double>() : fallback;
  };
  if (number("k", 0.0) != 0.0 && a.axis_named("k") < 0) refuse("its surface has k != 0");
  if (number("alpha_s", 0.0) != 0.0) refuse("its surface has alpha_s != 0");
  if (s.contains("slopes") && !(s["slopes"].is_object() && s["slopes"].value("type", std::string()) == "gaussian"))
    refuse("its slopes are not Gaussian");
  if (s.value("shadowing", std::string("embrechts_eq4")) != shadowing_name(shadowing))
    refuse("its shadowing is " + s.value("shadowing", std::string("embrechts_eq4")));
  if (s.contains("volume") && s["volume"].value("type", std::string("lambertian")) != "lambertian")
    refuse("its volume lobe is not Lambertian");
  if (a.Q0.empty() && !a.has_rtable) refuse("it stores neither r-tables nor Q0");
}

// The base value of an axis that is not one.
double base_value(const AtlasData& a, const char* key, double fallback) {
  const nlohmann::json& s = a.base_scene["surface"];
  if (std::string(key) == "s" && s.contains("slopes") && s["slopes"].contains("s")) return s["slopes"]["s"].get<double>();
  return s.contains(key) && s[key].is_number() ? s[key].get<double>() : fallback;
}

// The index on the CIE grid of every measured cell, or empty if one is off it.
std::vector<long> cells_on_standard_grid(const MeasuredTable& t) {
  std::vector<long> out;
  for (std::size_t i = 0; i < t.n_tan(); ++i)
    for (std::size_t j = 0; j < t.n_beta(); ++j) {
      const double r = t.at(i, j);
      if (!(std::isfinite(r) && r > 0)) continue;
      const auto ti = std::find_if(kStandardTanGamma.begin(), kStandardTanGamma.end(),
                                   [&](double x) { return std::abs(x - t.tan_gamma[i]) <= 1e-9; });
      const auto bj = std::find_if(kStandardBetaDeg.begin(), kStandardBetaDeg.end(),
                                   [&](double x) { return std::abs(x - t.beta_deg[j]) <= 1e-9; });
      if (ti == kStandardTanGamma.end() || bj == kStandardBetaDeg.end()) return {};
      out.push_back(static_cast<long>((ti - kStandardTanGamma.begin()) * kStandardBetaCount +
                                      (bj - kStandardBetaDeg.begin())));
      out.push_back(static_cast<long>(i * t.n_beta() + j));
    }
  return out;
}

}  // namespace

AtlasStarts nearest_atlas_entries(const std::string& path, const std::vector<MeasuredTable>& tables,
                                  ShadowingCombination shadowing, std::size_t count) {
  AtlasData a;
  try {
    a = read_atlas_h5(path, true);
  } catch (const FormatError& e) {
    throw BadInput(std::string("--atlas: ") + e.what());
  }
  check_compatible(a, path, shadowing);
  // The entry of each table's angle: the observation axis (if any) is matched per table.
  const int obs_axis = a.axis_named("observation_angle_deg");
  std::vector<std::size_t> angle_index;
  for (const MeasuredTable& t : tables) {
    if (obs_axis < 0) {
      if (!a.observation_angle_deg || std::abs(*a.observation_angle_deg - t.observation_angle_deg) > 1e-9)
        throw BadInput(fmt::format("--atlas {}: its tables are at {:g} deg, the measured table at {:g} deg (allowed: "
                                   "an atlas at the table's observation angle)", path,
                                   a.observation_angle_deg.value_or(std::nan("")), t.observation_angle_deg));
      angle_index.push_back(0);
      continue;
    }
    const std::vector<double>& v = a.axes[obs_axis].values;
    const auto it = std::find_if(v.begin(), v.end(), [&](double x) { return std::abs(x - t.observation_angle_deg) <= 1e-9; });
    if (it == v.end())
      throw BadInput(fmt::format("--atlas {}: no entries at the measured table's observation angle {:g} deg", path,
                                 t.observation_angle_deg));
    angle_index.push_back(static_cast<std::size_t>(it - v.begin()));
  }
  std::vector<std::vector<long>> cells;
  bool by_rtable = a.has_rtable;
  for (const MeasuredTable& t : tables) {
    cells.push_back(cells_on_standard_grid(t));
    by_rtable = by_rtable && !cells.back().empty();
  }
  if (!by_rtable && (a.Q0.empty() || a.S1.empty() || a.S2.empty()))
    throw BadInput(fmt::format("--atlas {}: the measured grid is not the CIE grid and the atlas lacks Q0, S1 or S2", path));
  std::vector<RoadIntegrals> measured;
  for (const MeasuredTable& t : tables) measured.push_back(road_integrals_trapezoid(t.tan_gamma, t.beta_deg, t.r));

  // Every parameter set: the entries at the first table's angle (or all entries without an angle axis).
  std::size_t stride = 1;  // of the observation axis in the C order
  for (std::size_t ax = a.axes.size(); obs_axis >= 0 && ax-- > static_cast<std::size_t>(obs_axis) + 1;)
    stride *= a.axes[ax].values.size();
  AtlasStarts out;
  out.measure = by_rtable ? "r-tables" : "Q0, S1, S2";
  std::vector<AtlasStart> all;
  const std::size_t cells_per_table = kStandardTanCount * kStandardBetaCount;
  for (std::size_t k = 0; k < a.entries; ++k) {
    const std::vector<std::size_t> idx = a.index_of(k);
    if (obs_axis >= 0 && idx[obs_axis] != angle_index[0]) continue;
    double sum = 0;
    std::size_t terms = 0;
    for (std::size_t t = 0; t < tables.size(); ++t) {
      const std::size_t e = obs_axis >= 0 ? k + (angle_index[t] - angle_index[0]) * stride : k;
      if (by_rtable) {
        const double* r = &a.rtable[e * cells_per_table];
        for (std::size_t c = 0; c + 1 < cells[t].size(); c += 2) {
          const double model = r[cells[t][c]], meas = tables[t].r[static_cast<std::size_t>(cells[t][c + 1])];
          sum += model > 0 ? std::pow(std::log(model / meas), 2) : 1e6;
          ++terms;
        }
      } else {
        for (auto [model, meas] : {std::pair{a.Q0[e], measured[t].Q0}, {a.S1[e], measured[t].S1}, {a.S2[e], measured[t].S2}}) {
          sum += model > 0 && meas > 0 ? std::pow(std::log(model / meas), 2) : 1e6;
          ++terms;
        }
      }
    }
    AtlasStart st;
    st.entry = k;
    st.distance = std::sqrt(sum / std::max<std::size_t>(terms, 1));
    auto axis_or = [&](const char* name, double fallback) {
      const int ax = a.axis_named(name);
      return ax >= 0 ? a.axes[ax].values[idx[ax]] : fallback;
    };
    st.n = axis_or("n", base_value(a, "n", 1.5));
    st.s = axis_or("s", base_value(a, "s", 1.0));
    st.alpha_v = axis_or("alpha_v", base_value(a, "alpha_v", 0.0));
    // f: the axis, else the base's alpha_sc over this entry's alpha_sc_ref = s^2/4 (default f = 1).
    const double alpha_sc = base_value(a, "alpha_sc", std::nan(""));
    st.f = axis_or("alpha_sc_fraction", std::isnan(alpha_sc) ? 1.0 : alpha_sc / (0.25 * st.s * st.s));
    all.push_back(st);
  }
  out.candidates = all.size();
  std::stable_sort(all.begin(), all.end(), [](const AtlasStart& x, const AtlasStart& y) { return x.distance < y.distance; });
  all.resize(std::min(all.size(), count));
  out.starts = std::move(all);
  return out;
}

}  // namespace rb::cli
