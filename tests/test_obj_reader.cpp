// Tests of the OBJ/MTL reader and the scene loader around it: the one tokenizer, the one number
// rule, forgiven faults with their warnings and --strict, special files, encodings, textures,
// JSON scenes of several OBJ files with material overrides, scenes that cannot be lit.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "data/bad_inputs.h"
#include "data/forgiven_inputs.h"
#include "geometry/polygon_geometry.h"
#include "scene/ear_clipping.h"
#include "scene/face_cleanup.h"
#include "scene/scene_file.h"
#include "scene/text_file.h"
#include "scene/text_number.h"
#include "scene/text_records.h"
#include "scratch_directory.h"
#include "util/input_error.h"

#if RADIOSITY_HAVE_IMAGES
#include <OpenImageIO/imageio.h>
#endif

namespace radiosity {
namespace {

namespace fs = std::filesystem;
using test_data::BadInput;

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// `text` starts at "where: " and says `word` (case aside).
::testing::AssertionResult names(const std::string& text, const std::string& where,
                                 const std::string& word) {
  if (text.rfind(where + ": ", 0) != 0) {
    return ::testing::AssertionFailure() << "'" << text << "' does not start at '" << where << "'";
  }
  if (lowercase(text).find(lowercase(word)) == std::string::npos) {
    return ::testing::AssertionFailure() << "'" << text << "' does not say '" << word << "'";
  }
  return ::testing::AssertionSuccess();
}

std::string where_of(const fs::path& file, int line) {
  return file.string() + (line > 0 ? ":" + std::to_string(line) : "");
}

double total_area(const Scene& scene) {
  double area = 0.0;
  for (const Polygon& p : scene.polygons) area += polygon_area(p.vertices);
  return area;
}

// A fresh folder for the files of one test, removed afterwards.
template <typename TestBase>
class ScratchTest : public ScratchDirectoryTest<TestBase> {
 protected:
  // The message of the InputError that loading `path` throws ("" and a failure if none).
  std::string load_error(const fs::path& path, LoadOptions options = {}) {
    try {
      load_scene(path.string(), options);
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << path << " loaded without an error";
    return "";
  }
};

using ObjReader = ScratchTest<::testing::Test>;
using ForgivenInput = ScratchTest<::testing::TestWithParam<BadInput>>;

// --- The tokenizer ---------------------------------------------------------------------------

std::vector<std::pair<int, std::string>> records_of(const std::string& text) {
  std::vector<std::pair<int, std::string>> records;
  for_each_record(text, [&](int line, const std::vector<std::string_view>& words) {
    records.emplace_back(line, joined(words, 0));
  });
  return records;
}

TEST(TextRecords, EveryLineEndCountsOneLine) {
  using Records = std::vector<std::pair<int, std::string>>;
  EXPECT_EQ(records_of("a 1\nb 2\r\nc 3\rd 4"),
            (Records{{1, "a 1"}, {2, "b 2"}, {3, "c 3"}, {4, "d 4"}}));
  EXPECT_EQ(records_of("\r\n\r\n\n\rx\r"), (Records{{5, "x"}}));
}

TEST(TextRecords, BlanksSplitWordsButEndNoLine) {
  using Records = std::vector<std::pair<int, std::string>>;
  EXPECT_EQ(records_of("v\t1\f2\v3  \n"), (Records{{1, "v 1 2 3"}}));
}

TEST(TextRecords, CommentsEndTheRecordAnywhere) {
  using Records = std::vector<std::pair<int, std::string>>;
  EXPECT_EQ(records_of("# all\nv 1 # 2\n   # x\nf 1#2\n"), (Records{{2, "v 1"}, {4, "f 1"}}));
}

TEST(TextRecords, BackslashContinuesTheRecord) {
  using Records = std::vector<std::pair<int, std::string>>;
  EXPECT_EQ(records_of("f 1 2 \\\n 3 4\\\r\n5\nv 0\n"), (Records{{1, "f 1 2 3 4 5"}, {4, "v 0"}}));
  // Not inside a comment.
  EXPECT_EQ(records_of("f 1 # \\\nv 0\n"), (Records{{1, "f 1"}, {2, "v 0"}}));
}

// --- The number rule -------------------------------------------------------------------------

TEST(TextNumber, DecimalNotation) {
  const std::vector<std::pair<std::string, double>> good = {
      {"0", 0.0},      {"-1", -1.0},   {"+2.", 2.0},    {".5", 0.5},    {"-.25", -0.25},
      {"1e2", 100.0},  {"2.e1", 20.0}, {"1E+2", 100.0}, {"1e-2", 0.01}, {"1e10", 1e10},
      {"1e-400", 0.0}, {"0.1", 0.1},   {"007", 7.0}};
  for (const auto& [word, value] : good) {
    const ParsedNumber n = parse_number(word);
    EXPECT_EQ(n.status, ParsedNumber::Status::ok) << word;
    EXPECT_EQ(n.value, value) << word;
  }
}

TEST(TextNumber, SignBeforeExponentReadAsMeant) {
  for (const auto& [word, value] :
       std::vector<std::pair<std::string, double>>{{"3.1+e2", 310.0}, {"-3.1-e2", -0.031}}) {
    const ParsedNumber n = parse_number(word);
    EXPECT_EQ(n.status, ParsedNumber::Status::sign_before_exponent) << word;
    EXPECT_DOUBLE_EQ(n.value, value) << word;
  }
}

TEST(TextNumber, NotNumbers) {
  for (const char* word : {"",       "+",   "-",    ".",        "e5",   "1e",    "1e+", "nan",
                           "NaN",    "inf", "-inf", "infinity", "0x10", "1.2.3", "1,5", "1e309",
                           "-1e400", "1 ",  "x7",   "1e2e3",    "1+e",  "--1",   "1/2"}) {
    EXPECT_EQ(parse_number(word).status, ParsedNumber::Status::not_a_number) << word;
  }
}

// --- Faces: ear clipping and cleanup ---------------------------------------------------------

TEST(EarClipping, LShapeKeepsItsArea) {
  const std::vector<glm::dvec3> l_shape = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0},
                                           {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  const auto triangles = ear_clipped(l_shape);
  EXPECT_EQ(triangles.size(), 4u);
  double area = 0.0;
  for (const auto& [a, b, c] : triangles) {
    const std::vector<glm::dvec3> t = {l_shape[a], l_shape[b], l_shape[c]};
    EXPECT_GT(polygon_normal(t).z, 0.0) << "a triangle turned over";
    area += polygon_area(t);
  }
  EXPECT_NEAR(area, 3.0, 1e-12);
}

TEST(EarClipping, KeyholeKeepsTheHole) {
  // A 4 x 4 square with a 2 x 2 hole, joined by a doubled edge from (0,0) to (1,1).
  const std::vector<glm::dvec3> keyhole = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}, {0, 0, 0},
                                           {1, 1, 0}, {1, 3, 0}, {3, 3, 0}, {3, 1, 0}, {1, 1, 0}};
  double area = 0.0;
  for (const auto& [a, b, c] : ear_clipped(keyhole)) {
    area += polygon_area({keyhole[a], keyhole[b], keyhole[c]});
  }
  EXPECT_NEAR(area, 12.0, 1e-12);
}

TEST(FaceCleanup, ConvexPlanarFaceStaysWhole) {
  const CleanedFace face = cleaned_face({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}});
  ASSERT_EQ(face.polygons.size(), 1u);
  EXPECT_EQ(face.polygons[0].size(), 4u);
  EXPECT_FALSE(face.triangulated);
  EXPECT_FALSE(face.merged_corners);
}

