// surface.volume in scene files: the Lambertian default, the rough-diffuse lobe with its roughness, mistakes
// reported with the field, the scene written back as run, and the lobe recorded in /surface.
#include <doctest/doctest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "scene/scene.h"

#include "surface_scene.h"

using namespace rb;

namespace {
Scene parse(const std::string& surface_json) { return rbtest::parse_surface(surface_json); }
std::string error_of(const std::string& surface_json) { return rbtest::surface_error(surface_json); }
using rbtest::contains;
}  // namespace

TEST_CASE("surface.volume: Lambertian by default, rough_diffuse with its roughness") {
  const Scene a = parse(R"({"n": 1.5, "s": 0.8, "alpha_v": 0.2})");
  CHECK(a.surface.volume.type == VolumeLobeType::lambertian);
  CHECK(a.surface.volume.is_lambertian());
  const Scene b = parse(R"({"n": 1.5, "s": 0.8, "alpha_v": 0.2, "volume": {"type": "rough_diffuse", "roughness": 0.4}})");
  CHECK(b.surface.volume.type == VolumeLobeType::rough_diffuse);
  CHECK(b.surface.volume.roughness == 0.4);
  CHECK(make_model(b)->volume_lobe().roughness == 0.4);
  const Scene c = parse(R"({"n": 1.5, "s": 0.8, "volume": {"type": "lambertian"}})");
  CHECK(c.surface.volume.is_lambertian());
}

TEST_CASE("surface.volume round-trips through scene_to_json") {
  const Scene b = parse(R"({"n": 1.5, "s": 0.8, "alpha_v": 0.2, "volume": {"type": "rough_diffuse", "roughness": 0.4}})");
  const nlohmann::json j = scene_to_json(b);
  CHECK(j["surface"]["volume"]["type"] == "rough_diffuse");
  CHECK(j["surface"]["volume"]["roughness"] == 0.4);
  const Scene again = parse_scene(j.dump(), "again.json");
  CHECK(again.surface.volume.type == VolumeLobeType::rough_diffuse);
  CHECK(again.surface.volume.roughness == 0.4);
  CHECK(scene_to_json(default_scene())["surface"]["volume"]["type"] == "lambertian");
}

TEST_CASE("surface.volume mistakes name the field and the allowed range") {
  CHECK(contains(error_of(R"({"n": 1.5, "s": 1, "volume": {"type": "rough_diffuse"}})"), "surface.volume.roughness: missing"));
  CHECK(contains(error_of(R"({"n": 1.5, "s": 1, "volume": {"type": "lambertian", "roughness": 0.1}})"),
                 "not a parameter of volume of type lambertian"));
  CHECK(!error_of(R"({"n": 1.5, "s": 1, "volume": {"type": "rough_diffuse", "roughness": 1.5}})").empty());
  CHECK(!error_of(R"({"n": 1.5, "s": 1, "volume": {"type": "rough_diffuse", "roughness": -0.1}})").empty());
  CHECK(!error_of(R"({"n": 1.5, "s": 1, "volume": {"type": "oren"}})").empty());
  CHECK(!error_of(R"({"n": 1.5, "s": 1, "volume": {"roughness": 0.2}})").empty());
  CHECK(!error_of(R"({"n": 1.5, "s": 1, "volume": {"type": "rough_diffuse", "roughness": 0.2, "x": 1}})").empty());
}

TEST_CASE("surface.volume.single_scattering: its share for either type, written back, and checked") {
  const Scene a = parse(R"({"n": 1.5, "s": 0.8, "volume": {"type": "rough_diffuse", "roughness": 0.4,
                             "single_scattering": 0.3}})");
  CHECK(a.surface.volume.single_scattering == 0.3);
  CHECK(make_model(a)->volume_lobe().single_scattering == 0.3);
  const Scene b = parse(R"({"n": 1.5, "s": 0.8, "volume": {"type": "lambertian", "single_scattering": 0.5}})");
  CHECK(b.surface.volume.single_scattering == 0.5);
  CHECK_FALSE(b.surface.volume.is_lambertian());
  const nlohmann::json j = scene_to_json(a);
  CHECK(j["surface"]["volume"]["single_scattering"] == 0.3);
  CHECK(parse_scene(j.dump(), "again.json").surface.volume.single_scattering == 0.3);
  // Without a share the scene is written as before: no key.
  CHECK_FALSE(scene_to_json(default_scene())["surface"]["volume"].contains("single_scattering"));
  const std::string high = error_of(R"({"n": 1.5, "s": 1, "volume": {"type": "lambertian", "single_scattering": 1.5}})");
  INFO(high);
  CHECK(contains(high, "single_scattering"));
  CHECK(!error_of(R"({"n": 1.5, "s": 1, "volume": {"type": "lambertian", "single_scattering": -0.1}})").empty());
}

TEST_CASE("surface.volume.phase_asymmetry: the single scatterers' asymmetry, written back, and checked") {
  const Scene a = parse(R"({"n": 1.5, "s": 0.8, "volume": {"type": "lambertian", "single_scattering": 0.3,
                             "phase_asymmetry": 0.7}})");
  CHECK(a.surface.volume.phase_asymmetry == 0.7);
  CHECK(make_model(a)->volume_lobe().phase_asymmetry == 0.7);
  const nlohmann::json j = scene_to_json(a);
  CHECK(j["surface"]["volume"]["phase_asymmetry"] == 0.7);
  CHECK(parse_scene(j.dump(), "again.json").surface.volume.phase_asymmetry == 0.7);
  CHECK_FALSE(scene_to_json(default_scene())["surface"]["volume"].contains("phase_asymmetry"));
  for (const char* bad : {"0.96", "-1", "2"}) {
    const std::string e = error_of(std::string(R"({"n": 1.5, "s": 1, "volume": {"type": "lambertian", "single_scattering": 0.5, "phase_asymmetry": )") +
                                   bad + "}}");
    INFO(e);
    CHECK(contains(e, "phase_asymmetry"));
  }
  // The lambertian type names it among its keys.
  const std::string r = error_of(R"({"n": 1.5, "s": 1, "volume": {"type": "lambertian", "roughness": 0.2}})");
  CHECK(contains(r, "phase_asymmetry"));
}
