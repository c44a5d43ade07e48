// Tests of scene loading: bad files throw InputError naming file, line and fault; good ones load.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "data/bad_inputs.h"
#include "scene/scene_file.h"
#include "scratch_directory.h"
#include "util/input_error.h"

namespace radiosity {
namespace {

namespace fs = std::filesystem;
using test_data::BadInput;

const fs::path kScenes = RADIOSITY_SCENES_DIR;

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// The InputError message of loading `path`; a test failure when it loads or throws anything else.
std::string load_error(const fs::path& path) {
  try {
    load_scene(path.string());
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << " threw a non-InputError: " << e.what();
    return "";
  }
  ADD_FAILURE() << path << " loaded without an error";
  return "";
}

// The message starts at "file:line: " (or "file: " for line 0) and names the fault.
::testing::AssertionResult names_fault(const std::string& message, const fs::path& file, int line,
                                       const std::string& word) {
  const std::string where = file.string() + (line > 0 ? ":" + std::to_string(line) : "") + ": ";
  if (message.find(where) == std::string::npos) {
    return ::testing::AssertionFailure() << "'" << message << "' does not name '" << where << "'";
  }
  if (lowercase(message).find(word) == std::string::npos) {
    return ::testing::AssertionFailure() << "'" << message << "' does not say '" << word << "'";
  }
  return ::testing::AssertionSuccess();
}

// Equal to within a few ulps.
::testing::AssertionResult near(const glm::dvec3& actual, const glm::dvec3& expected) {
  for (int c = 0; c < 3; ++c) {
    if (!(std::abs(actual[c] - expected[c]) <= 1e-14 * std::abs(expected[c]))) {
      return ::testing::AssertionFailure()
             << "(" << actual.x << ", " << actual.y << ", " << actual.z << ") is not ("
             << expected.x << ", " << expected.y << ", " << expected.z << ")";
    }
  }
  return ::testing::AssertionSuccess();
}

// `polygon` has `count` vertices, and each (vertex index, position) of `expected` is near().
::testing::AssertionResult has_vertices(
    const Polygon& polygon, size_t count,
    std::initializer_list<std::pair<size_t, glm::dvec3>> expected) {
  if (polygon.vertices.size() != count) {
    return ::testing::AssertionFailure() << polygon.vertices.size() << " vertices, not " << count;
  }
  for (const auto& [index, position] : expected) {
    const ::testing::AssertionResult vertex = near(polygon.vertices[index], position);
    if (!vertex)
      return ::testing::AssertionFailure() << "vertex " << index << ": " << vertex.message();
  }
  return ::testing::AssertionSuccess();
}

// The files of one test in a fresh directory, and what loading them says.
template <typename TestBase>
class LoaderTest : public ScratchDirectoryTest<TestBase> {
 protected:
  using ScratchDirectoryTest<TestBase>::write;

