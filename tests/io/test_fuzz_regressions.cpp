// Replays every input the fuzzers ever crashed on (tests/fuzz/regressions/<target>/) and every seed
// (tests/fuzz/corpus/<target>/) through the fuzz entry points (tests/fuzz/fuzz_entries.h) in the normal build:
// each must either parse or be rejected with the importer's documented error type, never crash, never throw
// anything else, and never return a table that breaks its contract. See docs/fuzzing.md.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz/fuzz_entries.h"

namespace {

using Entry = rbfuzz::Outcome (*)(const std::uint8_t*, std::size_t);

std::vector<std::uint8_t> slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Runs every file of tests/fuzz/<kind>/<target>; returns how many there were.
int replay(const std::string& kind, const std::string& target, Entry entry) {
  const std::filesystem::path dir = std::filesystem::path(ROADBRDF_SOURCE_DIR) / "tests" / "fuzz" / kind / target;
  if (!std::filesystem::is_directory(dir)) return 0;
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file() || name == "README.md" || name.front() == '.') continue;
    const std::vector<std::uint8_t> bytes = slurp(e.path());
    INFO("input: " << e.path().string());
    CHECK_NOTHROW((void)entry(bytes.data(), bytes.size()));
    ++n;
  }
  return n;
}

struct Target {
  const char* name;
  Entry entry;
};
const Target kTargets[] = {
    {"fuzz_scene", rbfuzz::fuzz_scene},           {"fuzz_rtable_csv", rbfuzz::fuzz_rtable_csv},
    {"fuzz_rtable_grid_text", rbfuzz::fuzz_rtable_grid_text}, {"fuzz_rtable_rtb", rbfuzz::fuzz_rtable_rtb},
    {"fuzz_rtable_h5", rbfuzz::fuzz_rtable_h5},   {"fuzz_info", rbfuzz::fuzz_info},
    {"fuzz_checkpoint", rbfuzz::fuzz_checkpoint},
    {"fuzz_rtable_cie_data", rbfuzz::fuzz_rtable_cie_data}, {"fuzz_rtable_radiance", rbfuzz::fuzz_rtable_radiance},
    {"fuzz_photometry_ldt", rbfuzz::fuzz_photometry_ldt},   {"fuzz_photometry_ies", rbfuzz::fuzz_photometry_ies},
    {"fuzz_road", rbfuzz::fuzz_road},             {"fuzz_atlas_spec", rbfuzz::fuzz_atlas_spec},
};

}  // namespace

TEST_CASE("every input a fuzzer crashed on now parses or is rejected cleanly") {
  for (const Target& t : kTargets) {
    CAPTURE(t.name);
    replay("regressions", t.name, t.entry);
  }
}

TEST_CASE("every seed of the fuzz corpora parses or is rejected cleanly, and the valid seeds parse") {
  for (const Target& t : kTargets) {
    CAPTURE(t.name);
    CHECK(replay("corpus", t.name, t.entry) > 0);
  }
  // The seeds that are valid files must be accepted, or the fuzzer would start from rejected inputs only.
  auto outcome = [](const std::string& target, const std::string& file, Entry entry) {
    const auto bytes = slurp(std::filesystem::path(ROADBRDF_SOURCE_DIR) / "tests/fuzz/corpus" / target / file);
    return entry(bytes.data(), bytes.size());
  };
  CHECK(outcome("fuzz_scene", "R3-gaussian.scene.json", rbfuzz::fuzz_scene) == rbfuzz::Outcome::parsed);
  CHECK(outcome("fuzz_scene", "missing_s.json", rbfuzz::fuzz_scene) == rbfuzz::Outcome::rejected);
  CHECK(outcome("fuzz_rtable_csv", "R3.csv", rbfuzz::fuzz_rtable_csv) == rbfuzz::Outcome::parsed);
  CHECK(outcome("fuzz_rtable_csv", "small_any_grid.csv", rbfuzz::fuzz_rtable_csv) == rbfuzz::Outcome::parsed);
  CHECK(outcome("fuzz_rtable_grid_text", "R3.txt", rbfuzz::fuzz_rtable_grid_text) == rbfuzz::Outcome::parsed);
  CHECK(outcome("fuzz_rtable_rtb", "R3.rtb", rbfuzz::fuzz_rtable_rtb) == rbfuzz::Outcome::parsed);
  CHECK(outcome("fuzz_rtable_rtb", "small.rtb", rbfuzz::fuzz_rtable_rtb) == rbfuzz::Outcome::parsed);
  CHECK(outcome("fuzz_rtable_cie_data", "R3.dat", rbfuzz::fuzz_rtable_cie_data) == rbfuzz::Outcome::parsed);
  CHECK(outcome("fuzz_rtable_cie_data", "small_crlf_ctrlz.dat", rbfuzz::fuzz_rtable_cie_data) == rbfuzz::Outcome::parsed);
  CHECK(outcome("fuzz_rtable_radiance", "three_angles.dat", rbfuzz::fuzz_rtable_radiance) == rbfuzz::Outcome::parsed);
  CHECK(outcome("fuzz_rtable_radiance", "evenly_spaced.dat", rbfuzz::fuzz_rtable_radiance) == rbfuzz::Outcome::parsed);
  CHECK(outcome("fuzz_photometry_ldt", "synthetic-road.ldt", rbfuzz::fuzz_photometry_ldt) == rbfuzz::Outcome::parsed);
  CHECK(outcome("fuzz_photometry_ldt", "isym4.ldt", rbfuzz::fuzz_photometry_ldt) == rbfuzz::Outcome::parsed);
  CHECK(outcome("fuzz_photometry_ies", "synthetic-road.ies", rbfuzz::fuzz_photometry_ies) == rbfuzz::Outcome::parsed);
  CHECK(outcome("fuzz_road", "two-lane-r3.json", rbfuzz::fuzz_road) == rbfuzz::Outcome::parsed);
  CHECK(outcome("fuzz_road", "unknown_key.json", rbfuzz::fuzz_road) == rbfuzz::Outcome::rejected);
  CHECK(outcome("fuzz_atlas_spec", "example.json", rbfuzz::fuzz_atlas_spec) == rbfuzz::Outcome::parsed);
  CHECK(outcome("fuzz_atlas_spec", "bad_corner.json", rbfuzz::fuzz_atlas_spec) == rbfuzz::Outcome::rejected);
  CHECK(outcome("fuzz_rtable_h5", "valid_1x2x2", rbfuzz::fuzz_rtable_h5) == rbfuzz::Outcome::parsed);
  CHECK(outcome("fuzz_rtable_h5", "two_angles_no_mask", rbfuzz::fuzz_rtable_h5) == rbfuzz::Outcome::parsed);
  CHECK(outcome("fuzz_rtable_h5", "group_instead", rbfuzz::fuzz_rtable_h5) == rbfuzz::Outcome::rejected);
}
