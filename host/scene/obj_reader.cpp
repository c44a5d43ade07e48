// Reading OBJ text into its records: vertices, faces with checked indices, material names and
// libraries, each face with the line it was written on.
#include "scene/obj_reader.h"

#include <charconv>
#include <cmath>
#include <map>
#include <set>

#include "scene/record_parser.h"
#include "scene/text_records.h"
#include "util/input_error.h"

namespace radiosity {

namespace {

// Coordinates beyond this would overflow the squares and products of areas and form factors.
constexpr double kMaxCoordinate = 1e15;
const glm::dvec3 kNoColour(-1.0);

// Records that mean nothing to radiosity (groups, smoothing, free-form geometry, display
// attributes): read past without a word.
const std::set<std::string_view> kIgnoredRecords = {
    "vp",    "o",        "g",        "s",          "mg",        "usemap", "maplib", "lod",
    "bevel", "c_interp", "d_interp", "shadow_obj", "trace_obj", "cstype", "deg",    "bmat",
    "step",  "curv",     "curv2",    "surf",       "parm",      "trim",   "hole",   "scrv",
    "sp",    "end",      "con",      "ctech",      "stech",     "call",   "csh"};

const WarningKind kUnknownRecord = {"unknown record", "a record of an unknown kind",
                                    "record of an unknown kind ignored",
                                    "records of unknown kinds ignored"};

class ObjParser : public RecordParser<ObjFile> {
 public:
  using RecordParser::RecordParser;

  void record(int line, const std::vector<std::string_view>& words) {
    line_ = line;
    const std::string_view keyword = words[0];
    if (keyword == "v") {
      vertex(words);
    } else if (keyword == "f" || keyword == "fo") {
      face(words);
    } else if (keyword == "vt") {
      ++texture_coordinates_;
    } else if (keyword == "vn") {
      ++normals_;
    } else if (keyword == "usemtl") {
      use_material(joined(words, 1));
    } else if (keyword == "mtllib") {
      file_.libraries.push_back({line, {words.begin() + 1, words.end()}});
    } else if (keyword == "p") {
      ++file_.points;
    } else if (keyword == "l") {
      ++file_.lines;
    } else if (!kIgnoredRecords.count(keyword)) {
      warnings_.add(kUnknownRecord, where());
    }
  }

 private:
  // "v x y z", "v x y z w" (w, the weight of rational curves, means nothing here) or
  // "v x y z r g b" (a vertex colour).
  void vertex(const std::vector<std::string_view>& words) {
    const size_t count = words.size() - 1;
    if (count != 3 && count != 4 && count != 6) {
      throw InputError(where(),
                       "vertex needs 3 numbers (x y z), 4 (x y z w) or 6 (x y z r g b), "
                       "found " +
                           std::to_string(count));
    }
    glm::dvec3 position;
    for (int c = 0; c < 3; ++c) {
      position[c] = number(words[1 + c], "vertex");
      if (std::abs(position[c]) > kMaxCoordinate) {
        throw InputError(where(), "vertex coordinate '" + std::string(words[1 + c]) +
                                      "' is beyond +-1e15, where areas would overflow");
      }
    }
    file_.vertices.push_back(position);
    if (count != 6) {
      if (!file_.colours.empty()) file_.colours.push_back(kNoColour);
      return;
    }
    glm::dvec3 colour(0.0);
    for (int c = 0; c < 3; ++c) {
      colour[c] = number(words[4 + c], "vertex colour");
      if (colour[c] < 0.0 || colour[c] > 1.0) {
        throw InputError(where(), "vertex colour '" + std::string(words[4 + c]) +
                                      "' is not a reflectance: each channel must lie in [0, 1]");
      }
    }
    file_.colours.resize(file_.vertices.size() - 1, kNoColour);
    file_.colours.push_back(colour);
  }

  // The 0-based index a 1-based (or negative, counted back from the last) index refers to,
  // among `count` items so far.
  long long resolved(std::string_view text, long long count, const char* what) {
    long long index = 0;
    const char* first = text.data();
    const char* last = first + text.size();
    if (first != last && *first == '+') ++first;
    const auto [end, error] = std::from_chars(first, last, index);
    if (error != std::errc() || end != last || index == 0 || (index > 0 && index > count) ||
        (index < 0 && -index > count)) {
      throw InputError(where(), std::string("face refers to ") + what + " '" + std::string(text) +
                                    "', but " + std::to_string(count) + " " + what +
                                    (count == 1 ? " precedes it" : "s precede it"));
    }
    return index > 0 ? index - 1 : count + index;
  }

  // "f v", "f v/vt", "f v/vt/vn" or "f v//vn" for each corner.
  void face(const std::vector<std::string_view>& words) {
    const size_t corners = words.size() - 1;
    if (corners < 3) {
      throw InputError(
          where(), "face has " + std::to_string(corners) + " vertices; a polygon needs at least 3");
    }
    if (corners > kMaxFaceCorners) {
      throw InputError(where(), "face has " + std::to_string(corners) + " vertices, more than " +
                                    std::to_string(kMaxFaceCorners) + "; split it");
    }
    ObjFace face;
    face.line = line_;
    face.material = material_;
    face.first_corner = file_.corners.size();
    face.corner_count = static_cast<int>(corners);
    const auto vertices = static_cast<long long>(file_.vertices.size());
    for (size_t k = 1; k < words.size(); ++k) {
      const std::string_view corner = words[k];
      const size_t slash = corner.find('/');
      file_.corners.push_back(
          static_cast<int>(resolved(corner.substr(0, slash), vertices, "vertex")));
      if (slash == std::string_view::npos) continue;
      const std::string_view rest = corner.substr(slash + 1);
      const size_t second = rest.find('/');
      const std::string_view texture = rest.substr(0, second);
      if (!texture.empty()) resolved(texture, texture_coordinates_, "texture coordinate");
      if (second == std::string_view::npos) continue;
      resolved(rest.substr(second + 1), normals_, "normal");
    }
    file_.faces.push_back(std::move(face));
  }

  void use_material(const std::string& name) {
    const auto [slot, added] = material_slot_.emplace(name, file_.material_names.size());
    if (added) file_.material_names.push_back(name);
    material_ = static_cast<int>(slot->second);
  }

  long long texture_coordinates_ = 0;
  long long normals_ = 0;
  int material_ = -1;
  std::map<std::string, size_t> material_slot_;
};

}  // namespace

ObjFile read_obj(const std::string& path, const std::string& text, InputWarnings& warnings) {
  return parse_records(ObjParser(path, warnings), text);
}

}  // namespace radiosity
