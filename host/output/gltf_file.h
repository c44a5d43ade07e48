// glTF 2.0 binary (.glb) export: one unlit triangle mesh (KHR_materials_unlit) whose vertices
// carry COLOR_0 (tone-mapped, linear, as the PNG output before its sRGB encoding) and _RADIANCE
// (B / pi, linear, for a viewer's own exposure), and the scene's camera where it has one.
#pragma once

#include <optional>
#include <string>

#include "output/exported_mesh.h"
#include "output/output_file.h"
#include "scene/scene.h"

namespace radiosity {

// The .glb file's bytes; throws std::runtime_error for a mesh without triangles or over 4 GiB.
std::string glb_bytes(const ExportedMesh& mesh, const std::optional<Camera>& camera,
                      double aspect_ratio);
// Writes glb_bytes into `file` (its errors naming the path); the caller commits it with its
// other outputs. `aspect_ratio` is the camera's width over height.
void write_glb(OutputFile& file, const ExportedMesh& mesh, const std::optional<Camera>& camera,
               double aspect_ratio);

}  // namespace radiosity
