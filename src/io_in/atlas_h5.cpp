#include "io_in/atlas_h5.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "io_in/rtable_formats.h"
#include "model/standard_grid.h"
#include "scene/atlas_spec.h"
#include "storage/hdf5.h"
#include "storage/input_file.h"

namespace rb {

namespace {

// A dataset of exactly `shape` (numbers), read whole: the shape is the axes' (bounded) product, checked first.
std::vector<double> read_shaped(const h5::Group& g, const std::string& file, const std::string& name,
                                const std::vector<hsize_t>& shape) {
  const std::string path = "/atlas/" + name;
  if (g.object_type(name) != h5::ObjectType::dataset) throw FormatError(file, 0, 0, path + " is missing");
  const h5::Dataset d = g.open_dataset(name);
  if (d.shape() != shape) {
    std::string expected;
    for (hsize_t n : shape) expected += (expected.empty() ? "" : ", ") + std::to_string(n);
    throw FormatError(file, 0, 0, fmt::format("{} does not have the axes' shape [{}]", path, expected));
  }
  const std::vector<double> v = d.read_doubles();
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) throw FormatError(file, 0, 0, fmt::format("{} is not finite at flat index {}", path, i));
  return v;
}

}  // namespace

std::vector<std::size_t> AtlasData::index_of(std::size_t k) const {
  std::vector<std::size_t> index(axes.size());
  for (std::size_t a = axes.size(); a-- > 0;) {
    index[a] = k % axes[a].values.size();
    k /= axes[a].values.size();
  }
  return index;
}

double AtlasData::axis_value(std::size_t k, std::size_t axis) const { return axes[axis].values[index_of(k)[axis]]; }

int AtlasData::axis_named(const std::string& name) const {
  for (std::size_t a = 0; a < axes.size(); ++a)
    if (axes[a].name == name) return static_cast<int>(a);
  return -1;
}

bool is_atlas_file(const std::filesystem::path& file) {
  try {
    const h5::File f = h5::File::open_read_only(file.string());
    return f.root().object_type("atlas") == h5::ObjectType::group;
  } catch (const h5::Error&) {
    return false;
  }
}

AtlasData read_atlas_h5(const std::filesystem::path& file_path, bool with_rtables) {
  const std::string file = file_path.string();
  try {
    require_regular_file(file_path, std::numeric_limits<std::size_t>::max(), "atlas file");
  } catch (const InputFileError& e) {
    throw FormatError(file, 0, 0, e.reason());
  }
  try {
    const h5::File f = h5::File::open_read_only(file);
    const h5::Group root = f.root();
    if (root.object_type("atlas") != h5::ObjectType::group)
      throw FormatError(file, 0, 0, "/atlas is missing (expected a file written by roadbrdf atlas)");
    const h5::Group g = root.open_group("atlas");
    AtlasData out;
    if (g.has_attribute("name")) out.name = g.read_string_attribute("name");
    const nlohmann::json names = nlohmann::json::parse(g.read_string_attribute("axes"), nullptr, false);
    if (!names.is_array() || names.empty() || names.size() > 8)
      throw FormatError(file, 0, 0, "/atlas attribute 'axes' is not a JSON list of 1 to 8 axis names");
    std::vector<hsize_t> lengths;
    out.entries = 1;
    for (const auto& n : names) {
      if (!n.is_string()) throw FormatError(file, 0, 0, "/atlas attribute 'axes' holds a non-string");
      const std::string name = n.get<std::string>();
      if (name.empty() || name.find('/') != std::string::npos || g.object_type(name) != h5::ObjectType::dataset)
        throw FormatError(file, 0, 0, fmt::format("/atlas/{}: the axis is missing", name));
      const h5::Dataset d = g.open_dataset(name);
      const std::vector<hsize_t> shape = d.shape();
      if (shape.size() != 1 || shape[0] < 1 || shape[0] > kMaxAtlasEntries ||
          out.entries > kMaxAtlasEntries / shape[0])
        throw FormatError(file, 0, 0, fmt::format("/atlas/{}: an axis of 1-D shape with at most {} entries in all "
                                                  "is expected", name, kMaxAtlasEntries));
      out.entries *= shape[0];
      lengths.push_back(shape[0]);
      out.axes.push_back({name, read_shaped(g, file, name, shape)});
    }
    if (g.has_attribute("observation_angle_deg")) out.observation_angle_deg = g.read_double_attribute("observation_angle_deg");
    for (auto [name, v] : {std::pair{"Q0", &out.Q0}, {"Qd", &out.Qd}, {"S1", &out.S1}, {"S2", &out.S2}})
      if (g.exists(name)) *v = read_shaped(g, file, name, lengths);
    for (auto [name, v, top] : {std::tuple{"class_R", &out.class_R, 4}, {"class_N", &out.class_N, 4},
                                {"class_C", &out.class_C, 2}}) {
      if (!g.exists(name)) continue;
      for (double x : read_shaped(g, file, name, lengths)) {
        if (!(x >= 1 && x <= top && x == std::floor(x)))
          throw FormatError(file, 0, 0, fmt::format("/atlas/{}: class index {} (allowed: 1 to {})", name, x, top));
        v->push_back(static_cast<int>(x));
      }
    }
    out.has_rtable = g.exists("rtable");
    if (with_rtables && out.has_rtable) {
      std::vector<hsize_t> shape = lengths;
      shape.push_back(kStandardTanCount);
      shape.push_back(kStandardBetaCount);
      if (out.entries * kStandardTanCount * kStandardBetaCount * sizeof(double) > kMaxAtlasBytes)
        throw FormatError(file, 0, 0, "/atlas/rtable is larger than an atlas may be");
      out.rtable = read_shaped(g, file, "rtable", shape);
    }
    if (root.exists("provenance") && root.open_group("provenance").has_attribute("scene_json"))
      out.base_scene = nlohmann::json::parse(root.open_group("provenance").read_string_attribute("scene_json"), nullptr, false);
    return out;
  } catch (const h5::Error& e) {
    throw FormatError(file, 0, 0, std::string("cannot be read as an atlas: ") + e.what());
  }
}

}  // namespace rb
