// The closed unit cube (scenes/furnace-cube.obj's faces) with only its first face lit, every
// face of reflectance rho: sum(A B) = sum(A E) / (1 - rho) exactly, per channel.
#pragma once

#include <glm/vec3.hpp>
#include <string>

#include "scene/scene.h"
#include "scene/scene_file.h"

namespace radiosity {

inline Scene lit_cube(double rho, glm::dvec3 emission = glm::dvec3(1.0)) {
  const Scene furnace = load_obj(std::string(RADIOSITY_SCENES_DIR) + "/furnace-cube.obj");
  Scene scene;
  scene.polygons = furnace.polygons;
  scene.materials.push_back(Material{"wall", glm::dvec3(rho), glm::dvec3(0.0)});
  scene.materials.push_back(Material{"lamp", glm::dvec3(rho), emission});
  for (Polygon& p : scene.polygons) p.material = 0;
  scene.polygons[0].material = 1;
  return scene;
}

}  // namespace radiosity
