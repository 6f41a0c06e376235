#pragma once
// The entry points shared by the fuzz targets (tests/fuzz/fuzz_*.cpp, clang + libFuzzer, ROADBRDF_FUZZ) and by
// the regression test of the normal build (tests/io/test_fuzz_regressions.cpp), so that a crash file found by
// the fuzzer is replayed through exactly the same calls.
//
// Contract of every entry: feed `data` to one importer and return Outcome::parsed or Outcome::rejected (the
// importer threw its documented error type: FormatError for the r-table readers, SceneError for scenes).
// Any other exception escapes; the fuzz targets turn it into abort() (an undocumented exception type is a
// bug: the CLI would report it as an internal failure, exit 1, instead of bad input, exit 2), the regression
// test into a failed check. Parsed results are checked for the invariants the headers promise (sizes, finite
// grids, r >= 0 or NaN); a violation throws InvariantBroken.
#include <hdf5.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <unistd.h>

#include "grids/measured_table.h"
#include "io_in/luminaire_photometry.h"
#include "io_in/result_summary.h"
#include "io_in/road_description.h"
#include "io_in/rtable_formats.h"
#include "io_in/rtable_h5.h"
#include "io_out/checkpoint_file.h"
#include "scene/atlas_spec.h"
#include "scene/scene.h"
#include "scene/scene_spectral.h"

