// PLY export (binary little-endian): vertex positions and 8-bit sRGB colours, triangles; what
// MeshLab and Blender load.
#pragma once

#include "output/exported_mesh.h"
#include "output/output_file.h"

namespace radiosity {

// Writes into `file`; the caller commits it with its other outputs.
void write_ply(OutputFile& file, const ExportedMesh& mesh);

}  // namespace radiosity
