// JSON -> AtlasSpec: schema validation, the axes' values generated and range-checked against the scene keys they
// replace, the base scene parsed, the limits checked before anything is allocated.
#include "scene/atlas_spec.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>

#include <fmt/format.h>
#include <valijson/schema.hpp>

#include "model/standard_grid.h"
#include "scene/json_checks.h"
#include "scene/schema.h"
#include "schema_text.h"
#include "storage/input_file.h"

namespace rb {

namespace {

const nlohmann::json& atlas_schema() {
  static const nlohmann::json schema = nlohmann::json::parse(kAtlasSchemaText);
  return schema;
}

const valijson::Schema& compiled_atlas_schema() {
  static const std::shared_ptr<const valijson::Schema> schema = compile_json_schema(atlas_schema());
  return *schema;
}

// What the schema allows at a field path of the spec, in words ("" if the path has no node of its own).
std::string allowed_at(const std::string& path) {
  if (path.rfind("axes.", 0) == 0 && path.find('.', 5) == std::string::npos)
    return "a list of numbers, strictly increasing, or {start, stop, count[, spacing: linear | log]}";
  const nlohmann::json* node = &atlas_schema();
  std::size_t begin = path == "(top level)" ? path.size() : 0;
  while (begin < path.size()) {
    const std::size_t end = std::min(path.find('.', begin), path.size());
    const std::string key = path.substr(begin, end - begin);
    begin = end + 1;
    if (node->contains("$ref")) node = &atlas_schema()["definitions"]["axis"]["oneOf"][1];
    if (node->contains("properties") && (*node)["properties"].contains(key))
      node = &(*node)["properties"][key];
    else if (node->contains("items"))
      node = &(*node)["items"];
    else
      return "";
  }
  return describe_schema_node(*node);
}

[[noreturn]] void fail(const std::string& origin, const std::string& message) {
  throw SceneError(origin + ": " + message);
}

struct AxisKind {
  const char* name;
  const char* scene_key;  // the key whose range the values must meet
  const char* units;
};
constexpr AxisKind kAxisKinds[] = {
    {"n", "surface.n", "1"},
    {"k", "surface.k", "1"},
    {"s", "surface.s", "1"},
    {"alpha_s", "surface.alpha_s", "1"},
    {"alpha_sc_fraction", "", "1"},
    {"alpha_v", "surface.alpha_v", "1"},
    {"shape", "surface.slopes.shape", "1"},
    {"s_x", "surface.slopes.s_x", "1"},
    {"s_y", "surface.slopes.s_y", "1"},
    {"orientation_deg", "surface.slopes.orientation_deg", "deg"},
    {"volume_roughness", "surface.volume.roughness", "1"},
    {"volume_single_scattering", "surface.volume.single_scattering", "1"},
    {"volume_phase_asymmetry", "surface.volume.phase_asymmetry", "1"},
    {"observation_angle_deg", "outputs.rtable.observation_angles_deg", "deg"},
};

const AxisKind& axis_kind(const std::string& name) {
  for (const AxisKind& k : kAxisKinds)
    if (name == k.name) return k;
  throw std::logic_error("atlas axis without a kind: " + name);  // the schema lists the same names
}

// The values of one axis (valid against the schema's "axis").
std::vector<double> axis_values(const nlohmann::json& a, const std::string& field, const std::string& origin) {
  std::vector<double> v;
  if (a.is_array()) {
    for (const auto& x : a) v.push_back(x.get<double>());
    for (std::size_t i = 1; i < v.size(); ++i)
      if (!(v[i] > v[i - 1]))
        fail(origin, fmt::format("{}[{}]: {} after {} (allowed: strictly increasing values)", field, i, v[i], v[i - 1]));
    return v;
  }
  const double start = a["start"].get<double>(), stop = a["stop"].get<double>();
  const long count = a["count"].get<long>();
  const bool log = a.value("spacing", std::string("linear")) == "log";
  if (count > 1 && !(stop > start))
    fail(origin, fmt::format("{}.stop: {} with start {} (allowed: stop > start when count > 1)", field, stop, start));
  if (log && !(start > 0))
    fail(origin, fmt::format("{}.start: {} (allowed: > 0 with spacing log)", field, start));
  v.resize(static_cast<std::size_t>(count));
  for (long i = 0; i < count; ++i) {
    const double t = count > 1 ? static_cast<double>(i) / static_cast<double>(count - 1) : 0.0;
    v[i] = log ? std::exp(std::log(start) + t * (std::log(stop) - std::log(start))) : start + t * (stop - start);
  }
  v.front() = start;  // the ends exactly as given
  if (count > 1) v.back() = stop;
  return v;
}

// Each value within the range of the scene key it replaces (the same check and words as a command-line option).
void check_axis_values(const AtlasAxis& axis, const std::string& field, const std::string& origin) {
  for (std::size_t i = 0; i < axis.values.size(); ++i) {
    const double x = axis.values[i];
    const std::string option = fmt::format("{}[{}]", field, i);
    if (axis.name == "alpha_sc_fraction") {
      if (!(std::isfinite(x) && x >= 0.0 && x <= 1.0))
        fail(origin, fmt::format("{} {} is out of range: allowed type number, >= 0, <= 1 (f = alpha_sc / alpha_sc_ref)",
                                 option, x));
      continue;
    }
    try {
      check_option_value(option, x, axis.scene_key);
    } catch (const SceneError& e) {
      fail(origin, e.what());
    }
  }
}

// Whether the base scene has the parameter an axis sets.
void check_axis_applies(const AtlasAxis& axis, const nlohmann::json& base, const std::string& origin) {
  const nlohmann::json surface = base.value("surface", nlohmann::json::object());
  const nlohmann::json slopes = surface.value("slopes", nlohmann::json::object());
  const std::string type = slopes.value("type", std::string(surface.contains("slopes") ? "" : "gaussian"));
  auto refuse = [&](const std::string& needs) {
    fail(origin, fmt::format("axes.{}: not a parameter of the base scene (allowed: {})", axis.name, needs));
  };
  if (axis.name == "s" && type != "gaussian" && type != "student_t")
    refuse("scene.surface.slopes of type gaussian or student_t, or no slopes; its slopes are of type " + type);
  if (axis.name == "shape" && type != "student_t") refuse("scene.surface.slopes of type student_t");
  if ((axis.name == "s_x" || axis.name == "s_y" || axis.name == "orientation_deg") && type != "anisotropic_gaussian")
    refuse("scene.surface.slopes of type anisotropic_gaussian");
  if (axis.name == "volume_roughness" &&
      surface.value("volume", nlohmann::json::object()).value("type", std::string()) != "rough_diffuse")
    refuse("scene.surface.volume of type rough_diffuse");
}

// Puts the value of one axis into the scene's JSON (alpha_sc_fraction is applied to the parsed scene).
void put_axis_value(nlohmann::json& scene, const AtlasAxis& axis, double x) {
  nlohmann::json& surface = scene["surface"];
  if (axis.name == "s") {
    if (surface.contains("slopes") && surface["slopes"].contains("s"))
      surface["slopes"]["s"] = x;
    else
      surface["s"] = x;
  } else if (axis.name == "shape" || axis.name == "s_x" || axis.name == "s_y" || axis.name == "orientation_deg") {
    surface["slopes"][axis.name] = x;
  } else if (axis.name == "volume_roughness") {
    surface["volume"]["roughness"] = x;
  } else if (axis.name == "volume_single_scattering") {
    // The share mixes into the base scene's lobe; without one, into eq. (1)'s Lambertian lobe.
    if (!surface.contains("volume")) surface["volume"] = {{"type", "lambertian"}};
    surface["volume"]["single_scattering"] = x;
  } else if (axis.name == "volume_phase_asymmetry") {
    if (!surface.contains("volume")) surface["volume"] = {{"type", "lambertian"}};
    surface["volume"]["phase_asymmetry"] = x;
  } else if (axis.name == "observation_angle_deg") {
    scene["outputs"]["rtable"]["observation_angles_deg"] = nlohmann::json::array({x});
  } else if (axis.name != "alpha_sc_fraction") {
    surface[axis.name] = x;
  }
}

std::string entry_values_text(const AtlasSpec& spec, const std::vector<std::size_t>& index) {
  std::string out;
  for (std::size_t a = 0; a < spec.axes.size(); ++a)
    out += fmt::format("{}{} = {}", a ? ", " : "", spec.axes[a].name, spec.axes[a].values[index[a]]);
  return out;
}

Scene entry_scene(const AtlasSpec& spec, const std::vector<std::size_t>& index) {
  nlohmann::json j = spec.base_given;
  std::optional<double> fraction;  // f = alpha_sc / alpha_sc_ref, when it is an axis
  for (std::size_t a = 0; a < spec.axes.size(); ++a) {
    put_axis_value(j, spec.axes[a], spec.axes[a].values[index[a]]);
    if (spec.axes[a].name == "alpha_sc_fraction") fraction = spec.axes[a].values[index[a]];
  }
  if (fraction) j["surface"].erase("alpha_sc");  // its default first; the fraction sets it below
  if (j.contains("outputs")) j["outputs"].erase("brdf");  // an atlas stores tables only
  const std::string origin = "atlas entry (" + entry_values_text(spec, index) + ")";
  Scene scene = parse_scene(j.dump(), origin);
  if (fraction) {
    const double ref = scene.slopes ? scene.slopes->energy_consistent_alpha_sc() : 0.25 * scene.surface.s * scene.surface.s;
    scene.surface.alpha_sc = *fraction * ref;
    const std::string problem = validate_surface(scene.surface, ref);
    if (!problem.empty()) throw SceneError(origin + ": " + problem);
  }
  scene.given = nullptr;
  return scene;
}

}  // namespace

std::size_t atlas_entry_doubles(const AtlasStore& store) {
  return 6 + (store.rtable ? kStandardTanCount * kStandardBetaCount : 0) +
         (store.rho_surf ? kAtlasRhoSurfThetaDeg.size() : 0);
}

std::vector<std::size_t> atlas_entry_index(const AtlasSpec& spec, std::size_t k) {
  std::vector<std::size_t> index(spec.axes.size());
  for (std::size_t a = spec.axes.size(); a-- > 0;) {
    const std::size_t n = spec.axes[a].values.size();
    index[a] = k % n;
    k /= n;
  }
  return index;
}

Scene atlas_entry_scene(const AtlasSpec& spec, std::size_t k) { return entry_scene(spec, atlas_entry_index(spec, k)); }

AtlasSpec parse_atlas_spec(const std::string& text, const std::string& origin) {
  JsonParseLimits limits;
  limits.max_depth = kMaxSceneDepth + 1;
  const nlohmann::json j = parse_json_checked(text, limits, [&](const std::string& m) { fail(origin, m); });
  // The atlas schema says only that "scene" is an object; the scene parser checks the rest, by its own field paths.
  if (const std::optional<SchemaError> e = deepest_schema_error(compiled_atlas_schema(), j)) {
    const std::string range = allowed_at(e->path);
    fail(origin, e->path + ": " + e->description + (range.empty() ? "" : " (allowed: " + range + ")"));
  }
  AtlasSpec spec;
  spec.given = j;
  spec.name = j.value("name", std::string("atlas"));
  spec.base_given = j["scene"];
  spec.base = parse_scene(spec.base_given.dump(), origin + ": scene");
  spec.base.brdf.reset();
  // The axes in the order given (nlohmann::json sorts an object's keys; the file's dimensions follow the spec).
  std::vector<std::string> axis_order;
  const nlohmann::ordered_json ordered = nlohmann::ordered_json::parse(text);
  for (const auto& [name, value] : ordered["axes"].items()) axis_order.push_back(name);
  for (const std::string& name : axis_order) {
    const nlohmann::json& value = j["axes"][name];
    const AxisKind& kind = axis_kind(name);
    AtlasAxis axis{name, kind.scene_key, kind.units, axis_values(value, "axes." + name, origin)};
    check_axis_values(axis, "axes." + name, origin);
    check_axis_applies(axis, spec.base_given, origin);
    if (name == "observation_angle_deg") spec.observation_is_axis = true;
    if (spec.entries > kMaxAtlasEntries / axis.values.size())
      fail(origin, fmt::format("axes: more than {} entries (allowed: at most {} combinations of the axes' values)",
                               kMaxAtlasEntries, kMaxAtlasEntries));
    spec.entries *= axis.values.size();
    spec.axes.push_back(std::move(axis));
  }
  if (j.contains("store")) {
    spec.store = AtlasStore{false, false, false, false, false, false, false};
    for (const auto& s : j["store"]) {
      const std::string what = s.get<std::string>();
      AtlasStore& st = spec.store;
      (what == "rtable" ? st.rtable : what == "Q0" ? st.Q0 : what == "Qd" ? st.Qd : what == "S1" ? st.S1
       : what == "S2" ? st.S2 : what == "classes" ? st.classes : st.rho_surf) = true;
    }
  }
  const std::vector<double> angles = rtable_angles(spec.base);
  if (!spec.observation_is_axis) {
    if (angles.size() != 1)
      fail(origin, fmt::format("scene.outputs.rtable.observation_angles_deg: {} angles (allowed: one; give several as "
                               "the axis observation_angle_deg)", angles.size()));
    spec.observation_angle_deg = angles.front();
  }
  if (scene_has_spectral_index(spec.base))
    fail(origin, "scene.surface: a spectral n or k (allowed in an atlas: numbers; an atlas of spectra is not supported)");
  const double bytes = 2.0 * static_cast<double>(spec.entries) * static_cast<double>(atlas_entry_doubles(spec.store)) * 8.0;
  if (bytes > static_cast<double>(kMaxAtlasBytes))
    fail(origin, fmt::format("axes and store: {} entries need {:.2f} GiB of records (allowed: at most {} GiB; store "
                             "fewer quantities or give fewer values)",
                             spec.entries, bytes / (1u << 30), kMaxAtlasBytes >> 30));
  // Every corner of the parameter box is a valid surface (the constraints that join parameters, such as
  // alpha_s + alpha_sc / alpha_sc_ref <= 1, are monotone in each one): checked now, not after hours of work.
  const std::size_t d = spec.axes.size();
  for (std::uint32_t corner = 0; corner < (1u << d); ++corner) {
    std::vector<std::size_t> index(d);
    for (std::size_t a = 0; a < d; ++a) index[a] = (corner >> a) & 1u ? spec.axes[a].values.size() - 1 : 0;
    try {
      entry_scene(spec, index);
    } catch (const SceneError& e) {
      fail(origin, std::string("axes: ") + e.what());
    }
  }
  return spec;
}

AtlasSpec load_atlas_spec_file(const std::string& path) {
  std::string text;
  try {
    text = read_regular_file(path, kMaxAtlasSpecBytes, "atlas spec");
  } catch (const InputFileError& e) {
    throw SceneError(e.what());
  }
  return parse_atlas_spec(text, path);
}

nlohmann::json atlas_spec_to_json(const AtlasSpec& spec) {
  nlohmann::json axes = nlohmann::json::array();
  for (const AtlasAxis& a : spec.axes) axes.push_back({{"name", a.name}, {"values", a.values}});
  const AtlasStore& s = spec.store;
  nlohmann::json store = nlohmann::json::array();
  for (auto [on, name] : {std::pair{s.rtable, "rtable"}, {s.Q0, "Q0"}, {s.Qd, "Qd"}, {s.S1, "S1"}, {s.S2, "S2"},
                          {s.classes, "classes"}, {s.rho_surf, "rho_surf"}})
    if (on) store.push_back(name);
  nlohmann::json base = scene_to_json(spec.base);
  base.erase("threads");
  return {{"name", spec.name}, {"scene", base}, {"scene_given", spec.base_given}, {"axes", axes}, {"store", store}};
}

}  // namespace rb
