#pragma once
// Scenes made of one surface object, for the tests of the surface's keys: the scene parsed, or the message of the
// SceneError it raises.
#include <string>

#include "scene/scene.h"

namespace rbtest {

inline rb::Scene parse_surface(const std::string& surface_json) {
  return rb::parse_scene(R"({"surface": )" + surface_json + "}", "test.json");
}

// The SceneError's message, or "" if the surface parses.
inline std::string surface_error(const std::string& surface_json) {
  try {
    parse_surface(surface_json);
  } catch (const rb::SceneError& e) {
    return e.what();
  }
  return "";
}

inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace rbtest
