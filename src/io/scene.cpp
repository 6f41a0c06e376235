#include "io/scene.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>

#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validator.hpp>

#include "io/scene_spectral.h"
#include "model/anisotropic_gaussian_slopes.h"
#include "model/gaussian_slopes.h"
#include "model/geometry.h"
#include "model/mixture_slopes.h"
#include "model/student_t_slopes.h"
#include "model/tabulated_slopes.h"
#include "schema_text.h"

namespace rb {

const nlohmann::json& scene_schema() {
  static const nlohmann::json schema = nlohmann::json::parse(kSceneSchemaText);
  return schema;
}

namespace {

const valijson::Schema& compiled_schema() {
  static const std::unique_ptr<valijson::Schema> schema = [] {
    auto s = std::make_unique<valijson::Schema>();
    valijson::SchemaParser parser;
    valijson::adapters::NlohmannJsonAdapter adapter(scene_schema());
    parser.populateSchema(adapter, *s);
    return s;
  }();
  return *schema;
}

// valijson's context is like ["<root>", "[surface]", "[n]"]: turn it into "surface.n".
std::string field_path(const std::vector<std::string>& context) {
  std::string out;
  for (const auto& c : context) {
    if (c == "<root>") continue;
    std::string part = c;
    if (part.size() >= 2 && part.front() == '[' && part.back() == ']') part = part.substr(1, part.size() - 2);
    if (!part.empty() && part.front() == '"' && part.back() == '"') part = part.substr(1, part.size() - 2);
    if (!out.empty()) out += '.';
    out += part;
  }
  return out.empty() ? "(top level)" : out;
}

// What the schema allows for a field, in words, for the message.
std::string allowed_range(const std::string& path) {
  const nlohmann::json* node = &scene_schema();
  std::stringstream ss(path);
  std::string key;
  // A "$ref": "#/definitions/<name>" (the slope distributions) continues in the definition.
  auto resolve = [&](const nlohmann::json* n) {
    while (n->contains("$ref") && (*n)["$ref"].is_string()) {
      const std::string ref = (*n)["$ref"].get<std::string>();
      const std::string prefix = "#/definitions/";
      if (ref.rfind(prefix, 0) != 0 || !scene_schema()["definitions"].contains(ref.substr(prefix.size()))) break;
      n = &scene_schema()["definitions"][ref.substr(prefix.size())];
    }
    return n;
  };
  while (std::getline(ss, key, '.')) {
    node = resolve(node);
    if (!key.empty() && std::all_of(key.begin(), key.end(), [](char c) { return c >= '0' && c <= '9'; }) &&
        node->contains("items")) {
      node = &(*node)["items"];  // an array index
      continue;
    }
    if (node->contains("properties") && (*node)["properties"].contains(key)) {
      node = &(*node)["properties"][key];
    } else if (node->contains("items")) {
      node = &(*node)["items"];
      if (node->contains("properties") && (*node)["properties"].contains(key)) node = &(*node)["properties"][key];
    } else {
      return {};
    }
  }
  node = resolve(node);
  std::vector<std::string> parts;
  if (node->contains("type")) parts.push_back("type " + (*node)["type"].get<std::string>());
  if (node->contains("minimum")) parts.push_back(">= " + (*node)["minimum"].dump());
  if (node->contains("exclusiveMinimum")) parts.push_back("> " + (*node)["exclusiveMinimum"].dump());
  if (node->contains("maximum")) parts.push_back("<= " + (*node)["maximum"].dump());
  if (node->contains("exclusiveMaximum")) parts.push_back("< " + (*node)["exclusiveMaximum"].dump());
  if (node->contains("enum")) parts.push_back("one of " + (*node)["enum"].dump());
  if (node->contains("properties") && node->value("additionalProperties", true) == false) {
    std::string keys;
    for (auto it = (*node)["properties"].begin(); it != (*node)["properties"].end(); ++it)
      keys += (keys.empty() ? "" : ", ") + it.key();
    parts.push_back("keys: " + keys);
  }
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : ", ") + p;
  return out;
}

double get_or(const nlohmann::json& j, const char* key, double fallback) {
  return j.contains(key) ? j[key].get<double>() : fallback;
}

}  // namespace

