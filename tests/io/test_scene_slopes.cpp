// surface.slopes in scene files: every type parses into its distribution, the model uses it, mistakes are
// reported with the field, and the result file records the distribution.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "storage/hdf5.h"
#include "io_in/layout_check.h"
#include "io_out/result_file.h"
#include "scene/scene.h"
#include "model/anisotropic_gaussian_slopes.h"
#include "model/gaussian_slopes.h"
#include "model/mixture_slopes.h"
#include "model/student_t_slopes.h"
#include "model/tabulated_slopes.h"
#include "plan/job.h"

#include "surface_scene.h"

using namespace rb;

namespace {
Scene parse(const std::string& surface_json) { return rbtest::parse_surface(surface_json); }
std::string error_of(const std::string& surface_json) { return rbtest::surface_error(surface_json); }
using rbtest::contains;
}  // namespace

TEST_CASE("no slopes: the Gaussian of surface.s, as before") {
  const Scene s = parse(R"({"n": 1.5, "s": 0.8})");
  CHECK(!s.slopes);
  CHECK(make_model(s)->slopes().name() == "gaussian");
  CHECK(contains(error_of(R"({"n": 1.5})"), "surface.s"));
}

TEST_CASE("every slope type parses into its distribution") {
  {
    const Scene s = parse(R"({"n": 1.5, "s": 0.8, "slopes": {"type": "gaussian"}})");
    const auto* g = dynamic_cast<const GaussianSlopes*>(s.slopes.get());
    REQUIRE(g);
    CHECK(g->s() == 0.8);
  }
  {
    const Scene s = parse(R"({"n": 1.5, "slopes": {"type": "anisotropic_gaussian", "s_x": 0.5, "s_y": 2, "orientation_deg": 90}})");
    const auto* a = dynamic_cast<const AnisotropicGaussianSlopes*>(s.slopes.get());
    REQUIRE(a);
    CHECK(a->s_x() == 0.5);
    CHECK(a->s_y() == 2.0);
    CHECK(a->orientation() == doctest::Approx(kPi / 2));
    // No surface.s: recorded as the Gaussian s of the same alpha_sc_ref = s_x s_y / 4.
    CHECK(s.surface.s == doctest::Approx(1.0));
    CHECK(make_model(s)->alpha_sc() == doctest::Approx(0.25));
  }
  {
    const Scene s = parse(R"({"n": 1.5, "s": 0.9, "slopes": {"type": "student_t", "shape": 2}})");
    const auto* t = dynamic_cast<const StudentTSlopes*>(s.slopes.get());
    REQUIRE(t);
    CHECK(t->s() == 0.9);
    CHECK(t->shape() == 2.0);
  }
  {
    const Scene s = parse(R"({"n": 1.5, "s": 1, "slopes": {"type": "mixture", "weights": [3, 1],
        "components": [{"type": "gaussian", "s": 0.5}, {"type": "student_t", "s": 4, "shape": 3}]}})");
    const auto* m = dynamic_cast<const MixtureSlopes*>(s.slopes.get());
    REQUIRE(m);
    CHECK(m->weights()[0] == doctest::Approx(0.75));
    CHECK(m->components()[1]->name() == "student_t");
  }
  {
    const Scene s = parse(R"({"n": 1.5, "slopes": {"type": "tabulated", "slope": [0, 0.5, 1, 2], "density": [4, 3, 1, 0]}})");
    const auto* t = dynamic_cast<const TabulatedSlopes*>(s.slopes.get());
    REQUIRE(t);
    CHECK(t->slope_samples().size() == 4);
  }
}

