#include "io_in/layout_check.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "layout_text.h"
#include "road_schema_text.h"
#include "storage/hdf5.h"

namespace rb {

const nlohmann::json& output_layout() {
  static const nlohmann::json layout = nlohmann::json::parse(kOutputLayoutText);
  return layout;
}
const nlohmann::json& measured_rtable_layout() {
  static const nlohmann::json layout = nlohmann::json::parse(kMeasuredRtableLayoutText);
  return layout;
}

const nlohmann::json& luminance_layout() {
  static const nlohmann::json layout = nlohmann::json::parse(kLuminanceLayoutText);
  return layout;
}

namespace {

using nlohmann::json;

std::string shape_text(const std::vector<hsize_t>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + ")";
}

std::string number_text(double x) {
  std::ostringstream out;
  out.precision(12);
  out << x;
  return out.str();
}

std::string join_path(const std::string& group, const std::string& name) {
  if (!name.empty() && name.front() == '/') return name;
  return group == "/" ? "/" + name : group + "/" + name;
}

bool is_float_dtype(const std::string& dtype) { return dtype.rfind("float", 0) == 0; }
bool is_int_dtype(const std::string& dtype) {
  return dtype.rfind("int", 0) == 0 || dtype.rfind("uint", 0) == 0;
}

class Checker {
 public:
  Checker(const std::string& h5_path, const json& layout, std::size_t content_limit)
      : layout_(layout), content_limit_(content_limit) {
    if (!layout.is_object() || !layout.contains("groups") || !layout["groups"].is_array())
      throw std::invalid_argument("layout: needs a \"groups\" array");
    if (layout.contains("dims")) {
      for (const auto& [name, spec] : layout["dims"].items()) dim_min_[name] = spec.value("min", 1);
    }
    try {
      file_ = h5::File::open_read_only(h5_path);
    } catch (const h5::Error& e) {
      violations_.push_back(h5_path + ": cannot open: " + e.what());
    }
  }

  std::vector<std::string> run() {
    if (!file_.valid()) return violations_;
    const h5::Group root = file_.root();
    std::vector<std::string> skipped;  // groups absent: everything below them is skipped
    for (const json& group_spec : layout_["groups"]) {
      const std::string path = group_spec.at("path").get<std::string>();
      const bool below_skipped = std::any_of(skipped.begin(), skipped.end(), [&](const std::string& s) {
        return path == s || path.rfind(s + "/", 0) == 0;
      });
      if (below_skipped) continue;
      const h5::ObjectType type = root.object_type(path);
      if (type != h5::ObjectType::group) {
        if (group_spec.value("required", true))
          add(path, type == h5::ObjectType::none ? "missing group" : "exists but is not a group");
        skipped.push_back(path);
        continue;
      }
      const h5::Group group = root.open_group(path);
      for (const json& attribute_spec : group_spec.value("attributes", json::array()))
        guarded(path, [&] { check_attribute(group, path, attribute_spec); });
      axes_.clear();
      if (group_spec.contains("axes")) guarded(path, [&] { read_axes(root, group, path, group_spec["axes"]); });
      for (const json& dataset_spec : group_spec.value("datasets", json::array())) {
        const std::string dataset_path = join_path(path, dataset_spec.at("name").get<std::string>());
        guarded(dataset_path, [&] { check_dataset(root, dataset_path, with_axes(dataset_spec)); });
      }
    }
    return violations_;
  }

 private:
  void add(const std::string& path, const std::string& message) { violations_.push_back(path + ": " + message); }

  // 'axes': the group's string attribute `attribute` lists (as JSON) the names of its axes, 1 to `max` 1-D float64
  // datasets of the group that are dimension scales, finite and strictly increasing.
  void read_axes(const h5::Group& root, const h5::Group& group, const std::string& path, const json& rule) {
    const std::string attribute = rule.at("attribute").get<std::string>();
    const std::size_t max_axes = rule.value("max", 8);
    if (!group.has_attribute(attribute) || group.attribute_dtype(attribute) != "string") {
      add(path, "missing string attribute '" + attribute + "' (the names of its axes)");
      return;
    }
    const json names = json::parse(group.read_string_attribute(attribute), nullptr, false);
    if (!names.is_array() || names.empty() || names.size() > max_axes ||
        !std::all_of(names.begin(), names.end(), [](const json& n) { return n.is_string(); })) {
      add(path, "attribute '" + attribute + "' is not a JSON list of 1 to " + std::to_string(max_axes) + " names");
      return;
    }
    for (const json& n : names) {
      const std::string name = n.get<std::string>();
      const std::string axis_path = join_path(path, name);
      if (name.empty() || name.find('/') != std::string::npos ||
          group.object_type(name) != h5::ObjectType::dataset) {
        add(path, "axis '" + name + "' is not a dataset of the group");
        axes_.clear();
        return;
      }
      const h5::Dataset d = group.open_dataset(name);
      const std::vector<hsize_t> shape = d.shape();
      if (shape.size() != 1 || d.dtype() != "float64" || !h5::is_scale(d)) {
        add(axis_path, "an axis must be a 1-D float64 dimension scale");
        axes_.clear();
        return;
      }
      json axis_spec = {{"name", name}, {"dtype", "float64"}, {"shape", {shape[0]}}, {"strictly_increasing", true}};
      check_dataset(root, axis_path, axis_spec);
      axes_.push_back({name, shape[0]});
    }
  }