std::shared_ptr<const SlopeDistribution> slopes_from_json(const nlohmann::json& j, std::optional<double> default_s,
                                                          const std::string& where) {
  const std::string type = j.at("type").get<std::string>();
  // The keys each type takes (the schema lists the union, with additionalProperties false).
  static const std::vector<std::pair<std::string, std::vector<std::string>>> keys = {
      {"gaussian", {"type", "s"}},
      {"anisotropic_gaussian", {"type", "s_x", "s_y", "orientation_deg"}},
      {"student_t", {"type", "s", "shape"}},
      {"mixture", {"type", "weights", "components"}},
      {"tabulated", {"type", "slope", "density"}},
  };
  std::vector<std::string> allowed;
  for (const auto& [t, k] : keys)
    if (t == type) allowed = k;
  std::string list;
  for (const auto& k : allowed) list += (list.empty() ? "" : ", ") + k;
  for (auto it = j.begin(); it != j.end(); ++it)
    if (std::find(allowed.begin(), allowed.end(), it.key()) == allowed.end())
      throw SceneError(where + "." + it.key() + ": not a parameter of slopes of type " + type + " (allowed keys: " + list + ")");
  auto need = [&](const char* key) -> const nlohmann::json& {
    if (!j.contains(key))
      throw SceneError(where + "." + key + ": missing (slopes of type " + type + " need: " + list + ")");
    return j[key];
  };
  auto s_or_default = [&]() {
    if (j.contains("s")) return j["s"].get<double>();
    if (!default_s) throw SceneError(where + ".s: missing (give slopes.s or surface.s)");
    return *default_s;
  };
  if (type == "gaussian") return std::make_shared<GaussianSlopes>(s_or_default());
  if (type == "anisotropic_gaussian")
    return std::make_shared<AnisotropicGaussianSlopes>(need("s_x").get<double>(), need("s_y").get<double>(),
                                                       deg_to_rad(get_or(j, "orientation_deg", 0.0)));
  if (type == "student_t") return std::make_shared<StudentTSlopes>(s_or_default(), need("shape").get<double>());
  if (type == "mixture") {
    const auto weights = need("weights").get<std::vector<double>>();
    const auto& comps = need("components");
    if (weights.size() != comps.size())
      throw SceneError(where + ".weights: " + std::to_string(weights.size()) + " weights for " +
                       std::to_string(comps.size()) + " components (allowed: one weight per component)");
    double total = 0.0;
    for (double w : weights) total += w;
    if (!(total > 0.0)) throw SceneError(where + ".weights: sum is 0 (allowed: weights >= 0 with a positive sum)");
    std::vector<std::shared_ptr<const SlopeDistribution>> parts;
    for (size_t k = 0; k < comps.size(); ++k)
      parts.push_back(slopes_from_json(comps[k], default_s, where + ".components[" + std::to_string(k) + "]"));
    return std::make_shared<MixtureSlopes>(weights, std::move(parts));
  }
  if (type == "tabulated") {
    const auto slope = need("slope").get<std::vector<double>>();
    const auto density = need("density").get<std::vector<double>>();
    const std::string problem = TabulatedSlopes::validate(slope, density);
    if (!problem.empty()) throw SceneError(where + ": " + problem);
    return std::make_shared<TabulatedSlopes>(slope, density);
  }
  throw SceneError(where + ".type: unknown slope distribution '" + type + "'");
}

std::shared_ptr<EmbrechtsModel> make_model(const Scene& scene) {
  return scene.slopes ? std::make_shared<EmbrechtsModel>(scene.surface, scene.slopes)
                      : std::make_shared<EmbrechtsModel>(scene.surface);
}

Scene default_scene() {
  Scene scene;
  scene.name = "default: dry asphalt-like road surface";
  scene.surface.ior = {1.5, 0.0};
  scene.surface.s = 0.55;
  scene.surface.alpha_s = 0.0;
  scene.surface.alpha_v = 0.25;
  scene.rtable = RTableRequest{};
  scene.source = {{"name", scene.name},
                  {"surface", {{"n", 1.5}, {"k", 0.0}, {"s", scene.surface.s}, {"alpha_s", 0.0}, {"alpha_v", 0.25}}},
                  {"outputs", {{"rtable", {{"observation_angles_deg", {1.0}}}}}}};
  return scene;
}

