#pragma once
// Reading an atlas file (io_out/atlas_file.h, layout: schemas/output-layout.json /atlas) back: its axes, the scalar
// characteristics and classes of every entry, and (when stored and asked for) the r-tables. Sizes are checked
// against the atlas limits (scene/atlas_spec.h) before anything is allocated; every problem throws FormatError
// (line 0) naming the file and the HDF5 path.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rb {

struct AtlasAxisData {
  std::string name;
  std::vector<double> values;
};

struct AtlasData {
  std::string name;
  std::vector<AtlasAxisData> axes;  // in the order of the arrays' dimensions
  std::size_t entries = 0;
  std::vector<double> Q0, Qd, S1, S2;              // per entry (C order); empty when not stored
  std::vector<int> class_R, class_N, class_C;      // 1-based class indices; empty when not stored
  std::vector<double> rtable;                      // entries x 29 x 20 when stored and asked for
  bool has_rtable = false;                         // the file stores r-tables
  std::optional<double> observation_angle_deg;     // when it is not an axis
  nlohmann::json base_scene;                       // /provenance/scene_json: the base scene as run
  // The axis indices and values of entry k.
  std::vector<std::size_t> index_of(std::size_t k) const;
  double axis_value(std::size_t k, std::size_t axis) const;
  // The axis named `name`, or -1.
  int axis_named(const std::string& name) const;
};

// True if the file has an /atlas group (info uses it to choose its summary).
bool is_atlas_file(const std::filesystem::path& file);

AtlasData read_atlas_h5(const std::filesystem::path& file, bool with_rtables = false);

}  // namespace rb
