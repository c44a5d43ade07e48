// Scene inputs the loader forgives with a default and one warning line, and --strict refuses.
#pragma once

#include <string>
#include <vector>

#include "bad_inputs.h"

namespace radiosity {
namespace test_data {

// A forgiven input as a BadInput: the warning (and under --strict the error) names error_file
// at error_line and says `word`.
inline std::vector<BadInput> forgiven_inputs() {
  const std::string triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  return {
      lone_obj("MissingMtl", "mtllib missing.mtl\n" + triangle + "usemtl white\nf 1 2 3\n", 1,
               "missing.mtl"),
      bad_obj("UnknownMaterial", "usemtl blue\nf 1 2 3\n", 7, "unknown material 'blue'"),
      bad_obj("FaceWithoutMaterial", "f 1 2 3\n", 6, "without a material"),
      bad_obj("UnknownRecord", "frobnicate 1 2\nusemtl white\nf 1 2 3\n", 6, "unknown kind"),
      bad_obj("SignBeforeExponent", "v 0.5 1+e0 0\nusemtl white\nf 1 2 5\n", 6, "3.1e+2"),
      lone_obj("VertexColours", "v 0 0 0 1 0 0\nv 1 0 0 1 0 0\nv 0 1 0 0 1 0\nf 1 2 3\n", 4,
               "vertex colours"),
      bad_face("ZeroAreaFace", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\n", "f 1 2 3\nf 1 2 4", 7,
               "zero-area face dropped"),
      bad_face("RepeatedCorner", triangle, "f 1 2 2 3", 6, "repeated corners merged"),
      bad_face("NonPlanarQuad", "v 0 0 0\nv 1 0 0\nv 1 1 0.1\nv 0 1 0\n", "f 1 2 3 4", 7,
               "split into triangles"),
      bad_face("ConcaveQuad", "v 0 0 0\nv 2 0 0\nv 0.5 0.5 0\nv 0 2 0\n", "f 1 2 3 4", 7,
               "split into triangles"),
      bad_mtl("MaterialWithoutKd", "newmtl a\nKe 1 1 1\n", 1, "without kd"),
      bad_mtl("MaterialWithoutName", "newmtl\nKd 0.5 0.5 0.5\nKe 1 1 1\nnewmtl a\nKe 1 1 1\n", 1,
              "without a name"),
      bad_kd("SpectralKd", "spectral paint.rfl", "spectral"),
      bad_mtl("MapWithoutFile", "newmtl a\nKd 1 1 1\nKe 1 1 1\nmap_Kd -clamp on\n", 4,
              "without a file name"),
      bad_mtl("MissingTexture", "newmtl a\nKd 1 1 1\nKe 1 1 1\nmap_Kd -s 2 2 absent.png\n", 4,
              "absent.png"),
  };
}

}  // namespace test_data
}  // namespace radiosity