  // A dataset spec with the entry "*axes" of its shape and dimension_scales replaced by the group's axes.
  json with_axes(const json& spec) const {
    json out = spec;
    for (const char* key : {"shape", "dimension_scales"}) {
      if (!spec.contains(key)) continue;
      json list = json::array();
      for (const json& entry : spec[key]) {
        if (entry.is_string() && entry.get<std::string>() == "*axes") {
          for (const auto& [name, length] : axes_)
            list.push_back(std::string(key) == "shape" ? json(length) : json(name));
        } else {
          list.push_back(entry);
        }
      }
      out[key] = list;
    }
    return out;
  }

  // An HDF5 failure while checking one object is a violation of that object, not the end of the check.
  void guarded(const std::string& path, const std::function<void()>& check) {
    try {
      check();
    } catch (const h5::Error& e) {
      add(path, std::string("cannot be read: ") + e.what());
    }
  }

  // Compares an actual shape with a layout shape (ints and dim names), recording symbolic dims.
  void check_shape(const std::string& what, const std::vector<hsize_t>& actual, const json& expected) {
    if (!expected.is_array()) throw std::invalid_argument("layout: shape of " + what + " must be a list");
    if (actual.size() != expected.size()) {
      add(what, "has rank " + std::to_string(actual.size()) + " (shape " + shape_text(actual) + "), expected rank " +
                    std::to_string(expected.size()));
      return;
    }
    for (std::size_t d = 0; d < actual.size(); ++d) {
      const json& entry = expected[d];
      if (entry.is_number_integer()) {
        if (actual[d] != entry.get<hsize_t>())
          add(what, "dimension " + std::to_string(d) + " has length " + std::to_string(actual[d]) + ", expected " +
                        std::to_string(entry.get<hsize_t>()));
        continue;
      }
      if (!entry.is_string()) throw std::invalid_argument("layout: shape entry of " + what + " is neither int nor name");
      const std::string dim = entry.get<std::string>();
      if (!dim_min_.count(dim)) throw std::invalid_argument("layout: dim '" + dim + "' used by " + what + " is not declared");
      const auto known = dim_value_.find(dim);
      if (known == dim_value_.end()) {
        dim_value_[dim] = actual[d];
        dim_source_[dim] = what;
        if (actual[d] < static_cast<hsize_t>(dim_min_[dim]))
          add(what, "dimension " + std::to_string(d) + " (" + dim + ") has length " + std::to_string(actual[d]) +
                        ", below the minimum " + std::to_string(dim_min_[dim]));
      } else if (known->second != actual[d]) {
        add(what, "dimension " + std::to_string(d) + " (" + dim + ") has length " + std::to_string(actual[d]) +
                      ", but " + dim + " = " + std::to_string(known->second) + " in " + dim_source_[dim]);
      }
    }
  }

  static bool dtype_matches(const std::string& actual, const std::string& expected) { return actual == expected; }

  void check_numbers(const std::string& what, const std::vector<double>& values, std::size_t flat_offset,
                     const json& spec, bool is_float, std::size_t& nonfinite, std::size_t& first_nonfinite,
                     bool& enum_reported) {
    const bool allow_nonfinite = spec.value("allow_nonfinite", false);
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (is_float && !allow_nonfinite && !std::isfinite(values[i])) {
        if (nonfinite++ == 0) first_nonfinite = flat_offset + i;
      }
    }
    if (spec.contains("enum") && !enum_reported) {
      for (std::size_t i = 0; i < values.size(); ++i) {
        bool allowed = false;
        for (const json& v : spec["enum"]) allowed = allowed || (v.is_number() && v.get<double>() == values[i]);
        if (!allowed) {
          add(what, "value " + number_text(values[i]) + " at flat index " + std::to_string(flat_offset + i) +
                        " is not one of " + spec["enum"].dump());
          enum_reported = true;
          break;
        }
      }
    }
  }

