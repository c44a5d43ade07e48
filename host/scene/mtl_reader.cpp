// Reading MTL text: each material's Kd, Ke and map_Kd with the lines they were written on.
#include "scene/mtl_reader.h"

#include <map>
#include <set>
#include <sstream>

#include "scene/record_parser.h"
#include "scene/text_number.h"
#include "scene/text_records.h"
#include "util/input_error.h"

namespace radiosity {

namespace {

const WarningKind kUnnamedMaterial = {
    "unnamed material", "newmtl without a name",
    "material without a name kept for faces whose usemtl names none",
    "materials without a name kept for faces whose usemtl names none"};
const WarningKind kColourSpace = {"colour space", "a colour given as a spectral curve or CIE XYZ",
                                  "spectral or CIE XYZ colour ignored",
                                  "spectral or CIE XYZ colours ignored"};

const WarningKind kMapWithoutFile = {"map without file", "a map_Kd that names no file",
                                     "map_Kd without a file name ignored",
                                     "map_Kd records without a file name ignored"};

// map_Kd options, the most words that follow each and whether they are numbers (-o, -s and -t
// take one to three): the file name comes after them.
struct MapOption {
  size_t words;
  bool numbers;
};
const std::map<std::string, MapOption> kMapOptions = {
    {"-blendu", {1, false}}, {"-blendv", {1, false}},  {"-boost", {1, true}},
    {"-mm", {2, true}},      {"-o", {3, true}},        {"-s", {3, true}},
    {"-t", {3, true}},       {"-texres", {1, true}},   {"-clamp", {1, false}},
    {"-bm", {1, true}},      {"-imfchan", {1, false}}, {"-type", {1, false}},
    {"-cc", {1, false}}};

std::string format(const glm::dvec3& v) {
  std::ostringstream out;
  out << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return out.str();
}

class MtlParser : public RecordParser<MtlFile> {
 public:
  using RecordParser::RecordParser;

  void record(int line, const std::vector<std::string_view>& words) {
    line_ = line;
    const std::string keyword = lowercase(words[0]);
    if (keyword == "newmtl") {
      new_material(joined(words, 1));
    } else if (keyword == "kd" || keyword == "ke") {
      colour(keyword == "kd", words);
    } else if (keyword == "map_kd") {
      diffuse_map(current("map_Kd"), words);
    }
    // Everything else (Ka, Ks, Ns, Ni, d, Tr, illum, other maps) means nothing to a diffuse
    // radiosity solver.
  }

 private:
  static std::string lowercase(std::string_view word) {
    std::string out(word);
    for (char& c : out) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    return out;
  }

  MtlMaterial& current(const char* keyword) {
    if (file_.materials.empty())
      throw InputError(where(), std::string(keyword) + " before any newmtl");
    return file_.materials.back();
  }

  void new_material(const std::string& name) {
    if (name.empty()) warnings_.add(kUnnamedMaterial, where());
    const auto [first, added] = first_line_.emplace(name, line_);
    if (!added) {
      throw InputError(where(), "material '" + name + "' is defined twice (first at " + file_.path +
                                    ":" + std::to_string(first->second) + ")");
    }
    MtlMaterial material;
    material.name = name;
    material.line = line_;
    file_.materials.push_back(std::move(material));
  }

  // "Kd r g b" or "Kd r" (g and b equal to r, as the MTL format says).
  void colour(bool diffuse, const std::vector<std::string_view>& words) {
    const std::string keyword = diffuse ? "Kd" : "Ke";
    MtlMaterial& material = current(keyword.c_str());
    if (words.size() > 1 && (lowercase(words[1]) == "spectral" || lowercase(words[1]) == "xyz")) {
      warnings_.add(kColourSpace, where());
      return;
    }
    if (words.size() != 2 && words.size() != 4) {
      throw InputError(where(), keyword + " (r g b) needs 1 or 3 numbers, found " +
                                    std::to_string(words.size() - 1));
    }
    glm::dvec3 value(number(words[1], keyword));
    if (words.size() == 4) value = {value.x, number(words[2], keyword), number(words[3], keyword)};
    const std::string name = "material '" + material.name + "': ";
    for (int c = 0; c < 3; ++c) {
      if (diffuse && (value[c] < 0.0 || value[c] > 1.0)) {
        throw InputError(where(), name + "Kd " + format(value) +
                                      " is not a reflectance: each channel must lie in [0, 1]");
      }
      if (!diffuse && value[c] < 0.0) {
        throw InputError(
            where(), name + "Ke " + format(value) + " is negative: emitted radiosity must be >= 0");
      }
    }
    if (diffuse) {
      material.diffuse = value;
    } else {
      material.emission = value;
    }
  }

  // "map_Kd [-option value...] file name": the file name is what follows the options.
  void diffuse_map(MtlMaterial& material, const std::vector<std::string_view>& words) {
    size_t at = 1;
    while (at < words.size()) {
      const auto option = kMapOptions.find(lowercase(words[at]));
      if (option == kMapOptions.end()) break;
      ++at;
      for (size_t taken = 0; taken < option->second.words && at < words.size(); ++taken) {
        if (option->second.numbers &&
            parse_number(words[at]).status == ParsedNumber::Status::not_a_number) {
          break;
        }
        ++at;
      }
    }
    if (at >= words.size()) {
      warnings_.add(kMapWithoutFile, where());
      return;
    }
    material.diffuse_map = joined(words, at);
    material.diffuse_map_line = line_;
  }

  std::map<std::string, int> first_line_;
};

}  // namespace

MtlFile read_mtl(const std::string& path, const std::string& text, InputWarnings& warnings) {
  return parse_records(MtlParser(path, warnings), text);
}

}  // namespace radiosity
