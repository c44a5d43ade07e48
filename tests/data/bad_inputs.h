// Bad scene inputs, one per class of error, shared by the loader tests and the command-line tests.
#pragma once

#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace radiosity {
namespace test_data {

// One bad scene: the files to write (the first is the scene to load) and what the error must say.
struct BadInput {
  std::string name;                                        // letters and digits: a test name
  std::vector<std::pair<std::string, std::string>> files;  // file name -> contents
  std::string error_file;                                  // the file the message must name ...
  int error_line;                                          // ... at this line (0: no line)
  std::string word;  // a word of the message saying what is wrong (lowercase)
};

// GoogleTest prints a case by its name.
inline void PrintTo(const BadInput& input, std::ostream* out) { *out << input.name; }

// A material library every OBJ below names: a reflector and an emitter.
inline const std::string kGoodMtl =
    "newmtl white\n"
    "Kd 0.5 0.5 0.5\n"
    "newmtl light\n"
    "Kd 0 0 0\n"
    "Ke 1 1 1\n";

// Lines 1-5: the library and a unit square's four vertices.
inline const std::string kObjHead =
    "mtllib good.mtl\n"
    "v 0 0 0\n"
    "v 1 0 0\n"
    "v 1 1 0\n"
    "v 0 1 0\n";

// An OBJ using good.mtl whose faces come after kObjHead (so `body` starts at line 6).
inline BadInput bad_obj(std::string name, const std::string& body, int line, std::string word) {
  return {std::move(name),
          {{"bad.obj", kObjHead + body}, {"good.mtl", kGoodMtl}},
          "bad.obj",
          line,
          std::move(word)};
}

// An OBJ whose only face lies on vertices `vertices` (lines 2 on), then `usemtl white` and `face`.
inline BadInput bad_face(std::string name, const std::string& vertices, const std::string& face,
                         int line, std::string word) {
  return {std::move(name),
          {{"bad.obj", "mtllib good.mtl\n" + vertices + "usemtl white\n" + face + "\n"},
           {"good.mtl", kGoodMtl}},
          "bad.obj",
          line,
          std::move(word)};
}

// A single-triangle OBJ over `mtl`; material errors name bad.mtl at `line`.
inline BadInput bad_mtl(std::string name, const std::string& mtl, int line, std::string word) {
  return {std::move(name),
          {{"bad.obj", "mtllib bad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n"},
           {"bad.mtl", mtl}},
          "bad.mtl",
          line,
          std::move(word)};
}

// A JSON scene around a good OBJ (tri.obj); `json` is the whole JSON file.
inline BadInput bad_json(std::string name, const std::string& json, int line, std::string word) {
  return {std::move(name),
          {{"bad.json", json},
           {"tri.obj", "mtllib good.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl light\nf 1 2 3\n"},
           {"good.mtl", kGoodMtl}},
          "bad.json",
          line,
          std::move(word)};
}

inline std::vector<BadInput> bad_inputs() {
  const std::string triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  return {
      // Files and formats.
      {"UnknownExtension", {{"scene.ply", "ply\n"}}, "scene.ply", 0, "format"},
      {"MissingMtl",
       {{"bad.obj", "mtllib missing.mtl\n" + triangle + "usemtl white\nf 1 2 3\n"}},
       "bad.obj",
       1,
       "missing.mtl"},
      {"NoFaces", {{"bad.obj", kObjHead}, {"good.mtl", kGoodMtl}}, "bad.obj", 0, "no faces"},
      // Materials of faces.
      bad_obj("UnknownMaterial", "usemtl blue\nf 1 2 3\n", 7, "unknown material"),
      bad_obj("FaceWithoutMaterial", "f 1 2 3\n", 6, "usemtl"),
      // Face records.
      bad_obj("VertexIndexTooLarge", "usemtl white\nf 1 2 5\n", 7, "vertex '5'"),
      bad_obj("NegativeIndexTooLarge", "usemtl white\nf -1 -2 -5\n", 7, "vertex '-5'"),
      bad_obj("VertexIndexZero", "usemtl white\nf 0 1 2\n", 7, "vertex '0'"),
      bad_obj("FaceWithTwoVertices", "usemtl white\nf 1 2\n", 7, "2 vertices"),
      // Vertex coordinates.
      bad_face("NanCoordinate", "v 0 0 0\nv 1 nan 0\nv 0 1 0\n", "f 1 2 3", 3, "finite"),
      bad_face("InfCoordinate", "v 0 0 0\nv 1 0 0\nv 0 inf 0\n", "f 1 2 3", 4, "finite"),
      bad_face("GarbageCoordinate", "v 0 0 0\nv 1 0 0\nv 0 1 x7\n", "f 1 2 3", 4, "finite"),
      // Geometry of faces.
      bad_face("CollinearFace", "v 0 0 0\nv 1 0 0\nv 2 0 0\n", "f 1 2 3", 6, "degenerate"),
      bad_face("RepeatedVertex", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", "f 1 2 2 3", 6, "degenerate"),
      bad_face("NonPlanarQuad", "v 0 0 0\nv 1 0 0\nv 1 1 0.1\nv 0 1 0\n", "f 1 2 3 4", 7,
               "non-planar"),
      bad_face("NonConvexQuad", "v 0 0 0\nv 2 0 0\nv 0.5 0.5 0\nv 0 2 0\n", "f 1 2 3 4", 7,
               "non-convex"),
      // Materials: a value out of range points at its material's newmtl, bad syntax at its line.
      bad_mtl("NanReflectance", "newmtl a\nKd 0.5 nan 0.5\nKe 1 1 1\n", 2, "finite"),
      bad_mtl("ReflectanceAboveOne", "newmtl a\nKd 1.5 0.5 0.5\nKe 1 1 1\n", 2, "reflectance"),
      bad_mtl("NegativeReflectance", "newmtl a\nKd 0.5 -0.1 0.5\nKe 1 1 1\n", 2, "reflectance"),
      bad_mtl("NegativeEmission", "newmtl a\nKd 0.5 0.5 0.5\nKe 1 -1 1\n", 3, "negative"),
      bad_mtl("ReflectanceOfOneNumber", "newmtl a\nKd 0.5\nKe 1 1 1\n", 2, "3 numbers"),
      bad_mtl("DuplicateMaterial", "newmtl a\nKd 0.5 0.5 0.5\nKe 1 1 1\nnewmtl a\nKd 0 0 0\n", 4,
              "twice"),
      // JSON scene files.
      bad_json("JsonSyntaxError", "{\n  \"geometry\": \"tri.obj\",\n  \"camera\": {,}\n}\n", 3,
               "json"),
      bad_json("JsonWithoutGeometry", "{\n  \"image\": {\"width\": 64}\n}\n", 0, "geometry"),
      bad_json("JsonGeometryNotObj", "{\n  \"geometry\": \"tri.ply\"\n}\n", 2, ".obj"),
      bad_json("JsonUnknownKey", "{\n  \"geometry\": \"tri.obj\",\n  \"lights\": []\n}\n", 3,
               "lights"),
      bad_json("JsonEyeOfTwoNumbers",
               "{\n  \"geometry\": \"tri.obj\",\n  \"camera\": {\n"
               "    \"eye\": [1, 2],\n    \"target\": [0, 0, 0]}\n}\n",
               4, "three numbers"),
      bad_json("JsonFovOutOfRange",
               "{\n  \"geometry\": \"tri.obj\",\n  \"camera\": {\"eye\": [0, 0, 5], "
               "\"target\": [0, 0, 0],\n    \"fov_deg\": 200}\n}\n",
               4, "fov_deg"),
      bad_json("JsonTargetEqualsEye",
               "{\n  \"geometry\": \"tri.obj\",\n  \"camera\": {\"eye\": [0, 0, 5],\n"
               "    \"target\": [0, 0, 5]}\n}\n",
               4, "target"),
      bad_json("JsonUpParallelToView",
               "{\n  \"geometry\": \"tri.obj\",\n  \"camera\": {\"eye\": [0, 0, 5], "
               "\"target\": [0, 0, 0],\n    \"up\": [0, 0, -2]}\n}\n",
               4, "parallel"),
      bad_json("JsonImageWidthZero",
               "{\n  \"geometry\": \"tri.obj\",\n  \"image\": {\n    \"width\": 0}\n}\n", 4,
               "width"),
      bad_json("JsonImageWidthHuge",
               "{\n  \"geometry\": \"tri.obj\",\n  \"image\": {\n    \"width\": 1000000}\n}\n", 4,
               "width"),
      bad_json("JsonUnknownSolverKey",
               "{\n  \"geometry\": \"tri.obj\",\n  \"solver\": {\n    \"method\": \"jacobi\",\n"
               "    \"speed\": 3}\n}\n",
               5, "speed"),
  };
}

}  // namespace test_data
}  // namespace radiosity