TEST_CASE("slope mistakes name the field") {
  CHECK(contains(error_of(R"({"n": 1.5, "s": 1, "slopes": {"type": "gaussian", "s_x": 2}})"), "surface.slopes.s_x"));
  CHECK(contains(error_of(R"({"n": 1.5, "slopes": {"type": "anisotropic_gaussian", "s_x": 2}})"), "surface.slopes.s_y"));
  CHECK(contains(error_of(R"({"n": 1.5, "s": 1, "slopes": {"type": "student_t", "shape": 1.5}})"), "surface.slopes.shape"));
  CHECK(contains(error_of(R"({"n": 1.5, "s": 1, "slopes": {"type": "student_t"}})"), "surface.slopes.shape"));
  CHECK(contains(error_of(R"({"n": 1.5, "slopes": {"type": "student_t", "shape": 3}})"), "surface.slopes.s"));
  CHECK(contains(error_of(R"({"n": 1.5, "s": 1, "slopes": {"type": "mixture", "weights": [1, 2], "components": [{"type": "gaussian"}]}})"),
                 "surface.slopes.weights"));
  CHECK(contains(error_of(R"({"n": 1.5, "s": 1, "slopes": {"type": "mixture", "weights": [0], "components": [{"type": "gaussian"}]}})"),
                 "surface.slopes.weights"));
  CHECK(contains(error_of(R"({"n": 1.5, "s": 1, "slopes": {"type": "mixture", "weights": [1], "components": [{"type": "gaussian", "shape": 3}]}})"),
                 "surface.slopes.components[0].shape"));
  CHECK(contains(error_of(R"({"n": 1.5, "slopes": {"type": "tabulated", "slope": [0, 2, 1], "density": [1, 1, 0]}})"),
                 "strictly increasing"));
  CHECK(contains(error_of(R"({"n": 1.5, "slopes": {"type": "tabulated", "slope": [0, 1], "density": [1, -1]}})"), "density"));
  CHECK(contains(error_of(R"({"n": 1.5, "s": 1, "slopes": {"type": "weibull"}})"), "surface.slopes.type"));
  // alpha_sc is checked against the distribution's alpha_sc_ref (s_x s_y / 4 = 0.25 here).
  CHECK(contains(error_of(R"({"n": 1.5, "alpha_sc": 0.3, "slopes": {"type": "anisotropic_gaussian", "s_x": 0.5, "s_y": 2}})"), "alpha_sc"));
  CHECK(error_of(R"({"n": 1.5, "alpha_sc": 0.2, "slopes": {"type": "anisotropic_gaussian", "s_x": 0.5, "s_y": 2}})") == "");
  // A BRDF grid for anisotropic slopes is accepted: `roadbrdf grid` then computes the 4D grid (issue 4).
  CHECK_NOTHROW(parse_scene(
      R"({"surface": {"n": 1.5, "slopes": {"type": "anisotropic_gaussian", "s_x": 0.5, "s_y": 2}}, "outputs": {"brdf": {}}})", "t"));
}

TEST_CASE("the job uses the scene's slopes and the result file records them") {
  const Scene scene = parse_scene(
      R"({"name": "t", "surface": {"n": 1.5, "s": 0.7, "alpha_v": 0.1, "slopes": {"type": "student_t", "shape": 2.5}},
          "accuracy": {"tolerance": 1e-4}, "threads": 1})",
      "t");
  const JobResult job = run_job(scene);
  CHECK(job.model->slopes().name() == "student_t");
  std::filesystem::create_directories(ROADBRDF_TEST_TMP);
  const std::string path = std::string(ROADBRDF_TEST_TMP) + "/scene_slopes.h5";
  write_result_file(path, record_of(scene, job, 0.0), content_of(job));
  const h5::File f = h5::File::open_read_only(path);
  const h5::Group surf = f.root().open_group("surface");
  CHECK(surf.read_string_attribute("slope_distribution") == "student_t");
  const auto params = nlohmann::json::parse(surf.read_string_attribute("slope_parameters"));
  CHECK(params["type"] == "student_t");
  CHECK(params["shape"].get<double>() == 2.5);
  CHECK(surf.read_double_attribute("alpha_sc_ref") == doctest::Approx(0.25 * 0.49));
}
