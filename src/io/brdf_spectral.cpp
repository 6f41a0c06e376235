#include "io/brdf_spectral.h"

#include <optional>
#include <utility>
#include <vector>

#include "io/scene_spectral.h"

namespace rb {

bool wants_spectral_brdf(const Scene& scene) {
  if (!scene_is_spectral(scene) || scene_has_spectral_index(scene) || !scene.spectral->alpha_v) return false;
  const auto& j = scene.source;
  if (!j.contains("outputs") || !j["outputs"].contains("brdf")) return false;
  const auto& b = j["outputs"]["brdf"];
  return b.contains("spectral") && b["spectral"].get<bool>();
}

bool write_spectral_brdf(const h5::Group& root, const Scene& scene, const std::string& grid) {
  const Spectrum& alpha = *scene.spectral->alpha_v;
  const double eff = scene.surface.alpha_v;
  if (!(eff > 0)) return false;
  const size_t nl = alpha.wavelength_nm.size();
  std::vector<double> scale(nl);
  for (size_t l = 0; l < nl; ++l) scale[l] = alpha.value[l] / eff;
  const std::vector<double> weight = photometric_weights(alpha.wavelength_nm, scene.spectral->source);
  const h5::Group g = root.open_group(grid).create_group("spectral");
  h5::Dataset d_l = h5::write_dataset(g, "wavelength_nm", {nl}, alpha.wavelength_nm.data());
  d_l.set_units("nm");
  h5::make_scale(d_l, "wavelength_nm");
  const std::vector<std::pair<const char*, const std::vector<double>*>> columns{
      {"alpha_v", &alpha.value}, {"volume_scale", &scale}, {"weight", &weight}};
  for (const auto& [name, data] : columns) {
    h5::Dataset d = h5::write_dataset(g, name, {nl}, data->data());
    d.set_units("1");
    h5::attach_scale(d, 0, d_l);
  }
  g.set_attribute("alpha_v_effective", eff);
  g.set_attribute("reconstruction",
                  "q(lambda) = /" + grid + "/q + (volume_scale(lambda) - 1) * /" + grid + "/terms/volume");
  return true;
}

}  // namespace rb
