// JSON -> Scene: schema validation, then every key into its typed field, then the checks a schema cannot state.
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "scene/json_checks.h"
#include "scene/scene.h"
#include "scene/scene_spectral.h"
#include "scene/schema.h"
#include "scene/slopes_json.h"
#include "storage/input_file.h"

namespace rb {

namespace {

// The JSON of a scene, with what a parser would otherwise accept silently refused: nesting deeper than a scene
// needs (which would also make the schema validation slow), and a key given twice in one object (JSON leaves
// the meaning open; nlohmann keeps the last).
nlohmann::json parse_scene_json(const std::string& text, const std::string& origin) {
  JsonParseLimits limits;
  limits.max_depth = kMaxSceneDepth;
  return parse_json_checked(text, limits, [&](const std::string& m) { throw SceneError(origin + ": " + m); });
}

double get_or(const nlohmann::json& j, const char* key, double fallback) {
  return j.contains(key) ? j[key].get<double>() : fallback;
}

// surface.volume (valid against the schema's "volume" definition): the keys that belong to its type.
VolumeLobe parse_volume_lobe(const nlohmann::json& v, const std::string& origin) {
  VolumeLobe lobe;
  lobe.type = *volume_lobe_from_name(v["type"].get<std::string>());
  const bool rough = lobe.type == VolumeLobeType::rough_diffuse;
  if (rough && !v.contains("roughness"))
    throw SceneError(origin + ": surface.volume.roughness: missing (volume of type rough_diffuse needs: type, roughness)");
  if (!rough && v.contains("roughness"))
    throw SceneError(origin + ": surface.volume.roughness: not a parameter of volume of type lambertian "
                              "(allowed keys: type, single_scattering, phase_asymmetry)");
  if (rough) lobe.roughness = v["roughness"].get<double>();
  lobe.single_scattering = get_or(v, "single_scattering", 0.0);
  lobe.phase_asymmetry = get_or(v, "phase_asymmetry", 0.0);
  return lobe;
}

// surface: index (numbers or photometric averages of spectra), slopes, amplitudes, shadowing, volume lobe.
void parse_surface(const nlohmann::json& j, const std::string& origin, Scene& scene) {
  if (!j.contains("surface")) throw SceneError(origin + ": surface: missing (required: surface with n and s)");
  const auto& s = j["surface"];
  const SpectralSurface* sp = scene.spectral.get();
  const Spectrum& source = scene.light_source.spectrum;
  scene.surface.ior = {sp && sp->n ? photometric_average(*sp->n, source) : s["n"].get<double>(),
                       sp && sp->k ? photometric_average(*sp->k, source) : get_or(s, "k", 0.0)};
  std::optional<double> surface_s;
  if (s.contains("s")) surface_s = s["s"].get<double>();
  if (s.contains("slopes")) {
    scene.slopes = slopes_from_json(s["slopes"], surface_s, origin + ": surface.slopes");
  } else if (!surface_s) {
    throw SceneError(origin + ": surface.s: missing (required unless surface.slopes is given)");
  }
  const double alpha_sc_ref =
      scene.slopes ? scene.slopes->energy_consistent_alpha_sc() : 0.25 * *surface_s * *surface_s;
  if (!(std::isfinite(alpha_sc_ref) && alpha_sc_ref > 0.0))
    throw SceneError(origin + ": surface.slopes: the density at slope 0 is not a positive finite number after "
                              "normalisation (alpha_sc_ref = " + std::to_string(alpha_sc_ref) +
                     "; allowed: a density that can be normalised, w(0) > 0)");
  scene.surface_s_given = surface_s.has_value();
  scene.surface.s = surface_s ? *surface_s : 2.0 * std::sqrt(alpha_sc_ref);
  scene.surface.alpha_s = get_or(s, "alpha_s", 0.0);
  // A spectral alpha_v enters through its photometric average (exact: the volume term is linear in it).
  scene.surface.alpha_v = sp && sp->alpha_v ? photometric_average(*sp->alpha_v, source) : get_or(s, "alpha_v", 0.0);
  if (s.contains("alpha_sc")) scene.surface.alpha_sc = s["alpha_sc"].get<double>();
  if (s.contains("shadowing")) scene.surface.shadowing = *shadowing_from_name(s["shadowing"].get<std::string>());
  if (s.contains("volume")) scene.surface.volume = parse_volume_lobe(s["volume"], origin);
  const std::string problem = validate_surface(scene.surface, alpha_sc_ref);
  if (!problem.empty()) throw SceneError(origin + ": " + problem);
}

void parse_outputs(const nlohmann::json& j, Scene& scene) {
  if (j.contains("outputs")) {
    const auto& o = j["outputs"];
    if (o.contains("rtable")) {
      RTableRequest r;
      const auto& rj = o["rtable"];
      if (rj.contains("observation_angles_deg"))
        r.observation_angles_deg = rj["observation_angles_deg"].get<std::vector<double>>();
      r.spectral = rj.value("spectral", false);
      scene.rtable = r;
    }
    if (o.contains("brdf")) {
      BrdfRequest b;
      const auto& bj = o["brdf"];
      if (bj.contains("theta_step_deg")) b.theta_step_deg = bj["theta_step_deg"].get<double>();
      if (bj.contains("phi_step_deg")) b.phi_step_deg = bj["phi_step_deg"].get<double>();
      b.spectral = bj.value("spectral", false);
      scene.brdf = b;
    }
  }
  if (!scene.rtable && !scene.brdf) scene.rtable = RTableRequest{};
}

// accuracy: tolerance, effect policy and accuracy.second_order (absent: off; present without "enabled": on).
void parse_accuracy(const nlohmann::json& j, Scene& scene) {
  SecondOrderSettings& so = scene.second_order;
  so.seed = scene.seed;
  if (!j.contains("accuracy")) return;
  const auto& acc = j["accuracy"];
  scene.tolerance = get_or(acc, "tolerance", scene.tolerance);
  scene.auto_effects = acc.value("effects", std::string("requested")) == "auto";
  if (!acc.contains("second_order")) return;
  const auto& a = acc["second_order"];
  scene.second_order_given = true;
  scene.second_order_explicit = a.contains("enabled");
  so.enabled = a.value("enabled", true);
  so.absolute = get_or(a, "absolute", so.absolute);
  so.relative = get_or(a, "relative", so.relative);
  so.min_paths = a.value("min_paths", so.min_paths);
  so.max_paths = a.value("max_paths", so.max_paths);
  so.rho_nodes = a.value("rho_surf_nodes", so.rho_nodes);
  so.rho_paths = a.value("rho_surf_paths", so.rho_paths);
  so.brdf = a.value("brdf", so.brdf);
  so.field_min_paths = a.value("field_min_paths", so.field_min_paths);
  if (so.min_paths > so.max_paths) so.min_paths = so.max_paths;
  if (so.field_min_paths > so.max_paths) so.field_min_paths = so.max_paths;
}

// What the model cannot (yet) do with a spectral index: said rather than silently averaged.
void check_spectral_index_limits(const Scene& scene, const std::string& origin) {
  if (!scene_has_spectral_index(scene)) return;
  if (scene.second_order.enabled)
    throw SceneError(origin + ": accuracy.second_order: not available with a spectral surface.n or surface.k "
                              "(allowed: scalar n and k, or no second order)");
  if (scene.slopes && !scene.slopes->is_isotropic())
    throw SceneError(origin + ": surface.slopes: anisotropic slopes are not available with a spectral surface.n "
                              "or surface.k (allowed: isotropic slopes, or scalar n and k)");
}

}  // namespace

Scene default_scene() {
  Scene scene;
  scene.name = "default: dry asphalt-like road surface";
  scene.surface.ior = {1.5, 0.0};
  scene.surface.s = 0.55;
  scene.surface.alpha_s = 0.0;
  scene.surface.alpha_v = 0.25;
  scene.light_source.spectrum = cie_illuminant_a();
  scene.rtable = RTableRequest{};
  return scene;
}

Scene parse_scene(const std::string& text, const std::string& origin) {
  const nlohmann::json j = parse_scene_json(text, origin);
  validate_scene_json(j, origin);

  Scene scene;
  scene.given = j;
  scene.name = j.value("name", std::string("unnamed"));
  scene.threads = j.value("threads", 0);
  scene.seed = j.value("seed", 1ULL);
  scene.light_source = parse_light_source(j, origin);
  scene.spectral = parse_spectral_surface(j, scene.light_source, origin);
  parse_surface(j, origin, scene);
  parse_outputs(j, scene);
  parse_accuracy(j, scene);
  check_spectral_index_limits(scene, origin);
  return scene;
}

Scene load_scene_file(const std::string& path) {
  std::string text;
  try {
    text = read_regular_file(path, kMaxSceneBytes, "scene file");
  } catch (const InputFileError& e) {
    throw SceneError(e.what());
  }
  return parse_scene(text, path);
}

}  // namespace rb
