#include "io_in/result_summary.h"

#include <algorithm>
#include <tuple>

#include <fmt/format.h>

#include "io_in/atlas_h5.h"
#include "io_in/layout_check.h"
#include "io_in/rtable_formats.h"
#include "storage/hdf5.h"
#include "storage/input_file.h"

namespace rb {

std::string printable(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    if (c < 0x20 || c == 0x7f)
      out += fmt::format("\\x{:02x}", c);
    else
      out += static_cast<char>(c);
  }
  return out;
}

namespace {

// The layout check before anything is read; contents of datasets up to this many elements are checked.
constexpr std::size_t kInfoContentLimit = std::size_t{1} << 20;

// The kind of file: the root attribute file_kind of the files that hold no model run, else a result file.
std::string file_kind(const std::string& path) {
  try {
    const h5::File file = h5::File::open_read_only(path);
    const h5::Group root = file.root();
    if (root.has_attribute("file_kind") && root.attribute_dtype("file_kind") == "string")
      return root.read_string_attribute("file_kind");
  } catch (const h5::Error&) {
    // Not HDF5: the layout check says so.
  }
  return "result";
}

const nlohmann::json& layout_of(const std::string& kind, const char** name) {
  if (kind == "measured_rtable") {
    *name = "schemas/measured-rtable-layout.json";
    return measured_rtable_layout();
  }
  if (kind == "road_luminance") {
    *name = "schemas/road-luminance-layout.json";
    return luminance_layout();
  }
  *name = "schemas/output-layout.json";
  return output_layout();
}

void require_regular(const std::string& path) {
  try {
    require_regular_file(path, static_cast<std::size_t>(-1), "HDF5 file");
  } catch (const InputFileError& e) {
    throw FormatError(printable(path), 0, 0, e.reason());
  }
}

void check_file(const std::string& path, const std::string& kind) {
  const char* layout_name = "";
  const nlohmann::json& layout = layout_of(kind, &layout_name);
  const std::vector<std::string> problems = check_layout(path, layout, kInfoContentLimit);
  if (problems.empty()) return;
  std::string msg = fmt::format("not a valid roadbrdf file ({}): ", layout_name);
  for (std::size_t i = 0; i < problems.size() && i < 5; ++i) msg += (i ? "; " : "") + printable(problems[i]);
  if (problems.size() > 5) msg += fmt::format("; and {} more", problems.size() - 5);
  throw FormatError(printable(path), 0, 0, msg);
}

void describe_provenance(const h5::Group& root, std::string& out) {
  const h5::Group p = root.open_group("provenance");
  out += fmt::format("  written by roadbrdf {} ({}) on {}, {} threads, {:.3f} s\n",
             printable(p.read_string_attribute("tool_version")), printable(p.read_string_attribute("git_commit")),
             printable(p.read_string_attribute("created_utc")), p.read_int64_attribute("threads"),
             p.read_double_attribute("wall_time_s"));
  out += fmt::format("  effects {}, tolerance {:g}\n", printable(p.read_string_attribute("effects")),
             p.read_double_attribute("tolerance"));
}

void describe_surface(const h5::Group& root, std::string& out) {
  const h5::Group s = root.open_group("surface");
  out += fmt::format("  surface: n = {:g}, k = {:g}, s = {:g}, alpha_s = {:g}, alpha_sc = {:g}, alpha_v = {:g}, {} slopes, {} "
             "shadowing\n",
             s.read_double_attribute("n"), s.read_double_attribute("k"), s.read_double_attribute("s"),
             s.read_double_attribute("alpha_s"), s.read_double_attribute("alpha_sc"), s.read_double_attribute("alpha_v"),
             printable(s.read_string_attribute("slope_distribution")), printable(s.read_string_attribute("shadowing")));
}

// An atlas: its axes, what it stores, how many entries fall in each class (roadbrdf classify says where).
void describe_atlas(const std::string& path, std::string& out) {
  const AtlasData a = read_atlas_h5(path);
  out += fmt::format("  atlas '{}': {} entries over {} axes (the surface above is the base the axes change)\n",
                     printable(a.name), a.entries, a.axes.size());
  for (const AtlasAxisData& axis : a.axes)
    out += fmt::format("    {}: {} values, {:g} .. {:g}\n", printable(axis.name), axis.values.size(), axis.values.front(),
                       axis.values.back());
  if (a.observation_angle_deg) out += fmt::format("    observation angle {:g} deg\n", *a.observation_angle_deg);
  for (auto [system, classes, top] : {std::tuple{"R", &a.class_R, 4}, {"N", &a.class_N, 4}, {"C", &a.class_C, 2}}) {
    if (classes->empty()) continue;
    std::string counts;
    for (int c = 1; c <= top; ++c)
      counts += fmt::format("{}{}{} {}", counts.empty() ? "" : ", ", system, c,
                            std::count(classes->begin(), classes->end(), c));
    out += fmt::format("    classes {}\n", counts);
  }
  if (a.has_rtable) out += "    r-tables stored (/atlas/rtable)\n";
}

void describe_rtable(const h5::Group& root, std::string& out) {
  const h5::Group g = root.open_group("rtable");
  const auto alphas = g.open_dataset("observation_angle_deg").read_doubles();
  const auto q0 = g.open_dataset("Q0").read_doubles(), qd = g.open_dataset("Qd").read_doubles();
  const auto s1 = g.open_dataset("S1").read_doubles(), s2 = g.open_dataset("S2").read_doubles();
  out += fmt::format("  /rtable/r: {} x 29 x 20 (sr^-1)\n", alphas.size());
  for (size_t a = 0; a < alphas.size(); ++a)  // the layout check holds every list to n_alpha values
    out += fmt::format("    alpha_obs {:g} deg: Q0 = {:.4f}, Qd = {:.4f}, S1 = {:.3f}, S2 = {:.3f}\n", alphas[a], q0[a], qd[a],
               s1[a], s2[a]);
  out += fmt::format("    class {} / {} / {}\n", printable(g.read_string_attribute("class_R")),
             printable(g.read_string_attribute("class_N")), printable(g.read_string_attribute("class_C")));
  if (!root.exists("rtable/terms/second_order")) return;
  const h5::Dataset d = root.open_dataset("rtable/terms/second_order");
  if (!d.has_attribute("worst_relative_stderr")) return;
  out += fmt::format("    second order included: worst stderr/r1 = {:.3g} (alpha_obs {:g} deg, tan gamma {:g}, beta {:g} deg), "
             "{} cells at the path budget, {} paths\n",
             d.read_double_attribute("worst_relative_stderr"), d.read_double_attribute("worst_observation_angle_deg"),
             d.read_double_attribute("worst_tan_gamma"), d.read_double_attribute("worst_beta_deg"),
             d.read_int64_attribute("cells_at_budget"), d.read_int64_attribute("total_paths"));
}

void describe_grids(const h5::Group& root, std::string& out) {
  if (root.exists("brdf")) {
    const auto shape = root.open_dataset("brdf/q").shape();
    out += fmt::format("  /brdf/q: {} x {} x {} (theta_i, theta_o, phi; sr^-1)\n", shape[0], shape[1], shape[2]);
  }
  if (root.exists("brdf4d")) {
    const auto shape = root.open_dataset("brdf4d/q").shape();
    out += fmt::format("  /brdf4d/q: {} x {} x {} x {} (theta_i, phi_i, theta_o, phi_o; sr^-1, float32)\n", shape[0], shape[1],
               shape[2], shape[3]);
  }
  if (root.exists("plane")) {
    const h5::Group g = root.open_group("plane");
    out += fmt::format("  /plane: {} directions theta2 at theta1 = {:g} deg (first and second order)\n",
               g.open_dataset("theta2_deg").shape()[0], g.read_double_attribute("theta1_deg"));
  }
  if (root.exists("fit")) {
    const h5::Group g = root.open_group("fit");
    out += fmt::format("  /fit: table '{}', slope model {}, rms log error {:.1f} %\n", printable(g.read_string_attribute("table_name")),
               printable(g.read_string_attribute("slope_model")), 100 * g.read_double_attribute("rms_log_error"));
  }
}

}  // namespace