TEST(FaceCleanup, CollinearAndCoincidentFacesHaveNoArea) {
  EXPECT_TRUE(cleaned_face({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}).polygons.empty());
  EXPECT_TRUE(cleaned_face({{1, 1, 1}, {1, 1, 1}, {1, 1, 1}}).polygons.empty());
  const CleanedFace repeated = cleaned_face({{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 0, 0}});
  EXPECT_TRUE(repeated.polygons.empty());
  EXPECT_TRUE(repeated.merged_corners);
}

TEST(FaceCleanup, NonPlanarQuadBecomesTwoTriangles) {
  const CleanedFace face = cleaned_face({{0, 0, 0}, {1, 0, 0}, {1, 1, 0.5}, {0, 1, 0}});
  EXPECT_TRUE(face.triangulated);
  EXPECT_EQ(face.polygons.size(), 2u);
}

// --- Forgiven faults: one warning each, an error under --strict -----------------------------

TEST_P(ForgivenInput, WarnsOnceAndStrictRefuses) {
  const BadInput& input = GetParam();
  const fs::path scene = write_files(input.files);
  const std::string where = where_of(dir_ / input.error_file, input.error_line);
  LoadedScene loaded;
  ASSERT_NO_THROW(loaded = load_scene(scene.string()));
  EXPECT_FALSE(loaded.scene.polygons.empty());
  int matching = 0;
  for (const std::string& line : loaded.warnings) matching += names(line, where, input.word);
  EXPECT_EQ(matching, 1) << "warnings:\n"
                         << [&] {
                              std::string all;
                              for (const std::string& line : loaded.warnings) all += line + "\n";
                              return all;
                            }();
  EXPECT_TRUE(names(load_error(scene, {true}), where, input.word));
}

