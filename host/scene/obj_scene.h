// An OBJ file and its material libraries made into a Scene: materials resolved with defaults,
// faces cleaned into planar convex polygons.
#pragma once

#include <vector>

#include "scene/input_warnings.h"
#include "scene/mtl_reader.h"
#include "scene/obj_reader.h"
#include "scene/scene.h"

namespace radiosity {

// The grey that faces without a (known) material get.
constexpr double kDefaultReflectance = 0.5;
// A material without Kd: the MTL format names no default; 0.8 is the grey that Blender and
// most exporters write for a new material.
constexpr double kMtlDefaultDiffuse = 0.8;

// Throws InputError at file:line when no face is left (none written, or all of zero area) or
// two libraries define one name; counts in `warnings` every default taken.
Scene scene_of_obj(const ObjFile& obj, const std::vector<MtlFile>& libraries,
                   InputWarnings& warnings);

}  // namespace radiosity
