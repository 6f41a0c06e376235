// The 4D result file (io_out/grid4d_file.h) built in one piece and built in a checkpoint: the two paths of
// run_grid4d_to_file give the same file. The command line always checkpoints a 4D grid; a library caller need not.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "io_in/layout_check.h"
#include "io_out/checkpoint_file.h"
#include "io_out/grid4d_file.h"
#include "scene/scene.h"
#include "storage/hdf5.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace rb;

namespace {

// Every dataset of /brdf4d and the r-table that every result file carries, value by value.
void check_same_file(const fs::path& a, const fs::path& b, bool second_order) {
  const auto fa = h5::File::open_read_only(a.string());
  const auto fb = h5::File::open_read_only(b.string());
  std::vector<std::string> paths = {"brdf4d/q", "brdf4d/terms/rough", "brdf4d/terms/volume", "brdf4d/rho_surf",
                                    "brdf4d/specular_albedo", "brdf4d/theta_i_deg", "brdf4d/phi_o_deg"};
  if (second_order) {
    paths.push_back("brdf4d/terms/second_order");
    paths.push_back("brdf4d/terms/second_order_stderr");
  }
  for (const std::string& p : paths) {
    INFO(p);
    REQUIRE(fa.root().exists(p));
    REQUIRE(fb.root().exists(p));
    const std::vector<double> va = fa.root().open_dataset(p).read_doubles();
    const std::vector<double> vb = fb.root().open_dataset(p).read_doubles();
    REQUIRE(va.size() == vb.size());
    CHECK(va == vb);
  }
  CHECK(fa.root().exists("brdf4d/terms/second_order") == second_order);
  CHECK(fb.root().exists("brdf4d/terms/second_order") == second_order);
}

void check_both_paths(const std::string& name, const std::string& scene_json, bool second_order) {
  const fs::path dir = rbtest::temp_dir("io_grid4d_file_" + name);
  const Scene scene = parse_scene(scene_json, name);
  const fs::path whole = dir / "whole.h5", checkpointed = dir / "checkpointed.h5";
  const Grid4DJobReport r1 = run_grid4d_to_file(scene, whole.string(), 1);
  CheckpointRequest cp;
  cp.enabled = true;
  const Grid4DJobReport r2 = run_grid4d_to_file(scene, checkpointed.string(), 1, {}, cp);
  CHECK(r1.planes_resumed == 0);
  CHECK(r2.planes_resumed == 0);
  CHECK(r1.cells == r2.cells);
  check_same_file(whole, checkpointed, second_order);
  // Neither leaves a checkpoint or a temporary beside the result, and both conform to the layout.
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++entries;
    INFO(e.path().string());
    CHECK((e.path() == whole || e.path() == checkpointed));
  }
  CHECK(entries == 2);
  for (const fs::path& p : {whole, checkpointed}) {
    const std::vector<std::string> problems = check_layout(p.string(), output_layout());
    INFO(p.string());
    for (const std::string& m : problems) INFO(m);
    CHECK(problems.empty());
  }
}

}  // namespace

TEST_CASE("4D file: built in one piece it equals the file built in a checkpoint (anisotropic slopes)") {
  check_both_paths("aniso", R"({"surface": {"n": 1.5, "s": 1.0, "alpha_v": 0.0,
      "slopes": {"type": "anisotropic_gaussian", "s_x": 0.7, "s_y": 2.0, "orientation_deg": 25}},
      "outputs": {"brdf": {"theta_step_deg": 15, "phi_step_deg": 30}}, "threads": 2})",
                   false);
}

TEST_CASE("4D file: built in one piece it equals the file built in a checkpoint (with second order)") {
  check_both_paths("second_order", R"({"surface": {"n": 1.5, "s": 0.4, "alpha_v": 0.2,
      "slopes": {"type": "anisotropic_gaussian", "s_x": 0.3, "s_y": 0.5, "orientation_deg": 0}},
      "accuracy": {"second_order": {"enabled": true, "relative": 0.05, "absolute": 1e-4}},
      "outputs": {"brdf": {"theta_step_deg": 15, "phi_step_deg": 30}}, "seed": 9, "threads": 2})",
                   true);
}
