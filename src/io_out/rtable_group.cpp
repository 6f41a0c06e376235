#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "io_out/dataset_writing.h"
#include "io_out/groups.h"
#include "model/standard_grid.h"

namespace rb {

namespace {

// /rtable/terms/second_order and its standard error (present together, only when computed), with the summary
// of the error control as attributes of second_order: the worst cell over all tables and the budget.
template <class Attach>
void write_second_order_terms(const h5::Group& terms, const std::vector<RTable>& tables,
                              const SecondOrderSettings& settings, const std::vector<hsize_t>& shape, Attach attach3) {
  if (tables.empty() || tables.front().second_order.empty()) return;
  const size_t cells = kStandardTanCount * kStandardBetaCount;
  std::vector<double> value(tables.size() * cells), error(tables.size() * cells);
  double worst = -1, worst_alpha = 0, worst_tan = 0, worst_beta = 0, rho_error = 0, seconds = 0;
  std::int64_t at_budget = 0, paths = 0;
  nlohmann::json per_table = nlohmann::json::array();
  for (size_t a = 0; a < tables.size(); ++a) {
    const SecondOrderTerms& so = tables[a].second_order;
    if (so.value.size() != cells) throw std::runtime_error("internal error: r-table without its second-order term");
    std::copy(so.value.begin(), so.value.end(), value.begin() + a * cells);
    std::copy(so.std_error.begin(), so.std_error.end(), error.begin() + a * cells);
    const double tan_w = so.worst_cell >= 0 ? kStandardTanGamma[so.worst_cell / kStandardBetaCount] : 0.0;
    const double beta_w = so.worst_cell >= 0 ? kStandardBetaDeg[so.worst_cell % kStandardBetaCount] : 0.0;
    if (so.worst_relative_std_error > worst) {
      worst = so.worst_relative_std_error;
      worst_alpha = tables[a].observation_angle_deg;
      worst_tan = tan_w;
      worst_beta = beta_w;
    }
    at_budget += so.cells_at_budget;
    paths += so.total_paths;
    seconds += so.seconds;
    rho_error = std::max(rho_error, so.rho_surf_correction_max_std_error);
    per_table.push_back({{"observation_angle_deg", tables[a].observation_angle_deg},
                         {"worst_relative_stderr", so.worst_relative_std_error},
                         {"worst_tan_gamma", tan_w},
                         {"worst_beta_deg", beta_w},
                         {"cells_at_budget", so.cells_at_budget},
                         {"total_paths", so.total_paths},
                         {"seconds", so.seconds},
                         {"rho_surf_correction_observer", so.rho_surf_correction_observer}});
  }
  require_finite(value, "/rtable/terms/second_order");
  require_finite(error, "/rtable/terms/second_order_stderr");
  h5::Dataset d = h5::write_dataset(terms, "second_order", shape, value.data());
  d.set_units("sr^-1");
  attach3(d);
  d.set_attribute("worst_relative_stderr", std::max(0.0, worst));
  d.set_attribute("worst_observation_angle_deg", worst_alpha);
  d.set_attribute("worst_tan_gamma", worst_tan);
  d.set_attribute("worst_beta_deg", worst_beta);
  d.set_attribute("cells_at_budget", at_budget);
  d.set_attribute("total_paths", paths);
  d.set_attribute("seconds", seconds);
  d.set_attribute("target_relative", settings.relative);
  d.set_attribute("target_absolute", settings.absolute);
  d.set_attribute("max_paths", static_cast<std::int64_t>(settings.max_paths));
  d.set_attribute("rho_surf_correction_max_stderr", rho_error);
  d.set_attribute("summary_json", per_table.dump());
  h5::Dataset e = h5::write_dataset(terms, "second_order_stderr", shape, error.data());
  e.set_units("sr^-1");
  attach3(e);
}

// The datasets of /rtable/spectral: wavelengths (a scale), weights, the inputs and r at each wavelength.
void write_spectral_datasets(const h5::Group& root, const std::vector<double>& lambda, const std::vector<double>& weight,
                 const std::vector<std::pair<const char*, const std::vector<double>*>>& inputs,
                 const std::vector<double>& r, size_t na) {
  const size_t nl = lambda.size();
  const h5::Group rt = root.open_group("rtable");
  const h5::Group g = rt.create_group("spectral");
  const h5::Dataset d_l = write_scale_1d(g, "wavelength_nm", lambda, "nm");
  h5::Dataset d_w = h5::write_dataset(g, "weight", {nl}, weight.data());
  d_w.set_units("1");
  h5::attach_scale(d_w, 0, d_l);
  for (const auto& [name, values] : inputs) {
    h5::Dataset d = h5::write_dataset(g, name, {nl}, values->data());
    d.set_units("1");
    h5::attach_scale(d, 0, d_l);
  }
  h5::Dataset d_r = h5::write_dataset(g, "r", {nl, na, kStandardTanCount, kStandardBetaCount}, r.data());
  d_r.set_units("sr^-1");
  h5::attach_scale(d_r, 0, d_l);
  h5::attach_scale(d_r, 1, rt.open_dataset("observation_angle_deg"));
  h5::attach_scale(d_r, 2, rt.open_dataset("tan_gamma"));
  h5::attach_scale(d_r, 3, rt.open_dataset("beta_deg"));
}
}  // namespace

void write_rtable_group(const h5::Group& root, const std::vector<RTable>& tables, const SecondOrderSettings& second) {
  const h5::Group g = root.create_group("rtable");
  const size_t na = tables.size(), nt = kStandardTanCount, nb = kStandardBetaCount;
  std::vector<double> angles(na), r(na * nt * nb), rough(na * nt * nb), volume(na * nt * nb);
  std::vector<double> q0(na), qd(na), s1(na), s2(na), q0x(na), qdx(na);
  nlohmann::json classes = nlohmann::json::array();
  for (size_t a = 0; a < na; ++a) {
    const RTable& t = tables[a];
    angles[a] = t.observation_angle_deg;
    std::copy(t.r.begin(), t.r.end(), r.begin() + a * nt * nb);
    std::copy(t.rough.begin(), t.rough.end(), rough.begin() + a * nt * nb);
    std::copy(t.volume.begin(), t.volume.end(), volume.begin() + a * nt * nb);
    q0[a] = t.integrals.Q0;
    qd[a] = t.integrals.Qd;
    s1[a] = t.integrals.S1;
    s2[a] = t.integrals.S2;
    q0x[a] = t.exact.Q0;
    qdx[a] = t.exact.Qd;
    classes.push_back({{"observation_angle_deg", t.observation_angle_deg},
                       {"R", t.integrals.class_R},
                       {"N", t.integrals.class_N},
                       {"C", t.integrals.class_C}});
  }
  require_finite(r, "/rtable/r");
  const std::vector<hsize_t> shape{na, nt, nb};
  const h5::Dataset d_alpha = write_scale_1d(g, "observation_angle_deg", angles, "deg");
  const h5::Dataset d_tan = write_scale_1d(g, "tan_gamma", kStandardTanGamma, "1");
  const h5::Dataset d_beta = write_scale_1d(g, "beta_deg", kStandardBetaDeg, "deg");
  auto attach3 = [&](const h5::Dataset& d) {
    h5::attach_scale(d, 0, d_alpha);
    h5::attach_scale(d, 1, d_tan);
    h5::attach_scale(d, 2, d_beta);
  };
  h5::Dataset d_r = h5::write_dataset(g, "r", shape, r.data());
  d_r.set_units("sr^-1");
  attach3(d_r);
  const h5::Group terms = g.create_group("terms");
  for (auto [name, data] : {std::pair{"rough", &rough}, std::pair{"volume", &volume}}) {
    h5::Dataset d = h5::write_dataset(terms, name, shape, data->data());
    d.set_units("sr^-1");
    attach3(d);
  }
  write_second_order_terms(terms, tables, second, shape, attach3);
  const std::vector<unsigned char> mask = standard_tabulated_mask();
  const std::vector<std::uint8_t> mask8(mask.begin(), mask.end());
  h5::Dataset d_mask = h5::write_dataset(g, "tabulated", {nt, nb}, mask8.data());
  h5::attach_scale(d_mask, 0, d_tan);
  h5::attach_scale(d_mask, 1, d_beta);
  for (auto [name, data, units] : {std::tuple{"Q0", &q0, "sr^-1"}, std::tuple{"Qd", &qd, "sr^-1"},
                                   std::tuple{"S1", &s1, "1"}, std::tuple{"S2", &s2, "1"},
                                   std::tuple{"Q0_exact", &q0x, "sr^-1"}, std::tuple{"Qd_exact", &qdx, "sr^-1"}}) {
    h5::Dataset d = write_1d(g, name, *data, units);
    h5::attach_scale(d, 0, d_alpha);
  }
  g.set_attribute("class_R", tables.front().integrals.class_R);
  g.set_attribute("class_N", tables.front().integrals.class_N);
  g.set_attribute("class_C", tables.front().integrals.class_C);
  g.set_attribute("classes_json", classes.dump());
}


void write_spectral_rtable_group(const h5::Group& root, const SpectralRTables& s) {
  const size_t nl = s.wavelength_nm.size(), na = s.tables.empty() ? 0 : s.tables.front().size();
  const size_t nc = kStandardTanCount * kStandardBetaCount;
  std::vector<double> r(nl * na * nc);
  for (size_t l = 0; l < nl; ++l)
    for (size_t a = 0; a < na; ++a)
      std::copy(s.tables[l][a].r.begin(), s.tables[l][a].r.end(), r.begin() + (l * na + a) * nc);
  std::vector<std::pair<const char*, const std::vector<double>*>> inputs;
  if (s.index_is_spectral()) inputs = {{"n", &s.n}, {"k", &s.k}};
  inputs.push_back({"alpha_v", &s.alpha_v});
  write_spectral_datasets(root, s.wavelength_nm, s.weight, inputs, r, na);
  const h5::Group g = root.open_group("rtable").open_group("spectral");
  g.set_attribute("method", s.method);
  if (s.alpha_v_effective) g.set_attribute("alpha_v_effective", *s.alpha_v_effective);
  if (!s.index_is_spectral()) return;
  g.set_attribute("volume_step_nm", s.volume_step_nm);
  if (!s.volume_wavelength_nm.empty()) g.set_attribute("volume_wavelength_nm", s.volume_wavelength_nm);
  g.set_attribute("error_estimate", s.error_estimate);
  g.set_attribute("distinct_models", static_cast<std::int64_t>(s.distinct_models));
  g.set_attribute("rho_surf_tables", static_cast<std::int64_t>(s.rho_surf_tables));
}

}  // namespace rb
