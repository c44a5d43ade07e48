// LiveSession: the resident solve of `radiosity serve` and what the page is sent of it: the
// scene's materials, the solved mesh as a .glb, and after each change its new radiance.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cl/runtime.h"
#include "live/material_change.h"
#include "output/exported_mesh.h"
#include "output/vertex_field.h"
#include "scene/scene.h"
#include "solve/resident_solve.h"
#include "solve/settings.h"

namespace radiosity {

// Not thread-safe: the server calls it under one lock.
class LiveSession {
 public:
  // Solves the scene once. `camera` and `aspect_ratio` go into the .glb for the page's view.
  LiveSession(Scene scene, const SolveSettings& settings, ClRuntime* runtime,
              std::optional<Camera> camera, double aspect_ratio);

  // {"materials": [{"index", "name", "reflectance", "colour", "intensity", "on", "light"}],
  //  "mesh_version", "exposure_scale"}; "light" for a material that emits or did.
  nlohmann::json description() const;
  // The solved mesh as the page loads it: the leaves, B / pi per vertex (made on request, as
  // most solves send the radiance alone).
  std::string model_glb() const;

  // Applies every change or (InputError) none; the next solve() solves for them.
  void apply(const std::vector<MaterialChange>& changes);
  const std::vector<Material>& materials() const { return solve_.scene().materials; }
  // Whether apply() left changes that no solve has seen.
  bool pending() const { return pending_; }
  // Solves for the changes applied, calling `progress` with (iteration, residual) after every
  // iteration. Returns {"mesh_changed", "mesh_version", "radiance" (while the mesh is the same:
  // three float32s per vertex of the .glb, little-endian, in base64), "iterations", "residual", "converged",
  // "radiated_power" (sum of A B over the channels), "solve_s" (the solver's seconds, without
  // the mesh and colours made after it), "update_s" (the seconds those took), "timings_s" (the
  // solver's phases; on a device "device", its kernels' and transfers' own), "leaves",
  // "links"}: where the hierarchy split, the page loads model_glb() again.
  nlohmann::json solve(const std::function<void(long long, double)>& progress);

 private:
  // Keeps the exported mesh of `result`, and returns what solve() does of it.
  nlohmann::json take(const HierarchicalResult& result);

  ResidentSolve solve_;
  std::optional<Camera> camera_;
  double aspect_ratio_;
  int threads_;  // SolveSettings::threads, for the radiance of each update
  std::vector<LightState> lights_;  // per material
  std::vector<bool> emitted_;       // per material: whether it has ever emitted
  bool pending_ = false;
  // The first solve's exposure, kept so that a brighter light shows brighter.
  std::optional<double> exposure_scale_;
  VertexField field_;   // of the resident solve's leaves
  int mesh_version_ = 0;  // the resident solve's leaves_version() that field_ was made for
  ExportedMesh exported_;
};

}  // namespace radiosity
