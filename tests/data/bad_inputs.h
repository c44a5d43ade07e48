// Bad scene inputs, one per class of error, shared by the loader tests and the command-line tests.
#pragma once

#include <ostream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace radiosity {
namespace test_data {

using namespace std::string_literals;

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

// bad.obj with the text `obj` and no other file: errors name bad.obj at `line`.
inline BadInput lone_obj(std::string name, std::string obj, int line, std::string word) {
  return {std::move(name), {{"bad.obj", std::move(obj)}}, "bad.obj", line, std::move(word)};
}

// bad.obj with the text `obj`, over good.mtl: errors name bad.obj at `line`.
inline BadInput bad_obj_text(std::string name, std::string obj, int line, std::string word) {
  BadInput input = lone_obj(std::move(name), std::move(obj), line, std::move(word));
  input.files.emplace_back("good.mtl", kGoodMtl);
  return input;
}

// An OBJ using good.mtl whose faces come after kObjHead (so `body` starts at line 6).
inline BadInput bad_obj(std::string name, const std::string& body, int line, std::string word) {
  return bad_obj_text(std::move(name), kObjHead + body, line, std::move(word));
}

// An OBJ whose only face lies on vertices `vertices` (lines 2 on), then `usemtl white` and `face`.
inline BadInput bad_face(std::string name, const std::string& vertices, const std::string& face,
                         int line, std::string word) {
  return bad_obj_text(std::move(name),
                      "mtllib good.mtl\n" + vertices + "usemtl white\n" + face + "\n", line,
                      std::move(word));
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

// bad_mtl of the emitter "a" whose Kd line (line 2) is `Kd kd`: errors name that line.
inline BadInput bad_kd(std::string name, const std::string& kd, std::string word) {
  return bad_mtl(std::move(name), "newmtl a\nKd " + kd + "\nKe 1 1 1\n", 2, std::move(word));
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
      bad_obj("NoFaces", "", 0, "no faces"),
      // Face records.
      bad_obj("VertexIndexTooLarge", "usemtl white\nf 1 2 5\n", 7, "vertex '5'"),
      bad_obj("NegativeIndexTooLarge", "usemtl white\nf -1 -2 -5\n", 7, "vertex '-5'"),
      bad_obj("VertexIndexZero", "usemtl white\nf 0 1 2\n", 7, "vertex '0'"),
      bad_obj("FaceWithTwoVertices", "usemtl white\nf 1 2\n", 7, "2 vertices"),
      // Vertex coordinates.
      bad_face("NanCoordinate", "v 0 0 0\nv 1 nan 0\nv 0 1 0\n", "f 1 2 3", 3, "finite"),
      bad_face("InfCoordinate", "v 0 0 0\nv 1 0 0\nv 0 inf 0\n", "f 1 2 3", 4, "finite"),
      bad_face("GarbageCoordinate", "v 0 0 0\nv 1 0 0\nv 0 1 x7\n", "f 1 2 3", 4, "finite"),
      bad_face("CoordinateBeyondDouble", "v 0 0 0\nv 1e309 0 0\nv 0 1 0\n", "f 1 2 3", 3,
               "'1e309' is not a finite number"),
      bad_face("CoordinateTooLarge", "v 0 0 0\nv 1e300 0 0\nv 0 1 0\n", "f 1 2 3", 3, "beyond"),
      bad_face("VertexColourAboveOne", "v 0 0 0 1 1 1\nv 1 0 0 1 2 1\nv 0 1 0 1 1 1\n", "f 1 2 3",
               3, "reflectance"),
      bad_face("VertexOfFiveNumbers", "v 0 0 0\nv 1 0 0 1 1\nv 0 1 0\n", "f 1 2 3", 3, "found 5"),
      // The text itself.
      bad_obj("NulByte", "usemtl white\nf 1 2 3\n# \0\n"s, 8, "not a text file"),
      lone_obj("OddUtf16",
               "\xFF\xFE"
               "v\0 \0"
               "0"s,
               0, "utf-16"),
      // Files where a line ends that another reader would not end (or the reverse): each of
      // them made an earlier loader see one vertex more than its face records.
      bad_obj("LinesEndingInCarriageReturn", "usemtl white\rf 1 2 5\r", 7, "vertex '5'"),
      bad_obj("FormFeedIsNoLineEnd", "v 2 0 0\fv 3 0 0\nusemtl white\nf 1 2 6\n", 6, "found 7"),
      bad_obj("VerticalTabIsNoLineEnd", "v 2 0 0\vf 1 2 3\n", 6, "found 7"),
      bad_obj("HashEndsTheRecord", "v 2 0 0 # v 3 0 0\nusemtl white\nf 1 2 7\n", 8, "vertex '7'"),
      bad_obj("TextureIndexOutOfRange", "vt 0 0\nusemtl white\nf 1/1 2/2 3/1\n", 8,
              "texture coordinate '2'"),
      bad_obj("NormalIndexOutOfRange", "vn 0 0 1\nusemtl white\nf 1//1 2//1 3//-2\n", 8,
              "normal '-2'"),
      bad_obj(
          "FaceOfTooManyCorners",
          "usemtl white\nf" +
              [] {
                std::string corners;
                for (int k = 0; k < 10001; ++k) corners += " " + std::to_string(1 + k % 4);
                return corners;
              }() +
              "\n",
          7, "more than 10000"),
      bad_obj("FaceOfZeroAreaOnly", "usemtl white\nf 1 2 2\n", 0, "no face has an area"),
      // Materials: each error points at the record at fault.
      bad_kd("NanReflectance", "0.5 nan 0.5", "finite"),
      bad_kd("ReflectanceAboveOne", "1.5 0.5 0.5", "reflectance"),
      bad_kd("NegativeReflectance", "0.5 -0.1 0.5", "reflectance"),
      bad_mtl("NegativeEmission", "newmtl a\nKd 0.5 0.5 0.5\nKe 1 -1 1\n", 3, "negative"),
      bad_kd("ReflectanceOfTwoNumbers", "0.5 0.5", "1 or 3 numbers"),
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
      bad_json("JsonNumberBeyondDouble",
               "{\n  \"geometry\": \"tri.obj\",\n  \"camera\": {\"eye\": [0, 0, 5], "
               "\"target\": [0, 0, 0],\n    \"fov_deg\": 1e309}\n}\n",
               4, "too large"),
      bad_json("JsonNestedDeep",
               "{\n  \"geometry\": \"tri.obj\",\n  \"image\": " + std::string(100000, '[') +
                   std::string(100000, ']') + "\n}\n",
               3, "nested"),
      bad_json("JsonGeometryMissing", "{\n  \"geometry\": [\"tri.obj\",\n    \"absent.obj\"]\n}\n",
               2, "absent.obj"),
      bad_json("JsonGeometryListOfNumber", "{\n  \"geometry\": [\"tri.obj\", 3]\n}\n", 2, ".obj"),
      bad_json("JsonOverrideOfUnknownMaterial",
               "{\n  \"geometry\": \"tri.obj\",\n  \"materials\": {\n"
               "    \"blue\": {\"Kd\": [0, 0, 1]}}\n}\n",
               4, "no obj file's material"),
      bad_json("JsonOverrideKdAboveOne",
               "{\n  \"geometry\": \"tri.obj\",\n  \"materials\": {\n"
               "    \"white\": {\"Kd\": [2, 0, 1]}}\n}\n",
               4, "reflectance"),
      bad_json("JsonOverrideNegativeKe",
               "{\n  \"geometry\": \"tri.obj\",\n  \"materials\": {\n"
               "    \"light\": {\"Ke\": [1, -1, 1]}}\n}\n",
               4, "negative"),
      bad_json("JsonStrictNotBoolean", "{\n  \"geometry\": \"tri.obj\",\n  \"strict\": 1\n}\n", 3,
               "true or false"),
  };
}

// Scenes whose "solver" settings the command line refuses (app/settings_table.h): the loader
// hands the object on unread.
inline std::vector<BadInput> bad_settings() {
  return {
      bad_json("JsonUnknownSolverKey",
               "{\n  \"geometry\": \"tri.obj\",\n  \"solver\": {\n    \"method\": \"jacobi\",\n"
               "    \"speed\": 3}\n}\n",
               5, "speed"),
      bad_json("JsonSolverEpsNegative",
               "{\n  \"geometry\": \"tri.obj\",\n  \"solver\": {\n    \"eps\": -1}\n}\n", 4,
               "positive"),
      bad_json("JsonSolverMethodUnknown",
               "{\n  \"geometry\": \"tri.obj\",\n  \"solver\": {\n    \"method\": \"fast\"}\n}\n",
               4, "unknown method"),
  };
}

}  // namespace test_data
}  // namespace radiosity