namespace rbfuzz {

enum class Outcome { parsed, rejected };

// A parsed result that breaks its documented contract.
struct InvariantBroken : std::logic_error {
  using std::logic_error::logic_error;
};

inline void require(bool ok, const char* what) {
  if (!ok) throw InvariantBroken(what);
}

// What every reader promises about a MeasuredTable it returns (grids/measured_table.h, io_in/rtable_formats.h).
inline void check_table(const rb::MeasuredTable& t) {
  require(!t.tan_gamma.empty() && !t.beta_deg.empty(), "empty grid");
  require(t.r.size() == t.n_tan() * t.n_beta(), "r size != n_tan * n_beta");
  for (std::size_t i = 0; i < t.n_tan(); ++i) {
    require(std::isfinite(t.tan_gamma[i]) && t.tan_gamma[i] >= 0.0, "tan gamma not finite >= 0");
    if (i > 0) require(t.tan_gamma[i] > t.tan_gamma[i - 1], "tan gamma not increasing");
  }
  for (std::size_t j = 0; j < t.n_beta(); ++j) {
    require(std::isfinite(t.beta_deg[j]) && t.beta_deg[j] >= 0.0 && t.beta_deg[j] <= 180.0, "beta outside [0, 180]");
    if (j > 0) require(t.beta_deg[j] > t.beta_deg[j - 1], "beta not increasing");
  }
  for (const double r : t.r) require(std::isnan(r) || (std::isfinite(r) && r >= 0.0), "r not NaN and not finite >= 0");
  require(t.observation_angle_deg > 0.0 && t.observation_angle_deg < 90.0, "observation angle outside (0, 90)");
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// ---- scene ----
// parse_scene, then what the CLI does next with a scene before any computation: the model and the light source.
inline Outcome fuzz_scene(const std::uint8_t* data, std::size_t size) {
  try {
    const rb::Scene scene = rb::parse_scene(std::string(as_text(data, size)), "fuzz.json");
    const auto model = rb::make_model(scene);
    require(model != nullptr, "no model");
    (void)rb::scene_to_json(scene);
    require(std::isfinite(scene.surface.s) && scene.surface.s > 0.0, "surface.s not finite > 0");
    require(std::isfinite(scene.surface.alpha_v), "alpha_v not finite");
    if (scene.rtable)
      for (const double a : scene.rtable->observation_angles_deg)
        require(a > 0.0 && a < 90.0, "observation angle outside (0, 90)");
    return Outcome::parsed;
  } catch (const rb::SceneError&) {
    return Outcome::rejected;
  }
}

// ---- atlas spec ----
// parse_atlas_spec (its base scene, axes and corner scenes); then what the atlas job reads of it before computing.
inline Outcome fuzz_atlas_spec(const std::uint8_t* data, std::size_t size) {
  try {
    const rb::AtlasSpec spec = rb::parse_atlas_spec(std::string(as_text(data, size)), "fuzz.json");
    require(!spec.axes.empty() && spec.entries >= 1 && spec.entries <= rb::kMaxAtlasEntries, "entries out of bounds");
    std::size_t product = 1;
    for (const rb::AtlasAxis& a : spec.axes) {
      require(!a.values.empty(), "an empty axis");
      for (std::size_t i = 0; i < a.values.size(); ++i)
        require(std::isfinite(a.values[i]) && (i == 0 || a.values[i] > a.values[i - 1]), "axis not finite increasing");
      product *= a.values.size();
    }
    require(product == spec.entries, "entries != product of the axes");
    (void)rb::atlas_spec_to_json(spec);
    (void)rb::atlas_entry_scene(spec, spec.entries - 1);
    return Outcome::parsed;
  } catch (const rb::SceneError&) {
    return Outcome::rejected;
  }
}

// ---- text r-tables: every reader in both grid modes ----
inline Outcome fuzz_rtable_csv(const std::uint8_t* data, std::size_t size) {
  Outcome o = Outcome::rejected;
  for (const auto grid : {rb::GridRequirement::standard, rb::GridRequirement::any}) {
    try {
      check_table(rb::parse_rtable_csv(as_text(data, size), "fuzz.csv", grid));
      o = Outcome::parsed;
    } catch (const rb::FormatError&) {
    }
  }
  return o;
}

inline Outcome fuzz_rtable_grid_text(const std::uint8_t* data, std::size_t size) {
  try {
    check_table(rb::parse_grid_text(as_text(data, size), "fuzz.txt"));
    return Outcome::parsed;
  } catch (const rb::FormatError&) {
    return Outcome::rejected;
  }
}

inline Outcome fuzz_rtable_rtb(const std::uint8_t* data, std::size_t size) {
  Outcome o = Outcome::rejected;
  for (const auto grid : {rb::GridRequirement::standard, rb::GridRequirement::any}) {
    try {
      const rb::RtbTable t = rb::parse_rtb(as_text(data, size), "fuzz.rtb", grid);
      check_table(t.table);
      require(std::isfinite(t.q0) && t.q0 >= 0.0, "q0 not finite >= 0");
      o = Outcome::parsed;
    } catch (const rb::FormatError&) {
    }
  }
  return o;
}

inline Outcome fuzz_rtable_cie_data(const std::uint8_t* data, std::size_t size) {
  Outcome o = Outcome::rejected;
  for (const auto values : {std::optional<rb::ValueScaling>{}, std::optional{rb::ValueScaling::absolute}}) {
    try {
      const rb::CieDataTable t = rb::parse_cie_data(as_text(data, size), "fuzz.dat", values);
      check_table(t.table);
      require(std::isfinite(t.q0) && t.q0 >= 0.0, "Q0 not finite >= 0");
      o = Outcome::parsed;
    } catch (const rb::FormatError&) {
    }
  }
  return o;
}

inline Outcome fuzz_rtable_radiance(const std::uint8_t* data, std::size_t size) {
  try {
    const std::vector<rb::MeasuredTable> tables = rb::parse_radiance_data(as_text(data, size), "fuzz.dat");
    require(!tables.empty(), "no table returned");
    for (std::size_t k = 0; k < tables.size(); ++k) {
      check_table(tables[k]);
      if (k > 0) require(tables[k].observation_angle_deg > tables[k - 1].observation_angle_deg, "angles not increasing");
    }
    return Outcome::parsed;
  } catch (const rb::FormatError&) {
    return Outcome::rejected;
  }
}

// ---- luminaire photometry: the table the reader returns must make a LuminousIntensity, finite everywhere ----
inline void check_intensity(const rb::IntensityTable& t) {
  const rb::LuminousIntensity intensity(t);  // throws std::invalid_argument (escapes: a bug) if the table is broken
  for (double c = -30.0; c <= 390.0; c += 17.5)
    for (double g = 0.0; g <= 180.0; g += 7.5) {
      const double v = intensity.candela(c, g);
      require(std::isfinite(v) && v >= 0.0, "candela not finite >= 0");
    }
}

inline Outcome fuzz_photometry_ldt(const std::uint8_t* data, std::size_t size) {
  try {
    check_intensity(rb::parse_eulumdat(as_text(data, size), "fuzz.ldt"));
    return Outcome::parsed;
  } catch (const rb::FormatError&) {
    return Outcome::rejected;
  }
}

inline Outcome fuzz_photometry_ies(const std::uint8_t* data, std::size_t size) {
  try {
    check_intensity(rb::parse_ies(as_text(data, size), "fuzz.ies"));
    return Outcome::parsed;
  } catch (const rb::FormatError&) {
    return Outcome::rejected;
  }
}

// ---- road description ----
inline Outcome fuzz_road(const std::uint8_t* data, std::size_t size) {
  try {
    const rb::RoadDescription d = rb::parse_road_description(std::string(as_text(data, size)), "fuzz.json", "");
    rb::check_road_setup(d.setup);  // the parser promises a setup the calculation accepts
    return Outcome::parsed;
  } catch (const rb::FormatError&) {
    return Outcome::rejected;
  }
}

// ---- our HDF5 r-table (structured) ----
//
// The HDF5 library (1.10) is not hardened against hostile files: mutating raw file bytes crashes inside
// libhdf5 (see docs/fuzzing.md), which says nothing about our code and drowns everything else. So the input
// bytes do not hold an HDF5 file; they describe one in our layout, which the entry writes with the C API and
// hands to read_rtable_h5. What varies is what our reader must check: which of the five datasets exist (or
// are groups instead), their element type, rank, shape and values (including NaN, infinities, negative,
// non-monotone and huge values), and the requested observation angle.
//
// Byte layout (reading past the end gives zeros):
//   byte 0              requested angle: 0 = NaN (the default), 1..255 = value (b - 1) * 0.5 deg
//   per dataset (r, observation_angle_deg, tan_gamma, beta_deg, tabulated), in that order:
//     kind byte         k % 8 == 0: absent; == 1: a group of that name; else a dataset of element type
//                       (k / 8) % 5 -> float64, float32, int32, uint8, fixed-length string
//     rank byte         % 4 (0 = scalar)
//     one byte per dim  % 8 (so the element count stays <= 343)
//     one byte per element: v < 224 -> v * 0.25; else a special value (0, -0, NaN, +-inf, -1, 90, 180, 1e6,
//                       1e300, -1e300, 1e-300, DBL_MAX, 0.999, 89.999, 1e6 + 1)
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

inline double element_value(std::uint8_t v) {
  static const double specials[] = {0.0,    -0.0,    NAN,     INFINITY, -INFINITY, -1.0,
                                    90.0,   180.0,   1e6,     1e300,    -1e300,    1e-300,
                                    1.7976931348623157e308, 0.999, 89.999, 1e6 + 1};
  if (v < 224) return v * 0.25;
  return specials[(v - 224) % (sizeof specials / sizeof specials[0])];
}

// A temporary file name unique to this process; removed by the caller.
inline std::filesystem::path fuzz_h5_path() {
  const std::filesystem::path dir = std::filesystem::exists("/dev/shm") ? std::filesystem::path("/dev/shm")
                                                                        : std::filesystem::temp_directory_path();
  return dir / ("roadbrdf-fuzz-" + std::to_string(static_cast<long>(::getpid())) + ".h5");
}

struct RemoveOnExit {
  std::filesystem::path path;
  ~RemoveOnExit() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
};

// Writes the file the bytes describe; returns false if the C API refused (then the input is uninteresting).
inline bool write_described_h5(ByteReader& in, const std::filesystem::path& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) return false;
  bool ok = H5Gclose(H5Gcreate2(file, "/rtable", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)) >= 0;
  const char* names[] = {"/rtable/r", "/rtable/observation_angle_deg", "/rtable/tan_gamma", "/rtable/beta_deg",
                         "/rtable/tabulated"};
  for (const char* name : names) {
    const std::uint8_t kind = in.byte();
    if (kind % 8 == 0) continue;
    if (kind % 8 == 1) {
      ok = ok && H5Gclose(H5Gcreate2(file, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)) >= 0;
      continue;
    }
    const int type_index = (kind / 8) % 5;
    const int rank = in.byte() % 4;
    hsize_t dims[3] = {1, 1, 1};
    hsize_t count = 1;
    for (int d = 0; d < rank; ++d) {
      dims[d] = in.byte() % 8;
      count *= dims[d];
    }
    std::vector<double> values(count);
    for (double& v : values) v = element_value(in.byte());
    const hid_t space = rank == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(rank, dims, nullptr);
    hid_t file_type = -1, mem_type = -1;
    std::vector<char> strings;
    switch (type_index) {
      case 0: file_type = H5Tcopy(H5T_IEEE_F64LE); mem_type = H5Tcopy(H5T_NATIVE_DOUBLE); break;
      case 1: file_type = H5Tcopy(H5T_IEEE_F32LE); mem_type = H5Tcopy(H5T_NATIVE_DOUBLE); break;
      case 2: file_type = H5Tcopy(H5T_STD_I32LE); mem_type = H5Tcopy(H5T_NATIVE_DOUBLE); break;
      case 3: file_type = H5Tcopy(H5T_STD_U8LE); mem_type = H5Tcopy(H5T_NATIVE_DOUBLE); break;
      default:
        file_type = H5Tcopy(H5T_C_S1);
        H5Tset_size(file_type, 8);
        mem_type = H5Tcopy(file_type);
        strings.assign(count * 8, 'x');
        break;
    }
    const hid_t dset = H5Dcreate2(file, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (dset >= 0 && count > 0) {
      // Conversions of out-of-range values (NaN to int, 1e300 to float) are HDF5's business; it may refuse.
      const void* buf = type_index == 4 ? static_cast<const void*>(strings.data()) : values.data();
      (void)H5Dwrite(dset, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
    }
    ok = ok && dset >= 0;
    if (dset >= 0) H5Dclose(dset);
    H5Tclose(mem_type);
    H5Tclose(file_type);
    H5Sclose(space);
  }
  ok = H5Fclose(file) >= 0 && ok;
  H5Eclear2(H5E_DEFAULT);
  return ok;
}

inline Outcome fuzz_rtable_h5(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  const std::uint8_t angle_byte = in.byte();
  const double angle = angle_byte == 0 ? NAN : (angle_byte - 1) * 0.5;
  const std::filesystem::path path = fuzz_h5_path();
  const RemoveOnExit remove{path};
  if (!write_described_h5(in, path)) return Outcome::rejected;
  for (const bool keep_all : {false, true}) {
    try {
      check_table(rb::read_rtable_h5(path, angle, keep_all));
    } catch (const rb::FormatError&) {
      return Outcome::rejected;
    }
  }
  return Outcome::parsed;
}

// The raw variant (bytes = the HDF5 file): only for the experiment described in docs/fuzzing.md, not in CI.
inline Outcome fuzz_rtable_h5_raw(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = fuzz_h5_path();
  const RemoveOnExit remove{path};
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return Outcome::rejected;
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  Outcome o = Outcome::rejected;
  try {
    check_table(rb::read_rtable_h5(path));
    o = Outcome::parsed;
  } catch (const rb::FormatError&) {
  }
  return o;
}

// ---- info ----
// A result file whose /rtable datasets, /provenance and /surface attributes the bytes describe (as above, then one
// kind byte per attribute: 0 absent, 1 a string from the next byte, 2 a number from the next byte, 3 an int64),
// summarised by `roadbrdf info` (io_in/result_summary.h): FormatError or a summary, nothing else.
inline void write_described_attributes(ByteReader& in, hid_t file, const char* group,
                                       const std::vector<const char*>& names) {
  const hid_t g = H5Gcreate2(file, group, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0) return;
  const char* strings[] = {"0.1.0", "[\"rough\"]", "{}", "2026-12-13T21:10:21Z", "gaussian", "embrechts_eq4",
                           "R1", "\x1b[2J", "not json {", "[]"};
  for (const char* name : names) {
    const std::uint8_t kind = in.byte() % 4;
    if (kind == 0) continue;
    const hid_t space = H5Screate(H5S_SCALAR);
    if (kind == 1) {
      const char* v = strings[in.byte() % (sizeof strings / sizeof strings[0])];
      const hid_t t = H5Tcopy(H5T_C_S1);
      H5Tset_size(t, std::strlen(v) + 1);
      const hid_t a = H5Acreate2(g, name, t, space, H5P_DEFAULT, H5P_DEFAULT);
      if (a >= 0) H5Awrite(a, t, v), H5Aclose(a);
      H5Tclose(t);
    } else {
      const double v = element_value(in.byte());
      const hid_t t = kind == 2 ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
      const std::int64_t iv = std::isfinite(v) && std::abs(v) < 1e18 ? static_cast<std::int64_t>(v) : 0;
      const hid_t a = H5Acreate2(g, name, t, space, H5P_DEFAULT, H5P_DEFAULT);
      if (a >= 0) H5Awrite(a, t, kind == 2 ? static_cast<const void*>(&v) : &iv), H5Aclose(a);
    }
    H5Sclose(space);
  }
  H5Gclose(g);
}

inline Outcome fuzz_info(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  const std::filesystem::path path = fuzz_h5_path();
  const RemoveOnExit remove{path};
  if (!write_described_h5(in, path)) return Outcome::rejected;
  {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    if (file < 0) return Outcome::rejected;
    write_described_attributes(in, file, "/provenance",
                               {"tool_version", "git_commit", "scene_json", "scene_given_json", "effects", "tolerance",
                                "threads", "wall_time_s", "created_utc", "plan", "skipped_effects"});
    write_described_attributes(in, file, "/surface",
                               {"n", "k", "s", "alpha_s", "alpha_sc", "alpha_v", "slope_distribution",
                                "slope_parameters", "alpha_sc_ref", "shadowing"});
    H5Fclose(file);
    H5Eclear2(H5E_DEFAULT);
  }
  try {
    const std::string summary = rb::describe_result_file(path.string());
    for (const char c : summary) require(c == '\n' || static_cast<unsigned char>(c) >= 0x20, "a control character printed");
    return Outcome::parsed;
  } catch (const rb::FormatError&) {
    return Outcome::rejected;
  }
}

// ---- checkpoint ----
// A checkpoint whose /checkpoint attributes and second-order table the bytes describe (first byte: bit 0 the right
// fingerprint, bit 1 ready; then the table as the /rtable datasets above, as "cells" and "done"), resumed as a run
// would resume it: it is refused (CheckpointConflict), started over, or resumed, and every cell the store then
// offers is a possible estimate; nothing else may escape.
inline Outcome fuzz_checkpoint(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  const std::filesystem::path target = fuzz_h5_path().replace_extension(".out.h5");
  const std::filesystem::path path = rb::checkpoint_path_of(target);
  const RemoveOnExit remove_partial{path}, remove_target{target};
  const std::string fingerprint = R"({"command":"fuzz"})";
  const std::uint8_t flags = in.byte();
  {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (file < 0) return Outcome::rejected;
    const hid_t g = H5Gcreate2(file, "/checkpoint", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const std::string fp = (flags & 1) ? fingerprint : std::string("{\"command\":\"other\"}");
    const std::string hash = rb::fingerprint_hash(fp);
    for (const auto& [name, value] : {std::pair{"fingerprint", fp}, std::pair{"fingerprint_hash", hash}}) {
      const hid_t t = H5Tcopy(H5T_C_S1), space = H5Screate(H5S_SCALAR);
      H5Tset_size(t, value.size() + 1);
      const hid_t a = H5Acreate2(g, name, t, space, H5P_DEFAULT, H5P_DEFAULT);
      if (a >= 0) H5Awrite(a, t, value.c_str()), H5Aclose(a);
      H5Tclose(t), H5Sclose(space);
    }
    const std::int64_t ready = (flags & 2) ? 1 : 0;
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(g, "ready", H5T_NATIVE_INT64, space, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0) H5Awrite(a, H5T_NATIVE_INT64, &ready), H5Aclose(a);
    H5Sclose(space);
    H5Gclose(H5Gcreate2(file, "/checkpoint/second_order", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Gclose(H5Gcreate2(file, "/checkpoint/second_order/rtable_0", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Gclose(g);
    H5Fclose(file);
  }
  // The table's datasets, as the /rtable ones above but under the checkpoint's names.
  {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    if (file < 0) return Outcome::rejected;
    for (const char* name : {"/checkpoint/second_order/rtable_0/cells", "/checkpoint/second_order/rtable_0/done"}) {
      const int rank = 1 + in.byte() % 2;
      hsize_t dims[2] = {static_cast<hsize_t>(in.byte() % 8), rank == 2 ? static_cast<hsize_t>(in.byte() % 8) : 1};
      std::vector<double> values(dims[0] * dims[1]);
      for (double& v : values) v = element_value(in.byte());
      const hid_t space = H5Screate_simple(rank, dims, nullptr);
      const hid_t d = H5Dcreate2(file, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      if (d >= 0 && !values.empty()) H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
      if (d >= 0) H5Dclose(d);
      H5Sclose(space);
    }
    H5Fclose(file);
    H5Eclear2(H5E_DEFAULT);
  }
  const std::vector<rb::CheckpointSecondOrderStore::Table> tables{{0, 7}};
  rb::SecondOrderSettings limits;
  limits.min_paths = 16;
  limits.max_paths = 1L << 20;
  try {
    rb::CheckpointFile cp(target, fingerprint, "{}", rb::CheckpointPolicy::resume, {},
                          [&](const rb::h5::Group& root) { return rb::CheckpointSecondOrderStore::check_tables(root, tables); });
    rb::CheckpointSecondOrderStore store(cp, tables, limits);
    for (long c = 0; c < 7; ++c)
      if (const auto cell = store.known(0, c))
        require(std::isfinite(cell->value) && std::isfinite(cell->std_error) && cell->std_error >= 0 &&
                    cell->paths >= limits.min_paths && cell->paths <= limits.max_paths,
                "an impossible cell offered as known");
    store.release();
    return Outcome::parsed;
  } catch (const rb::CheckpointConflict&) {
    return Outcome::rejected;
  }
}

}  // namespace rbfuzz
