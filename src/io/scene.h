#pragma once
// Scene files: JSON validated against schemas/scene.schema.json (unknown keys rejected), then checked for
// the constraints a schema cannot say (alpha_s + 4 alpha_sc / s^2 <= 1). Errors are reported as SceneError
// with one message that names the field and its allowed range.
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "grids/second_order_terms.h"
#include "model/embrechts.h"
#include "model/slope_distribution.h"

namespace rb {

struct SpectralSurface;  // io/scene_spectral.h

struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RTableRequest {
  std::vector<double> observation_angles_deg{1.0};
};
struct BrdfRequest {
  double theta_step_deg = 0.5;
  double phi_step_deg = 1.0;
};

struct Scene {
  std::string name = "default";
  SurfaceParams surface;
  // surface.slopes: the slope distribution of eq. (5); null means the Gaussian of surface.s. When a scene gives
  // slopes but no surface.s, surface.s is recorded as 2 sqrt(alpha_sc_ref) (the Gaussian s with the same
  // alpha_sc_ref = (pi/4) w(0)).
  std::shared_ptr<const SlopeDistribution> slopes;
  std::optional<RTableRequest> rtable;
  std::optional<BrdfRequest> brdf;
  double tolerance = 1e-6;
  int threads = 0;
  unsigned long long seed = 1;
  // The spectral inputs (io/scene_spectral.h): null when nothing in the scene is spectral. With a spectral n or k,
  // surface.ior holds their photometric averages (for /surface only; results use the spectra).
  std::shared_ptr<const SpectralSurface> spectral;
  SecondOrderSettings second_order;  // accuracy.second_order (off unless enabled); its seed is `seed`
  // True when the user chose second order on or off explicitly (accuracy.second_order.enabled given, or the
  // command line asked); then the effect planner (plan/effect_plan.h) keeps the choice.
  bool second_order_explicit = false;
  // accuracy.effects = "auto": the effect planner decides every effect from its estimated size, second order
  // included when the scene does not mention it; "requested" (default, false): effects as the scene asks.
  bool auto_effects = false;
  nlohmann::json source;  // the scene as given (after defaults), for provenance
};

// The built-in default surface: a dry asphalt-like road surface (see README, "Default surface").
Scene default_scene();

// Parse and validate scene text; `origin` names the source in messages (a file name).
Scene parse_scene(const std::string& text, const std::string& origin);
Scene load_scene_file(const std::string& path);

// A surface.slopes object (valid against the schema's "slopes" definition) as a distribution. default_s is
// surface.s (the s of gaussian and student_t slopes that give none); `where` names the object in messages,
// e.g. "scene.json: surface.slopes". Throws SceneError naming the field for what the schema cannot say (keys
// that do not belong to the type, lengths, sample order).
std::shared_ptr<const SlopeDistribution> slopes_from_json(const nlohmann::json& j, std::optional<double> default_s,
                                                          const std::string& where);

// The EmbrechtsModel of a scene (its surface and slopes).
std::shared_ptr<EmbrechtsModel> make_model(const Scene& scene);
// accuracy.second_order of a scene's JSON (already validated against the schema), with the scene's seed.
// Absent: disabled. Present without "enabled": enabled.
SecondOrderSettings parse_second_order(const nlohmann::json& scene_json, unsigned long long seed);

// The schema text (compiled in from schemas/scene.schema.json at build time is not needed: it is read from the
// source tree or the install prefix); exposed for tests.
const nlohmann::json& scene_schema();

}  // namespace rb