INSTANTIATE_TEST_SUITE_P(ObjReader, ForgivenInput,
                         ::testing::ValuesIn(test_data::forgiven_inputs()),
                         [](const auto& info) { return info.param.name; });

// Forgiven faults of one kind on several faces: a single warning line names the kind, how
// many faces and the first one's line.
struct GroupedWarning {
  const char* name;
  const char* faces;  // after kObjHead
  const char* kind;   // in that warning and in no other
  const char* line;   // the warning after the file's name
  size_t polygons;    // what the scene keeps
};

using GroupedWarnings = ScratchTest<::testing::TestWithParam<GroupedWarning>>;

TEST_P(GroupedWarnings, OneLineWithCountAndFirstLine) {
  const GroupedWarning& c = GetParam();
  write("good.mtl", test_data::kGoodMtl);
  const fs::path obj = write("faces.obj", test_data::kObjHead + c.faces);
  const LoadedScene loaded = load_scene(obj.string());
  std::vector<std::string> of_kind;
  for (const std::string& line : loaded.warnings) {
    if (line.find(c.kind) != std::string::npos) of_kind.push_back(line);
  }
  ASSERT_EQ(of_kind.size(), 1u);
  EXPECT_EQ(of_kind[0], obj.string() + c.line);
  EXPECT_EQ(loaded.scene.polygons.size(), c.polygons);
}

INSTANTIATE_TEST_SUITE_P(
    ObjReader, GroupedWarnings,
    ::testing::Values(
        GroupedWarning{"ZeroAreaFaces",
                       "usemtl white\nf 1 2 3\nf 1 1 1\nf 2 2 2\nf 3 3 3\nusemtl light\nf 1 2 4\n",
                       "zero-area", ":8: 3 zero-area faces dropped (first here)", 2},
        GroupedWarning{"UnknownMaterialsOfManyNames",
                       "usemtl red\nf 1 2 3\nusemtl blue\nf 1 3 4\nusemtl light\nf 1 2 4\n",
                       "unknown material",
                       ":7: 2 faces of unknown materials (the first: 'red') given the default grey "
                       "(rho 0.5) (first here)",
                       3}),
    [](const auto& info) { return info.param.name; });