  void check_attribute(const h5::Object& object, const std::string& object_path, const json& spec) {
    const std::string name = spec.at("name").get<std::string>();
    const std::string what = object_path + " attribute '" + name + "'";
    if (!object.has_attribute(name)) {
      if (spec.value("required", true)) add(object_path, "missing attribute '" + name + "'");
      return;
    }
    const std::string expected_dtype = spec.at("dtype").get<std::string>();
    const std::string actual_dtype = object.attribute_dtype(name);
    if (!dtype_matches(actual_dtype, expected_dtype)) {
      add(what, "has dtype " + actual_dtype + ", expected " + expected_dtype);
      return;
    }
    const std::vector<hsize_t> shape = object.attribute_shape(name);
    const json expected_shape = spec.value("shape", json::array());
    const std::size_t before = violations_.size();
    check_shape(what, shape, expected_shape);
    if (violations_.size() != before) return;

    if (expected_dtype == "string") {
      if (!shape.empty()) return;  // only scalar strings have content rules
      const std::string value = object.read_string_attribute(name);
      if (spec.contains("enum")) {
        const bool allowed = std::any_of(spec["enum"].begin(), spec["enum"].end(),
                                         [&](const json& v) { return v.is_string() && v.get<std::string>() == value; });
        if (!allowed) add(what, "is \"" + value + "\", not one of " + spec["enum"].dump());
      }
      if (spec.contains("pattern")) {
        const std::regex pattern(spec["pattern"].get<std::string>(), std::regex::ECMAScript);
        if (!std::regex_search(value, pattern))
          add(what, "is \"" + value + "\", which does not match " + spec["pattern"].get<std::string>());
      }
      if (spec.contains("content")) {
        const std::string content = spec["content"].get<std::string>();
        if (content != "json" && content != "json-array")
          throw std::invalid_argument("layout: unknown content rule '" + content + "'");
        const json parsed = json::parse(value, nullptr, /*allow_exceptions=*/false);
        if (parsed.is_discarded())
          add(what, "is not valid JSON");
        else if (content == "json-array" && !parsed.is_array())
          add(what, "is JSON but not a list");
      }
      return;
    }
    if (!is_float_dtype(expected_dtype) && !is_int_dtype(expected_dtype))
      throw std::invalid_argument("layout: unsupported attribute dtype '" + expected_dtype + "'");
    const std::vector<double> values = object.read_double_vector_attribute(name);
    std::size_t nonfinite = 0, first = 0;
    bool enum_reported = false;
    check_numbers(what, values, 0, spec, is_float_dtype(expected_dtype), nonfinite, first, enum_reported);
    if (nonfinite > 0) add(what, "is not finite (NaN or Inf)");
  }

  // 'present_with': datasets of the same group that must exist whenever this one does.
  void check_present_with(const h5::Group& root, const std::string& path, const json& spec) {
    const std::string parent = path.substr(0, path.rfind('/'));
    for (const json& other : spec.value("present_with", json::array())) {
      const std::string other_path = join_path(parent.empty() ? "/" : parent, other.get<std::string>());
      if (root.object_type(other_path) != h5::ObjectType::dataset)
        add(path, "is present without " + other_path + " (they must be present together)");
    }
  }

  void check_dataset(const h5::Group& root, const std::string& path, const json& spec) {
    const h5::ObjectType type = root.object_type(path);
    if (type != h5::ObjectType::dataset) {
      if (spec.value("required", true))
        add(path, type == h5::ObjectType::none ? "missing dataset" : "exists but is not a dataset");
      return;
    }
    check_present_with(root, path, spec);
    const h5::Dataset dataset = root.open_dataset(path);
    const std::string expected_dtype = spec.at("dtype").get<std::string>();
    const std::string actual_dtype = dataset.dtype();
    const bool dtype_ok = dtype_matches(actual_dtype, expected_dtype);
    if (!dtype_ok) add(path, "dtype is " + actual_dtype + ", expected " + expected_dtype);

    const std::vector<hsize_t> shape = dataset.shape();
    const std::size_t before_shape = violations_.size();
    check_shape(path, shape, spec.at("shape"));
    const bool shape_ok = violations_.size() == before_shape;

    if (spec.contains("units")) {
      const std::string expected = spec["units"].get<std::string>();
      if (!dataset.has_attribute(h5::units_attribute))
        add(path, "missing attribute 'units' (expected \"" + expected + "\")");
      else if (dataset.attribute_dtype(h5::units_attribute) != "string")
        add(path, "attribute 'units' is not a string");
      else if (const std::string units = dataset.units(); units != expected)
        add(path, "units are \"" + units + "\", expected \"" + expected + "\"");
    }
    if (spec.value("chunked", false) && dataset.chunk_shape().empty()) add(path, "is not chunked");
    if (spec.value("compressed", false) && dataset.deflate_level() == 0) add(path, "is not compressed (no deflate filter)");

    if (spec.contains("dimension_scales")) check_scales(root, path, dataset, shape, spec["dimension_scales"]);
    for (const json& attribute_spec : spec.value("attributes", json::array()))
      check_attribute(dataset, path, attribute_spec);

    if (dtype_ok && (is_float_dtype(actual_dtype) || is_int_dtype(actual_dtype)) && dataset.size() <= content_limit_)
      check_contents(path, dataset, shape, shape_ok, spec, is_float_dtype(actual_dtype));
  }

