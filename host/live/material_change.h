// What the page may change of the scene in live mode: a light's colour, intensity and switch,
// a material's reflectance. Parsed from the JSON of a relight request.
#pragma once

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace radiosity {

// A material's light as the page shows it: E = colour * intensity while on, else 0. The colour's
// largest channel is 1 (black for a material that has never emitted), so intensity is the
// largest channel of E.
struct LightState {
  glm::dvec3 colour{0.0};
  double intensity = 0.0;
  bool on = true;

  static LightState of(const Material& material);
  glm::dvec3 emission() const { return on ? colour * intensity : glm::dvec3(0.0); }
};

// One change of one material; what is unset stays as it was.
struct MaterialChange {
  size_t material = 0;
  std::optional<glm::dvec3> colour;
  std::optional<double> intensity;
  std::optional<bool> on;
  std::optional<glm::dvec3> reflectance;
};

// The changes of a request body: one change as an object, or {"changes": [change, ...]}. A change
// names its material by index or name ("material": 2 or "material": "light") and gives any of
// "colour" ([r, g, b], 0 or more, not all 0), "intensity" (0 or more), "on" (true or false) and
// "reflectance" ([r, g, b] from 0 to 1). Throws InputError naming the field for malformed JSON,
// an unknown material or key, or a value out of range.
std::vector<MaterialChange> parse_material_changes(const std::string& body,
                                                   const std::vector<Material>& materials);

}  // namespace radiosity
