// Reading OBJ text into its records: vertices, faces with checked indices, material names and
// libraries, each face with the line it was written on.
#pragma once

#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "scene/input_warnings.h"

namespace radiosity {

// Faces with more corners are refused: ear clipping takes time quadratic in the corners.
constexpr size_t kMaxFaceCorners = 10000;

struct ObjFace {
  int line = 0;
  int material = -1;        // index into ObjFile::material_names; -1: no usemtl before it
  size_t first_corner = 0;  // its corners are ObjFile::corners[first_corner, + corner_count)
  int corner_count = 0;
};

struct ObjLibrary {
  int line = 0;
  std::vector<std::string> words;  // the mtllib record's words: file names, or one with spaces
};

struct ObjFile {
  std::string path;
  std::vector<glm::dvec3> vertices;
  // Vertex colours ("v x y z r g b"): none while no vertex has one, then one per vertex, with
  // a negative red where that vertex has none.
  std::vector<glm::dvec3> colours;
  std::vector<ObjFace> faces;
  std::vector<int> corners;  // of every face in turn: 0-based indices into vertices, in range
  std::vector<std::string> material_names;  // names given to usemtl, in order of first use
  std::vector<ObjLibrary> libraries;
  long long points = 0;  // p records: not surfaces, ignored
  long long lines = 0;   // l records: not surfaces, ignored

  const int* corners_of(const ObjFace& face) const { return corners.data() + face.first_corner; }
};

// Parses OBJ text; throws InputError at file:line for what has no sensible reading (a number
// that is not finite, an index out of range, a face of fewer than 3 corners), and counts in
// `warnings` what is read with a default.
ObjFile read_obj(const std::string& path, const std::string& text, InputWarnings& warnings);

}  // namespace radiosity
