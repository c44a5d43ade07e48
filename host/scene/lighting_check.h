// Whether a scene can be lit at all: some emitter, and one facing some other geometry.
#pragma once

#include <string>
#include <vector>

#include "scene/scene.h"

namespace radiosity {

// A warning line for each reason the solve would come out black ("" where it can be lit):
// no material emits, or every emitter faces away from all the rest of the scene.
std::vector<std::string> lighting_problems(const Scene& scene, const std::string& where);

}  // namespace radiosity
