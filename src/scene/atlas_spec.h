#pragma once
// The specification of a parameter atlas (schemas/atlas.schema.json, docs/atlas.md): a base scene, the axes whose
// every combination is one entry, and what to store of each entry. Parsed once into a typed value; each axis value
// is checked against the range of the scene key it replaces, with the same words as a scene file's. Entry k is the
// k-th combination in C order (the last axis varies fastest), the order of the file's arrays.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/scene.h"

namespace rb {

// Limits checked before anything is allocated: the entries, and the memory their records take (the result and its
// checkpoint copy, atlas_entry_doubles per entry).
inline constexpr std::size_t kMaxAtlasEntries = 1000000;
inline constexpr std::size_t kMaxAtlasBytes = std::size_t{2} << 30;
inline constexpr std::size_t kMaxAtlasSpecBytes = std::size_t{16} << 20;

// rho_surf curves are stored at these incidence angles (degrees).
inline constexpr std::array<double, 19> kAtlasRhoSurfThetaDeg{0,  5,  10, 15, 20, 25, 30, 35, 40, 45,
                                                              50, 55, 60, 65, 70, 75, 80, 85, 90};

struct AtlasAxis {
  std::string name;       // the spec's key: n, s, alpha_v, alpha_sc_fraction, ...; the file's dataset name
  std::string scene_key;  // what it replaces in the scene, e.g. "surface.slopes.shape"
  std::string units;      // "1" or "deg"
  std::vector<double> values;  // strictly increasing
};

struct AtlasStore {
  bool rtable = false, Q0 = true, Qd = true, S1 = true, S2 = true, classes = true, rho_surf = false;
};

struct AtlasSpec {
  std::string name = "atlas";
  nlohmann::json given;       // the spec as the user gave it (the provenance)
  nlohmann::json base_given;  // its "scene", as given
  Scene base;                 // the base scene, parsed
  std::vector<AtlasAxis> axes;
  AtlasStore store;
  std::size_t entries = 1;    // the product of the axes' lengths
  bool observation_is_axis = false;
  double observation_angle_deg = 1.0;  // the base scene's single angle (when it is not an axis)
};

// Doubles kept per entry: Q0, Qd, S1, S2, Q0_exact, Qd_exact, then the r-table (29 x 20) and the rho_surf curve
// when stored.
std::size_t atlas_entry_doubles(const AtlasStore& store);

// Parses and checks a spec; `origin` names the source in messages. Throws SceneError "<origin>: <field>: <problem>
// (allowed: <range>)".
AtlasSpec parse_atlas_spec(const std::string& text, const std::string& origin);
AtlasSpec load_atlas_spec_file(const std::string& path);

// The axis indices of entry k (C order), and the scene of entry k: the base with the axes' values put in, parsed
// and checked as a scene file is (SceneError naming the entry's values if the combination is not a valid surface).
std::vector<std::size_t> atlas_entry_index(const AtlasSpec& spec, std::size_t k);
Scene atlas_entry_scene(const AtlasSpec& spec, std::size_t k);

// The spec as it is run (the axes' values listed, the store resolved, the base scene as run): what determines the
// atlas, for the checkpoint's fingerprint and the provenance.
nlohmann::json atlas_spec_to_json(const AtlasSpec& spec);

}  // namespace rb