namespace {

void describe_tool_provenance(const h5::Group& root, std::string& out) {
  const h5::Group p = root.open_group("provenance");
  out += fmt::format("  written by roadbrdf {} ({}) on {}, {:.3f} s: {}\n", printable(p.read_string_attribute("tool_version")),
                     printable(p.read_string_attribute("git_commit")), printable(p.read_string_attribute("created_utc")),
                     p.read_double_attribute("wall_time_s"), printable(p.read_string_attribute("command")));
}

void describe_measured(const h5::Group& root, std::string& out) {
  describe_tool_provenance(root, out);
  const h5::Group g = root.open_group("rtable");
  const auto shape = g.open_dataset("r").shape();
  std::string angles;
  for (const double a : g.open_dataset("observation_angle_deg").read_doubles())
    angles += (angles.empty() ? "" : ", ") + fmt::format("{:g}", a);
  out += fmt::format("  measured r-table '{}': {} x {} x {} (alpha, tan gamma, beta; sr^-1) at {} deg\n",
                     printable(g.read_string_attribute("name")), shape[0], shape[1], shape[2], angles);
}

void describe_luminance(const h5::Group& root, std::string& out) {
  describe_tool_provenance(root, out);
  const h5::Group g = root.open_group("luminance");
  out += fmt::format("  road luminance of '{}': {} lanes x {:g} m, {}, spacing {:g} m, height {:g} m; surface {}\n",
                     printable(g.read_string_attribute("road_name")), g.read_int64_attribute("lanes"),
                     g.read_double_attribute("lane_width_m"), printable(g.read_string_attribute("arrangement")),
                     g.read_double_attribute("spacing_m"), g.read_double_attribute("mounting_height_m"),
                     printable(g.read_string_attribute("surface")));
  for (const char* method : {"standard", "actual_angle"}) {
    if (!g.exists(method)) continue;
    const h5::Group f = g.open_group(method);
    out += fmt::format("    {}: L_avg = {:.4g} cd/m^2, U0 = {:.3f}, Ul = {:.3f}, TI = {:.2f} %\n", method,
                       f.read_double_attribute("L_avg"), f.read_double_attribute("U0"), f.read_double_attribute("Ul"),
                       f.read_double_attribute("TI"));
  }
}

}  // namespace

std::string describe_result_file(const std::string& path) {
  require_regular(path);  // before HDF5 opens it: a FIFO would block
  const std::string kind = file_kind(path);
  check_file(path, kind);
  const h5::File file = h5::File::open_read_only(path);
  const h5::Group root = file.root();
  std::string out = printable(path) + "\n";
  if (kind == "measured_rtable") {
    describe_measured(root, out);
    return out;
  }
  if (kind == "road_luminance") {
    describe_luminance(root, out);
    return out;
  }
  describe_provenance(root, out);
  describe_surface(root, out);
  if (root.exists("rtable")) describe_rtable(root, out);
  if (root.exists("atlas")) describe_atlas(path, out);
  describe_grids(root, out);
  return out;
}

}  // namespace rb