Scene parse_scene(const std::string& text, const std::string& origin) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    // parse_error, and out_of_range for a number beyond double ("1e400"): both are malformed input.
    throw SceneError(origin + ": malformed JSON: " + e.what());
  }
  valijson::Validator validator;
  valijson::ValidationResults results;
  valijson::adapters::NlohmannJsonAdapter target(j);
  if (!validator.validate(compiled_schema(), target, &results)) {
    // Report the deepest error: it names the field itself rather than its enclosing object.
    valijson::ValidationResults::Error err, best;
    size_t depth = 0;
    bool first = true;
    while (results.popError(err)) {
      if (first || err.context.size() > depth) {
        best = err;
        depth = err.context.size();
        first = false;
      }
    }
    const std::string path = field_path(best.context);
    std::string msg = origin + ": " + path + ": " + best.description;
    const std::string range = allowed_range(path);
    if (!range.empty()) msg += " (allowed: " + range + ")";
    throw SceneError(msg);
  }

  Scene scene;
  scene.source = j;
  scene.name = j.value("name", std::string("unnamed"));
  if (!j.contains("surface")) throw SceneError(origin + ": surface: missing (required: surface with n and s)");
  const auto& s = j["surface"];
  // n and k may be spectra (io/scene_spectral.h): the scalar index is then their photometric average.
  scene.spectral = scene_spectral_surface(j, origin);
  {
    const SpectralSurface* sp = scene.spectral.get();
    const double n = sp && sp->n ? photometric_average(*sp->n, sp->source) : s["n"].get<double>();
    const double k = sp && sp->k ? photometric_average(*sp->k, sp->source) : get_or(s, "k", 0.0);
    scene.surface.ior = {n, k};
  }
  std::optional<double> surface_s;
  if (s.contains("s")) surface_s = s["s"].get<double>();
  if (s.contains("slopes")) {
    scene.slopes = slopes_from_json(s["slopes"], surface_s, origin + ": surface.slopes");
  } else if (!surface_s) {
    throw SceneError(origin + ": surface.s: missing (required unless surface.slopes is given)");
  }
  const double alpha_sc_ref =
      scene.slopes ? scene.slopes->energy_consistent_alpha_sc() : 0.25 * *surface_s * *surface_s;
  scene.surface.s = surface_s ? *surface_s : 2.0 * std::sqrt(alpha_sc_ref);
  scene.surface.alpha_s = get_or(s, "alpha_s", 0.0);
  scene.surface.alpha_v = scene_alpha_v(j, origin);  // a number, or a spectrum weighted photometrically
  if (s.contains("alpha_sc")) scene.surface.alpha_sc = s["alpha_sc"].get<double>();
  if (s.contains("shadowing")) scene.surface.shadowing = *shadowing_from_name(s["shadowing"].get<std::string>());
  const std::string problem = validate_surface(scene.surface, alpha_sc_ref);
  if (!problem.empty()) throw SceneError(origin + ": " + problem);

  if (j.contains("outputs")) {
    const auto& o = j["outputs"];
    if (o.contains("rtable")) {
      RTableRequest r;
      if (o["rtable"].contains("observation_angles_deg"))
        r.observation_angles_deg = o["rtable"]["observation_angles_deg"].get<std::vector<double>>();
      scene.rtable = r;
    }
    if (o.contains("brdf")) {
      BrdfRequest b;
      b.theta_step_deg = get_or(o["brdf"], "theta_step_deg", b.theta_step_deg);
      b.phi_step_deg = get_or(o["brdf"], "phi_step_deg", b.phi_step_deg);
      scene.brdf = b;
    }
  }
  if (!scene.rtable && !scene.brdf) scene.rtable = RTableRequest{};
  // outputs.brdf with anisotropic slopes: `roadbrdf grid` writes the 4D grid (grids/brdf_grid4d.h) instead of
  // the 3D one, whose single model azimuth assumes isotropy (see needs_4d_grid).
  if (j.contains("accuracy")) scene.tolerance = get_or(j["accuracy"], "tolerance", scene.tolerance);
  scene.threads = j.value("threads", 0);
  scene.seed = j.value("seed", 1ULL);
  scene.second_order = parse_second_order(j, scene.seed);
  if (scene_has_spectral_index(scene)) {
    // Not (yet) evaluated per wavelength: say so rather than silently use the averaged index.
    if (scene.second_order.enabled)
      throw SceneError(origin + ": accuracy.second_order: not available with a spectral surface.n or surface.k "
                                "(allowed: scalar n and k, or no second order)");
    if (scene.slopes && !scene.slopes->is_isotropic())
      throw SceneError(origin + ": surface.slopes: anisotropic slopes are not available with a spectral surface.n "
                                "or surface.k (allowed: isotropic slopes, or scalar n and k)");
  }
  scene.second_order_explicit = j.contains("accuracy") && j["accuracy"].contains("second_order") &&
                                j["accuracy"]["second_order"].contains("enabled");
  scene.auto_effects = j.contains("accuracy") && j["accuracy"].value("effects", std::string("requested")) == "auto";
  return scene;
}

SecondOrderSettings parse_second_order(const nlohmann::json& j, unsigned long long seed) {
  SecondOrderSettings so;
  so.seed = seed;
  if (!j.contains("accuracy") || !j["accuracy"].contains("second_order")) return so;
  const auto& a = j["accuracy"]["second_order"];
  so.enabled = a.value("enabled", true);
  so.absolute = get_or(a, "absolute", so.absolute);
  so.relative = get_or(a, "relative", so.relative);
  so.min_paths = a.value("min_paths", so.min_paths);
  so.max_paths = a.value("max_paths", so.max_paths);
  so.rho_nodes = a.value("rho_surf_nodes", so.rho_nodes);
  so.rho_paths = a.value("rho_surf_paths", so.rho_paths);
  so.brdf = a.value("brdf", so.brdf);
  if (so.min_paths > so.max_paths) so.min_paths = so.max_paths;
  return so;
}

Scene load_scene_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot open scene file (missing or unreadable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_scene(ss.str(), path);
}

}  // namespace rb