  Scene load_obj_text(const std::string& obj, const std::string& mtl) {
    write("good.mtl", mtl);
    return load_obj(write("good.obj", obj).string());
  }
};

using SceneLoading = LoaderTest<::testing::Test>;
using SceneLoadingBadInput = LoaderTest<::testing::TestWithParam<BadInput>>;

TEST_P(SceneLoadingBadInput, NamesFileLineAndFault) {
  const BadInput& input = GetParam();
  const fs::path scene = write_files(input.files);
  EXPECT_TRUE(
      names_fault(load_error(scene), dir_ / input.error_file, input.error_line, input.word));
}

INSTANTIATE_TEST_SUITE_P(SceneLoading, SceneLoadingBadInput,
                         ::testing::ValuesIn(test_data::bad_inputs()),
                         [](const auto& info) { return info.param.name; });

TEST_F(SceneLoading, MissingFile) {
  const fs::path path = dir_ / "absent.obj";
  EXPECT_TRUE(names_fault(load_error(path), path, 0, "no such file"));
}

TEST_F(SceneLoading, MissingJsonFile) {
  const fs::path path = dir_ / "absent.json";
  EXPECT_TRUE(names_fault(load_error(path), path, 0, "no such file"));
}

TEST_F(SceneLoading, UnreadableFile) {
  const fs::path path = write("locked.obj", test_data::kObjHead + "usemtl white\nf 1 2 3\n");
  write("good.mtl", test_data::kGoodMtl);
  ASSERT_EQ(chmod(path.c_str(), 0), 0);
  if (access(path.c_str(), R_OK) == 0) GTEST_SKIP() << "running as root: mode 000 is readable";
  EXPECT_TRUE(names_fault(load_error(path), path, 0, "permission denied"));
}

TEST_F(SceneLoading, DirectoryAsScene) {
  for (const char* name : {"folder.obj", "folder.json"}) {
    const fs::path path = dir_ / name;
    fs::create_directory(path);
    EXPECT_TRUE(names_fault(load_error(path), path, 0, "directory"));
  }
}

TEST_F(SceneLoading, DirectoryAsMaterialLibrary) {
  fs::create_directory(dir_ / "folder.mtl");
  const fs::path path = write("bad.obj", "mtllib folder.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_TRUE(names_fault(load_error(path), dir_ / "folder.mtl", 0, "directory"));
}

TEST_F(SceneLoading, EveryShippedSceneLoads) {
  int count = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(kScenes)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".obj" && ext != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    LoadedScene loaded;
    ASSERT_NO_THROW(loaded = load_scene(entry.path().string()));
    EXPECT_FALSE(loaded.scene.polygons.empty());
    EXPECT_FALSE(loaded.scene.materials.empty());
    EXPECT_EQ(loaded.scene.camera.has_value(), ext == ".json");
    ++count;
  }
  EXPECT_GE(count, 10);
}

TEST_F(SceneLoading, RootPolygonCounts) {
  const std::map<std::string, size_t> expected = {{"cornell-box", 16},  {"cornell-box-empty", 6},
                                                  {"thesis-box", 7},    {"furnace-cube", 6},
                                                  {"facing-plates", 2}, {"occluder", 3}};
  for (const auto& [name, polygons] : expected) {
    for (const char* ext : {".obj", ".json"}) {
      SCOPED_TRACE(name + ext);
      EXPECT_EQ(load_scene((kScenes / (name + ext)).string()).scene.polygons.size(), polygons);
    }
  }
}

TEST_F(SceneLoading, JsonCameraAndImageSize) {
  const LoadedScene loaded = load_scene((kScenes / "facing-plates.json").string());
  ASSERT_TRUE(loaded.scene.camera.has_value());
  const Camera& camera = *loaded.scene.camera;
  EXPECT_TRUE(near(camera.eye, glm::dvec3(2.2, 0.5, -2.2)));
  EXPECT_TRUE(near(camera.target, glm::dvec3(0.5, 0.5, 0.5)));
  EXPECT_TRUE(near(camera.up, glm::dvec3(0, 1, 0)));
  EXPECT_DOUBLE_EQ(camera.fov_deg, 40.0);
  EXPECT_EQ(loaded.scene.image_width, 512);
  EXPECT_EQ(loaded.scene.image_height, 384);
  EXPECT_TRUE(loaded.solver.empty());
  EXPECT_FALSE(load_scene((kScenes / "facing-plates.obj").string()).scene.camera.has_value());
}

TEST_F(SceneLoading, JsonSolverSettingsPassThrough) {
  write("good.mtl", test_data::kGoodMtl);
  write("tri.obj", "mtllib good.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl light\nf 1 2 3\n");
  const fs::path path =
      write("scene.json", R"({"geometry": "tri.obj", "solver": {"method": "progressive"}})");
  const LoadedScene loaded = load_scene(path.string());
  EXPECT_EQ(loaded.solver.value("method", ""), "progressive");
  EXPECT_FALSE(loaded.scene.camera.has_value());
}

TEST_F(SceneLoading, CornellBoxMaterialsAsInMtl) {
  const Scene scene = load_obj((kScenes / "cornell-box.obj").string());
  std::map<std::string, Material> by_name;
  for (const Material& m : scene.materials) by_name[m.name] = m;
  ASSERT_EQ(by_name.size(), 4u);
  EXPECT_TRUE(near(by_name["white"].reflectance, glm::dvec3(0.725, 0.71, 0.68)));
  EXPECT_TRUE(near(by_name["red"].reflectance, glm::dvec3(0.63, 0.065, 0.05)));
  EXPECT_TRUE(near(by_name["green"].reflectance, glm::dvec3(0.14, 0.45, 0.091)));
  EXPECT_TRUE(near(by_name["light"].reflectance, glm::dvec3(0.78, 0.78, 0.78)));
  EXPECT_TRUE(near(by_name["light"].emission, glm::dvec3(53.407, 37.699, 12.566)));
  for (const char* name : {"white", "red", "green"}) {
    EXPECT_FALSE(by_name[name].emits()) << name;
  }
  // The floor is the first face; exactly one polygon, the light, emits.
  EXPECT_EQ(scene.material_of(scene.polygons.front()).name, "white");
  EXPECT_EQ(std::count_if(scene.polygons.begin(), scene.polygons.end(),
                          [&](const Polygon& p) { return scene.material_of(p).emits(); }),
            1);
}

TEST_F(SceneLoading, FacingPlatesFacesKeepMaterialAndLine) {
  const Scene scene = load_obj((kScenes / "facing-plates.obj").string());
  ASSERT_EQ(scene.polygons.size(), 2u);
  EXPECT_EQ(scene.material_of(scene.polygons[0]).name, "emitter");
  EXPECT_TRUE(near(scene.material_of(scene.polygons[0]).emission, glm::dvec3(1, 1, 1)));
  EXPECT_EQ(scene.material_of(scene.polygons[1]).name, "grey");
  EXPECT_TRUE(near(scene.material_of(scene.polygons[1]).reflectance, glm::dvec3(0.5, 0.5, 0.5)));
  EXPECT_EQ(scene.polygons[0].source_line, 11);
  EXPECT_EQ(scene.polygons[1].source_line, 19);
  EXPECT_TRUE(near(scene.polygons[1].vertices.front(), glm::dvec3(0, 1, 0)));
}

TEST_F(SceneLoading, PerfectReflectorAccepted) {
  const Scene scene =
      load_obj_text("mtllib good.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n",
                    "newmtl a\nKd 1 1 1\nKe 1 1 1\n");
  ASSERT_EQ(scene.materials.size(), 1u);
  EXPECT_TRUE(near(scene.materials[0].reflectance, glm::dvec3(1, 1, 1)));
}

TEST_F(SceneLoading, HexagonWithTextureAndNormalIndices) {
  const Scene scene = load_obj_text(
      "mtllib good.mtl\n"
      "v 1 0 0\nv 0.5 0.866 0\nv -0.5 0.866 0\nv -1 0 0\nv -0.5 -0.866 0\nv 0.5 -0.866 0\n"
      "vt 0 0\nvn 0 0 1\n"
      "usemtl light\n"
      "f 1/1/1 2/1/1 3/1/1 4//1 5//1 6/1\n",
      test_data::kGoodMtl);
  ASSERT_EQ(scene.polygons.size(), 1u);
  const Polygon& hexagon = scene.polygons[0];
  EXPECT_TRUE(has_vertices(hexagon, 6, {{0, {1, 0, 0}}, {3, {-1, 0, 0}}, {5, {0.5, -0.866, 0}}}));
  EXPECT_EQ(hexagon.source_line, 11);
}

TEST_F(SceneLoading, NegativeIndicesAreRelative) {
  const Scene scene = load_obj_text(test_data::kObjHead +
                                        "usemtl white\nf 1 2 3\n"
                                        "v 5 0 0\nv 6 0 0\nv 6 1 0\nv 5 1 0\n"
                                        "usemtl light\nf -4 -3 -2 -1\n",
                                    test_data::kGoodMtl);
  ASSERT_EQ(scene.polygons.size(), 2u);
  const Polygon& quad = scene.polygons[1];
  EXPECT_TRUE(has_vertices(quad, 4, {{0, {5, 0, 0}}, {2, {6, 1, 0}}}));
  EXPECT_TRUE(scene.material_of(quad).emits());
  EXPECT_FALSE(scene.material_of(scene.polygons[0]).emits());
}

}  // namespace
}  // namespace radiosity
