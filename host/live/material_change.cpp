// What the page may change of the scene in live mode, parsed from a relight request.
#include "live/material_change.h"

#include <algorithm>
#include <cmath>

#include "util/input_error.h"

namespace radiosity {

namespace {

using nlohmann::json;

const char* const kKeys[] = {"material", "colour", "intensity", "on", "reflectance"};

size_t material_index(const json& name, const std::vector<Material>& materials) {
  if (name.is_number_unsigned() && name.get<size_t>() < materials.size()) {
    return name.get<size_t>();
  }
  if (name.is_string()) {
    for (size_t i = 0; i < materials.size(); ++i) {
      if (materials[i].name == name.get<std::string>()) return i;
    }
  }
  throw InputError("material", "no material " + name.dump() + ": give an index below " +
                                   std::to_string(materials.size()) + " or a material's name");
}

double number(const json& value, const std::string& key, double high) {
  if (!value.is_number() || !std::isfinite(value.get<double>()) || value.get<double>() < 0.0 ||
      value.get<double>() > high) {
    throw InputError(key, std::string(std::isinf(high) ? "expects a finite number of 0 or more"
                                                       : "expects a number from 0 to 1") +
                              ", got " + value.dump());
  }
  return value.get<double>();
}

glm::dvec3 triple(const json& value, const std::string& key, double high) {
  if (!value.is_array() || value.size() != 3) {
    throw InputError(key, "expects three numbers [r, g, b], got " + value.dump());
  }
  return {number(value[0], key, high), number(value[1], key, high), number(value[2], key, high)};
}

MaterialChange parse_change(const json& change, const std::vector<Material>& materials) {
  if (!change.is_object()) throw InputError("change", "expects an object, got " + change.dump());
  for (const auto& [key, value] : change.items()) {
    if (std::find(std::begin(kKeys), std::end(kKeys), key) == std::end(kKeys)) {
      throw InputError(key,
                       "unknown key; a change takes material, colour, intensity, on and "
                       "reflectance");
    }
  }
  if (!change.contains("material")) throw InputError("material", "missing: which material?");
  MaterialChange out;
  out.material = material_index(change["material"], materials);
  if (change.contains("colour")) {
    out.colour = triple(change["colour"], "colour", HUGE_VAL);
    const double largest = std::max({out.colour->x, out.colour->y, out.colour->z});
    if (largest == 0.0) throw InputError("colour", "is black; switch the light off instead");
    *out.colour /= largest;
  }
  if (change.contains("intensity")) {
    out.intensity = number(change["intensity"], "intensity", HUGE_VAL);
  }
  if (change.contains("on")) {
    if (!change["on"].is_boolean()) {
      throw InputError("on", "expects true or false, got " + change["on"].dump());
    }
    out.on = change["on"].get<bool>();
  }
  if (change.contains("reflectance")) {
    out.reflectance = triple(change["reflectance"], "reflectance", 1.0);
  }
  return out;
}

}  // namespace

LightState LightState::of(const Material& material) {
  LightState light;
  light.intensity = std::max({material.emission.x, material.emission.y, material.emission.z});
  if (light.intensity > 0.0) light.colour = material.emission / light.intensity;
  return light;
}

std::vector<MaterialChange> parse_material_changes(const std::string& body,
                                                   const std::vector<Material>& materials) {
  const json request = json::parse(body, nullptr, false);
  if (request.is_discarded()) {
    throw InputError("request",
                     "malformed JSON; expects {\"material\": ..., \"intensity\": ...} "
                     "or {\"changes\": [...]}");
  }
  std::vector<MaterialChange> changes;
  if (request.is_object() && request.contains("changes")) {
    if (!request["changes"].is_array() || request.size() != 1) {
      throw InputError("changes", "expects {\"changes\": [change, ...]} and nothing beside it");
    }
    for (const json& change : request["changes"]) {
      changes.push_back(parse_change(change, materials));
    }
  } else {
    changes.push_back(parse_change(request, materials));
  }
  return changes;
}

}  // namespace radiosity
