#include "io/rtable_spectral.h"

#include <cstdint>
#include <optional>
#include <stdexcept>

#include "grids/standard_grid.h"
#include "io/scene_spectral.h"

namespace rb {

bool wants_spectral_rtable(const Scene& scene) {
  const auto& j = scene.source;
  if (!scene_is_spectral(scene)) return false;
  if (!j.contains("outputs") || !j["outputs"].contains("rtable")) return false;
  const auto& r = j["outputs"]["rtable"];
  return r.contains("spectral") && r["spectral"].get<bool>();
}

namespace {
void write_group(const h5::Group& root, const std::vector<double>& lambda, const std::vector<double>& weight,
                 const std::vector<std::pair<const char*, const std::vector<double>*>>& inputs,
                 const std::vector<double>& r, size_t na) {
  const size_t nl = lambda.size();
  const h5::Group rt = root.open_group("rtable");
  const h5::Group g = rt.create_group("spectral");
  h5::Dataset d_l = h5::write_dataset(g, "wavelength_nm", {nl}, lambda.data());
  d_l.set_units("nm");
  h5::make_scale(d_l, "wavelength_nm");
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

bool write_spectral_rtables(const h5::Group& root, const Scene& scene, const std::vector<RTable>& tables,
                            const SpectralRTables* per_wavelength) {
  const size_t na = tables.size(), nc = kStandardTanCount * kStandardBetaCount;
  if (scene_has_spectral_index(scene)) {
    if (!per_wavelength) throw std::logic_error("write_spectral_rtables: a spectral n or k needs the job's tables");
    const SpectralRTables& s = *per_wavelength;
    const size_t nl = s.wavelength_nm.size();
    std::vector<double> r(nl * na * nc);
    for (size_t l = 0; l < nl; ++l)
      for (size_t a = 0; a < na; ++a)
        std::copy(s.tables[l][a].r.begin(), s.tables[l][a].r.end(), r.begin() + (l * na + a) * nc);
    write_group(root, s.wavelength_nm, s.weight, {{"n", &s.n}, {"k", &s.k}, {"alpha_v", &s.alpha_v}}, r, na);
    const h5::Group g = root.open_group("rtable").open_group("spectral");
    g.set_attribute("method", std::string("spectral n or k: rough term computed at each wavelength, volume term "
                                          "computed at volume_wavelength_nm and interpolated (cubic within the pieces between the given wavelengths)"));
    g.set_attribute("volume_step_nm", s.volume_step_nm);
    if (!s.volume_wavelength_nm.empty()) g.set_attribute("volume_wavelength_nm", s.volume_wavelength_nm);
    g.set_attribute("error_estimate", s.error_estimate);
    g.set_attribute("distinct_models", static_cast<std::int64_t>(s.distinct_models));
    g.set_attribute("rho_surf_tables", static_cast<std::int64_t>(s.rho_surf_tables));
    return true;
  }
  std::optional<Spectrum> spec;
  const double eff = scene_alpha_v(scene.source, "scene", &spec);
  if (!spec || !(eff > 0)) return false;
  const size_t nl = spec->wavelength_nm.size();
  std::vector<double> r(nl * na * nc);
  for (size_t l = 0; l < nl; ++l) {
    const double scale = spec->value[l] / eff;
    for (size_t a = 0; a < na; ++a)
      for (size_t c = 0; c < nc; ++c) r[(l * na + a) * nc + c] = tables[a].rough[c] + tables[a].volume[c] * scale;
  }
  const Spectrum source = scene_light_source(scene.source, "scene");
  write_group(root, spec->wavelength_nm, photometric_weights(spec->wavelength_nm, source), {{"alpha_v", &spec->value}},
              r, na);
  const h5::Group g = root.open_group("rtable").open_group("spectral");
  g.set_attribute("alpha_v_effective", eff);
  g.set_attribute("method", std::string("linear in alpha_v: r(lambda) = rough + volume alpha_v(lambda) / alpha_v_effective"));
  return true;
}

}  // namespace rb