TEST_F(ObjReader, StrictInTheJsonScene) {
  write("good.mtl", test_data::kGoodMtl);
  write("tri.obj", "mtllib good.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const fs::path json = write("scene.json", R"({"geometry": "tri.obj", "strict": true})");
  EXPECT_TRUE(names(load_error(json), (dir_ / "tri.obj:5").string(), "without a material"));
}

// --- What has no default: errors naming file and line ---------------------------------------

TEST_F(ObjReader, ConcaveFaceKeepsItsArea) {
  write("good.mtl", test_data::kGoodMtl);
  const fs::path obj = write("l.obj",
                             "mtllib good.mtl\nv 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\n"
                             "v 1 2 0\nv 0 2 0\nusemtl light\nf 1 2 3 4 5 6\n");
  const LoadedScene loaded = load_scene(obj.string());
  EXPECT_NEAR(total_area(loaded.scene), 3.0, 1e-12);
  for (const Polygon& p : loaded.scene.polygons) EXPECT_EQ(p.source_line, 9);
}

TEST_F(ObjReader, DevZeroAsMaterialLibrary) {
  const fs::path obj = write("zero.obj", "mtllib /dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_TRUE(names(load_error(obj), "/dev/zero", "device"));
}

TEST_F(ObjReader, FifoAsMaterialLibraryOrScene) {
  ASSERT_EQ(mkfifo((dir_ / "pipe.mtl").c_str(), 0600), 0);
  ASSERT_EQ(mkfifo((dir_ / "pipe.obj").c_str(), 0600), 0);
  const fs::path obj = write("fifo.obj", "mtllib pipe.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_TRUE(names(load_error(obj), (dir_ / "pipe.mtl").string(), "fifo"));
  EXPECT_TRUE(names(load_error(dir_ / "pipe.obj"), (dir_ / "pipe.obj").string(), "fifo"));
}

TEST_F(ObjReader, FilesBeyondTheirSizeLimitAreNotRead) {
  const fs::path json = write("huge.json", "");
  fs::resize_file(json, kMaxJsonBytes + 1);
  EXPECT_TRUE(names(load_error(json), json.string(), "more than the 16777216"));
  write("tri.obj", "mtllib huge.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const fs::path mtl = write("huge.mtl", "");
  fs::resize_file(mtl, kMaxMtlBytes + 1);
  EXPECT_TRUE(names(load_error(dir_ / "tri.obj"), mtl.string(), "more than the 67108864"));
}

TEST_F(ObjReader, AbsoluteMaterialLibraryAndColonInFolder) {
  fs::create_directory(dir_ / "a:b");
  write("a:b/lib.mtl", test_data::kGoodMtl);
  const fs::path relative = write("a:b/rel.obj",
                                  "mtllib lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                  "usemtl light\nf 1 2 3\n");
  const fs::path absolute = write("abs.obj", "mtllib " + (dir_ / "a:b/lib.mtl").string() +
                                                 "\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl light\n"
                                                 "f 1 2 3\n");
  for (const fs::path& obj : {relative, absolute}) {
    const LoadedScene loaded = load_scene(obj.string(), {true});
    ASSERT_EQ(loaded.scene.polygons.size(), 1u) << obj;
    EXPECT_TRUE(loaded.scene.material_of(loaded.scene.polygons[0]).emits()) << obj;
  }
}

TEST_F(ObjReader, MaterialLibraryNameWithSpaces) {
  write("my lib.mtl", test_data::kGoodMtl);
  const fs::path obj = write("spaces.obj",
                             "mtllib my lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                             "usemtl  light \nf 1 2 3\n");
  const LoadedScene loaded = load_scene(obj.string(), {true});
  EXPECT_TRUE(loaded.scene.material_of(loaded.scene.polygons[0]).emits());
}

TEST_F(ObjReader, ByteOrderMarksAndUtf16) {
  write("good.mtl", "\xEF\xBB\xBF" + test_data::kGoodMtl);
  const std::string obj =
      "mtllib good.mtl\r\nv 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nusemtl light\r\n"
      "f 1 2 3\r\n";
  std::string utf16 = "\xFE\xFF";
  for (const char c : obj) utf16 += std::string(1, '\0') + c;
  for (const fs::path& path : {write("bom.obj", "\xEF\xBB\xBF" + obj), write("wide.obj", utf16)}) {
    const LoadedScene loaded = load_scene(path.string(), {true});
    ASSERT_EQ(loaded.scene.polygons.size(), 1u) << path;
    EXPECT_EQ(loaded.scene.polygons[0].source_line, 6) << path;
  }
}

// --- Materials -------------------------------------------------------------------------------

TEST_F(ObjReader, DefaultsOfMaterials) {
  write("m.mtl", "newmtl bare\nKe 1 1 1\nnewmtl grey\nKd 0.25\n");
  const fs::path obj = write("m.obj",
                             "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl bare\n"
                             "f 1 2 3\nusemtl grey\nf 1 2 3\nusemtl nowhere\nf 1 2 3\n"
                             "usemtl\nf 1 2 3\n");
  const Scene scene = load_scene(obj.string()).scene;
  ASSERT_EQ(scene.polygons.size(), 4u);
  EXPECT_EQ(scene.material_of(scene.polygons[0]).reflectance, glm::dvec3(0.8));
  EXPECT_EQ(scene.material_of(scene.polygons[1]).reflectance, glm::dvec3(0.25));
  EXPECT_EQ(scene.material_of(scene.polygons[2]).reflectance, glm::dvec3(0.5));
  EXPECT_FALSE(scene.material_of(scene.polygons[2]).emits());
  EXPECT_EQ(scene.material_of(scene.polygons[3]).reflectance, glm::dvec3(0.5));
}

TEST_F(ObjReader, VertexColoursWhereNoMaterial) {
  const fs::path obj = write("c.obj",
                             "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\n"
                             "v 1 1 0\nf 1 2 3\nf 2 4 3\n");
  const Scene scene = load_scene(obj.string()).scene;
  ASSERT_EQ(scene.polygons.size(), 2u);
  EXPECT_EQ(scene.material_of(scene.polygons[0]).reflectance, glm::dvec3(1.0 / 3.0));
  EXPECT_EQ(scene.material_of(scene.polygons[1]).reflectance, glm::dvec3(0.5));
}

#if RADIOSITY_HAVE_IMAGES
TEST_F(ObjReader, TextureMeanIsLinear) {
  // Two sRGB pixels, white and black: their linear mean is 0.5 (the sRGB code 188 is 0.5 too).
  const std::string png = (dir_ / "tex.png").string();
  auto out = OIIO::ImageOutput::create(png);
  ASSERT_TRUE(out);
  const unsigned char pixels[] = {255, 255, 255, 0, 0, 0};
  ASSERT_TRUE(out->open(png, OIIO::ImageSpec(2, 1, 3, OIIO::TypeDesc::UINT8)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels));
  ASSERT_TRUE(out->close());
  write("t.mtl", "newmtl mapped\nKd 0.5 1 1\nmap_Kd tex.png\nnewmtl bare\nmap_Kd -o 0 0 tex.png\n");
  const fs::path obj = write("t.obj",
                             "mtllib t.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl mapped\n"
                             "f 1 2 3\nusemtl bare\nf 1 2 3\n");
  const LoadedScene loaded = load_scene(obj.string());
  const Scene& scene = loaded.scene;
  ASSERT_EQ(scene.polygons.size(), 2u);
  const glm::dvec3 mapped = scene.material_of(scene.polygons[0]).reflectance;
  EXPECT_NEAR(mapped.x, 0.25, 1e-9);
  EXPECT_NEAR(mapped.y, 0.5, 1e-9);
  EXPECT_NEAR(scene.material_of(scene.polygons[1]).reflectance.x, 0.5, 1e-9);
  EXPECT_TRUE(names(loaded.warnings.at(0), (dir_ / "t.mtl:3").string(), "2 map_kd textures"));
}
#endif

// --- JSON scenes: several OBJ files, material overrides -------------------------------------

TEST_F(ObjReader, JsonListsObjFilesAndOverridesMaterials) {
  write("room.mtl", "newmtl wall\nKd 0.7 0.7 0.7\nnewmtl floor\nKd 0.2 0.2 0.2\n");
  write("room.obj",
        "mtllib room.mtl\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nusemtl floor\n"
        "f 4 3 2 1\nusemtl wall\nf 1 2 3\n");
  write("lamp.mtl", "newmtl lamp\nKe 0 0 0\n");
  write("lamp.obj",
        "mtllib lamp.mtl\nv 0 1 0\nv 1 1 0\nv 1 1 1\nv 0 1 1\nusemtl lamp\n"
        "f 1 2 3 4\n");
  const fs::path unlit = write("unlit.json", R"({"geometry": "room.obj"})");
  const LoadedScene dark = load_scene(unlit.string());
  ASSERT_FALSE(dark.warnings.empty());
  EXPECT_TRUE(names(dark.warnings.back(), unlit.string(), "no material emits"));

  const fs::path lit = write("lit.json", R"({
  "geometry": ["room.obj", "lamp.obj"],
  "materials": {
    "lamp": {"Ke": [5, 5, 5], "Kd": [0, 0, 0]},
    "floor": {"Kd": [0.9, 0.8, 0.7]}
  }
})");
  const LoadedScene loaded = load_scene(lit.string());
  const Scene& scene = loaded.scene;
  ASSERT_EQ(scene.polygons.size(), 3u);
  EXPECT_EQ(scene.material_of(scene.polygons[0]).reflectance, glm::dvec3(0.9, 0.8, 0.7));
  EXPECT_EQ(scene.material_of(scene.polygons[1]).reflectance, glm::dvec3(0.7));
  EXPECT_EQ(scene.material_of(scene.polygons[2]).emission, glm::dvec3(5.0));
  EXPECT_TRUE(loaded.warnings.size() == 1 &&
              loaded.warnings[0].find("without Kd") != std::string::npos)
      << (loaded.warnings.empty() ? "" : loaded.warnings[0]);
}

TEST_F(ObjReader, EmittersFacingAwayFromEverything) {
  write("good.mtl", test_data::kGoodMtl);
  // The light at y = 1 faces up (counter-clockwise seen from above); the floor is below it.
  const std::string floor = "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nusemtl white\nf 4 3 2 1\n";
  const fs::path away = write("away.obj", "mtllib good.mtl\n" + floor +
                                              "v 0 1 0\nv 1 1 0\nv 1 1 1\nv 0 1 1\n"
                                              "usemtl light\nf 8 7 6 5\n");
  const LoadedScene loaded = load_scene(away.string());
  ASSERT_EQ(loaded.warnings.size(), 1u);
  EXPECT_TRUE(names(loaded.warnings[0], away.string(), "every emitter faces away"));
  const fs::path facing = write("facing.obj", "mtllib good.mtl\n" + floor +
                                                  "v 0 1 0\nv 1 1 0\nv 1 1 1\nv 0 1 1\n"
                                                  "usemtl light\nf 5 6 7 8\n");
  EXPECT_TRUE(load_scene(facing.string()).warnings.empty());
}

}  // namespace
}  // namespace radiosity