  void check_scales(const h5::Group& root, const std::string& path, const h5::Dataset& dataset,
                    const std::vector<hsize_t>& shape, const json& scales) {
    const std::string group_path = path.substr(0, std::max<std::size_t>(path.rfind('/'), 1));
    for (std::size_t d = 0; d < scales.size(); ++d) {
      if (scales[d].is_null()) continue;
      const std::string scale_path = join_path(group_path, scales[d].get<std::string>());
      const std::string which = "dimension scale " + scale_path + " of dimension " + std::to_string(d);
      if (root.object_type(scale_path) != h5::ObjectType::dataset) {
        add(path, which + " is missing");
        continue;
      }
      const h5::Dataset scale = root.open_dataset(scale_path);
      if (!h5::is_scale(scale)) {
        add(path, which + " is not a dimension scale");
        continue;
      }
      if (d >= shape.size()) continue;  // the rank violation is already reported
      if (!h5::is_attached(dataset, static_cast<unsigned>(d), scale)) {
        add(path, which + " is not attached");
        continue;
      }
      const std::vector<hsize_t> scale_shape = scale.shape();
      if (scale_shape.size() != 1 || scale_shape[0] != shape[d])
        add(path, which + " has shape " + shape_text(scale_shape) + ", expected (" + std::to_string(shape[d]) + ")");
    }
  }

  void check_contents(const std::string& path, const h5::Dataset& dataset, const std::vector<hsize_t>& shape,
                      bool shape_ok, const json& spec, bool is_float) {
    // Read whole rows of the first dimension, about 4 M elements at a time.
    const std::size_t total = dataset.size();
    const hsize_t row = shape.empty() ? 1 : total / std::max<hsize_t>(shape[0], 1);
    const hsize_t rows_per_block =
        shape.empty() ? 1 : std::max<hsize_t>(1, (hsize_t{1} << 22) / std::max<hsize_t>(row, 1));
    std::size_t nonfinite = 0, first_nonfinite = 0;
    bool enum_reported = false;
    const bool need_all = spec.contains("values") || spec.value("strictly_increasing", false);
    std::vector<double> all;
    if (shape.empty() || total == 0) {
      all = dataset.read_doubles();
      check_numbers(path, all, 0, spec, is_float, nonfinite, first_nonfinite, enum_reported);
    } else {
      for (hsize_t start = 0; start < shape[0]; start += rows_per_block) {
        std::vector<hsize_t> offset(shape.size(), 0), count = shape;
        offset[0] = start;
        count[0] = std::min(rows_per_block, shape[0] - start);
        const std::vector<double> block = dataset.read_doubles(offset, count);
        check_numbers(path, block, static_cast<std::size_t>(start * row), spec, is_float, nonfinite, first_nonfinite,
                      enum_reported);
        if (need_all) all.insert(all.end(), block.begin(), block.end());
      }
    }
    if (nonfinite > 0)
      add(path, std::to_string(nonfinite) + " non-finite value(s) (NaN or Inf), first at flat index " +
                    std::to_string(first_nonfinite));
    if (spec.contains("values") && shape_ok) {
      const json& expected = spec["values"];
      if (expected.size() != all.size()) {
        add(path, "has " + std::to_string(all.size()) + " values, expected " + std::to_string(expected.size()));
      } else {
        for (std::size_t i = 0; i < all.size(); ++i) {
          const double e = expected[i].get<double>();
          if (!(std::abs(all[i] - e) <= 1e-9 * std::max(1.0, std::abs(e)))) {
            add(path, "value at index " + std::to_string(i) + " is " + number_text(all[i]) + ", expected " +
                          number_text(e));
            break;
          }
        }
      }
    }
    if (spec.value("strictly_increasing", false)) {
      for (std::size_t i = 1; i < all.size(); ++i) {
        if (!(all[i] > all[i - 1])) {
          add(path, "is not strictly increasing (index " + std::to_string(i) + ")");
          break;
        }
      }
    }
  }

  const json& layout_;
  std::vector<std::pair<std::string, hsize_t>> axes_;  // the current group's axes ('axes' rule)
  h5::File file_;
  std::vector<std::string> violations_;
  std::map<std::string, long long> dim_min_;
  std::map<std::string, hsize_t> dim_value_;
  std::map<std::string, std::string> dim_source_;
  std::size_t content_limit_;
};

}  // namespace

std::vector<std::string> check_layout(const std::string& h5_path, const nlohmann::json& layout,
                                      std::size_t content_limit) {
  Checker checker(h5_path, layout, content_limit);
  return checker.run();
}

}  // namespace rb
