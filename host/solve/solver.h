// Solving: mesh + scene + settings -> radiosity per element, by the chosen method and backend.
#pragma once

#include "mesh/mesh.h"
#include "scene/scene.h"
#include "solve/settings.h"
#include "solve/solution.h"

namespace radiosity {

// Throws InputError when the problem cannot be solved as asked (too large for memory, too large
// for the direct method).
Solution solve(const Scene& scene, const Mesh& mesh, const SolveSettings& settings);

}  // namespace radiosity
