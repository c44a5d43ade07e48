// Tests of what the `radiosity` command makes of real and forgiven OBJ files: assimp's OBJ test
// models load and solve with a light added by a JSON scene, forgiven faults warn once and exit
// 0, and --strict turns each into exit code 2 with one error line.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "data/forgiven_inputs.h"
#include "geometry/polygon_geometry.h"
#include "radiosity_run.h"
#include "scene/input_warnings.h"
#include "scene/obj_reader.h"
#include "scene/scene_file.h"
#include "scene/text_encoding.h"
#include "scene/text_file.h"
#include "scratch_directory.h"

namespace radiosity {
namespace {

namespace fs = std::filesystem;
using test_data::BadInput;
using test_run::lines_starting;
using test_run::run_radiosity;

// Debian's assimp-testmodels package.
const fs::path kAssimpObjModels = "/usr/share/assimp/models/OBJ";
// Quick settings: the elements are the input polygons, one ray per pair, a loose tolerance.
const std::vector<std::string> kQuickSolve = {
    "--method", "progressive", "--max-edge", "1e9",    "--visibility-rays",
    "1",        "--tolerance", "0.05",       "--quiet"};

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

template <typename TestBase>
class ScratchTest : public ScratchDirectoryTest<TestBase> {
 protected:
  using ScratchDirectoryTest<TestBase>::dir_;

  test_run::Run run(std::vector<std::string> args) { return run_radiosity(args, dir_.string()); }
};

using InputCli = ScratchTest<::testing::Test>;
using ForgivenInputCli = ScratchTest<::testing::TestWithParam<BadInput>>;

TEST_P(ForgivenInputCli, WarnsAndSolvesOrUnderStrictExitsTwo) {
  const BadInput& input = GetParam();
  write_files(input.files);
  const std::string scene = (dir_ / input.files.front().first).string();
  const std::string where = (dir_ / input.error_file).string() +
                            (input.error_line > 0 ? ":" + std::to_string(input.error_line) : "") +
                            ": ";
  const std::string report = (dir_ / "report.json").string();

  const test_run::Run forgiving =
      run({scene, "--max-edge", "10", "--visibility-rays", "0", "--quiet", "--report", report});
  EXPECT_EQ(forgiving.exit_code, 0) << forgiving.err;
  const std::vector<std::string> warnings = lines_starting(forgiving.err, "warning: " + where);
  EXPECT_EQ(warnings.size(), 1u) << forgiving.err;
  if (!warnings.empty()) {
    EXPECT_NE(lowercase(warnings[0]).find(input.word), std::string::npos) << warnings[0];
  }
  EXPECT_TRUE(fs::exists(report));
  fs::remove(report);

  const test_run::Run strict = run({scene, "--strict", "--quiet", "--report", report});
  EXPECT_EQ(strict.exit_code, 2) << strict.err;
  const std::vector<std::string> errors = lines_starting(strict.err, "error: ");
  ASSERT_EQ(errors.size(), 1u) << strict.err;
  EXPECT_EQ(errors[0].rfind("error: " + where, 0), 0u) << errors[0];
  EXPECT_NE(lowercase(errors[0]).find(input.word), std::string::npos) << errors[0];
  EXPECT_TRUE(lines_starting(strict.err, "warning: ").empty()) << strict.err;
  EXPECT_FALSE(fs::exists(report));
}

INSTANTIATE_TEST_SUITE_P(InputCli, ForgivenInputCli,
                         ::testing::ValuesIn(test_data::forgiven_inputs()),
                         [](const auto& info) { return info.param.name; });

TEST_F(InputCli, FifoAsMaterialLibraryDoesNotHang) {
  ASSERT_EQ(mkfifo((dir_ / "pipe.mtl").c_str(), 0600), 0);
  const fs::path obj = write("fifo.obj", "mtllib pipe.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const test_run::Run result = run({obj.string()});
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_EQ(lines_starting(result.err, "error: " + (dir_ / "pipe.mtl").string() + ": ").size(), 1u)
      << result.err;
}

// --- assimp's OBJ test models ----------------------------------------------------------------

// The models without a face of any area, and what the error says.
const std::map<std::string, std::string> kModelsWithoutSurfaces = {
    {"point_cloud.obj", "no faces"},
    {"testpoints.obj", "no faces"},
    {"testline.obj", "no faces"},
    // Its one face, f 1 2 4, runs through (0,0,0), (1,2,3) and (-1,-2,-3): a line.
    {"number_formats.obj", "no face has an area"},
};

std::vector<fs::path> obj_files_in(const fs::path& folder) {
  std::vector<fs::path> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    if (entry.path().extension() == ".obj") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// An OBJ of one square lamp of emission 1 above the scene's bounding box, facing down onto it.
std::string lamp_above(const Scene& scene, double* lamp_power) {
  glm::dvec3 low = scene.polygons[0].vertices[0], high = low;
  for (const Polygon& p : scene.polygons) {
    for (const glm::dvec3& v : p.vertices) {
      low = glm::min(low, v);
      high = glm::max(high, v);
    }
  }
  const double size = glm::length(high - low);
  const double y = high.y + 0.1 * size;
  const double x0 = low.x - 0.1 * size, x1 = high.x + 0.1 * size;
  const double z0 = low.z - 0.1 * size, z1 = high.z + 0.1 * size;
  *lamp_power = 3.0 * (x1 - x0) * (z1 - z0);
  std::ostringstream obj;
  obj.precision(17);
  obj << "mtllib lamp.mtl\nv " << x0 << " " << y << " " << z0 << "\nv " << x1 << " " << y << " "
      << z0 << "\nv " << x1 << " " << y << " " << z1 << "\nv " << x0 << " " << y << " " << z1
      << "\nusemtl lamp\nf 1 2 3 4\n";
  return obj.str();
}

TEST_F(InputCli, AssimpModelsWithFacesLoadAndSolveLit) {
  if (!fs::is_directory(kAssimpObjModels)) {
    GTEST_SKIP() << kAssimpObjModels << " is absent: install Debian's assimp-testmodels";
  }
  write("lamp.mtl", "newmtl lamp\nKd 0 0 0\nKe 1 1 1\n");
  int solved = 0;
  for (const fs::path& model : obj_files_in(kAssimpObjModels)) {
    const std::string name = model.filename().string();
    SCOPED_TRACE(name);
    if (kModelsWithoutSurfaces.count(name)) continue;
    const LoadedScene loaded = load_scene(model.string());
    double lamp_power = 0.0;
    const std::string lamp = name + ".lamp.obj";
    write(lamp, lamp_above(loaded.scene, &lamp_power));
    const nlohmann::json scene = {{"geometry", {model.string(), lamp}}};
    const fs::path json = write(name + ".json", scene.dump());
    const fs::path report = dir_ / (name + ".report.json");
    std::vector<std::string> args = {json.string(), "--report", report.string()};
    args.insert(args.end(), kQuickSolve.begin(), kQuickSolve.end());
    const test_run::Run result = run(args);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    EXPECT_TRUE(lines_starting(result.err, "error: ").empty()) << result.err;
    for (const std::string& warning : lines_starting(result.err, "warning: ")) {
      EXPECT_EQ(warning.find("emit"), std::string::npos) << warning;
    }
    // The lamp lights the model: more power leaves the scene than the lamp emits.
    const nlohmann::json summary = nlohmann::json::parse(test_run::contents(report.string()));
    EXPECT_GT(summary.at("radiated_power").get<double>(), lamp_power * 1.001);
    ++solved;
  }
  EXPECT_GE(solved, 18);
}

TEST_F(InputCli, AssimpModelsWithoutSurfacesExitTwoNamingTheFile) {
  if (!fs::is_directory(kAssimpObjModels)) {
    GTEST_SKIP() << kAssimpObjModels << " is absent: install Debian's assimp-testmodels";
  }
  std::vector<fs::path> refused;
  for (const auto& [name, word] : kModelsWithoutSurfaces) {
    if (fs::exists(kAssimpObjModels / name)) refused.push_back(kAssimpObjModels / name);
  }
  if (fs::is_directory(kAssimpObjModels / "invalid")) {
    for (const fs::path& model : obj_files_in(kAssimpObjModels / "invalid"))
      refused.push_back(model);
  }
  for (const fs::path& model : refused) {
    SCOPED_TRACE(model.string());
    const test_run::Run result = run({model.string(), "--quiet"});
    EXPECT_EQ(result.exit_code, 2) << result.err;
    const std::vector<std::string> errors = lines_starting(result.err, "error: " + model.string());
    ASSERT_EQ(errors.size(), 1u) << result.err;
    const auto expected = kModelsWithoutSurfaces.find(model.filename().string());
    if (expected != kModelsWithoutSurfaces.end()) {
      EXPECT_NE(errors[0].find(expected->second), std::string::npos) << errors[0];
    }
  }
}

TEST_F(InputCli, AssimpConcavePolygonsKeepTheirArea) {
  if (!fs::is_directory(kAssimpObjModels)) {
    GTEST_SKIP() << kAssimpObjModels << " is absent: install Debian's assimp-testmodels";
  }
  for (const char* name : {"concave_polygon.obj", "space_in_material_name.obj"}) {
    SCOPED_TRACE(name);
    const std::string path = (kAssimpObjModels / name).string();
    InputWarnings ignored(false);
    const ObjFile obj =
        read_obj(path, decoded_text(path, read_text_file(path, kMaxObjBytes)), ignored);
    double written = 0.0;
    for (const ObjFace& face : obj.faces) {
      std::vector<glm::dvec3> corners;
      for (int k = 0; k < face.corner_count; ++k) {
        corners.push_back(obj.vertices[obj.corners_of(face)[k]]);
      }
      written += polygon_area(corners);
    }
    double loaded = 0.0;
    for (const Polygon& p : load_scene(path).scene.polygons) loaded += polygon_area(p.vertices);
    EXPECT_NEAR(loaded, written, 1e-9 * written);
  }
}

}  // namespace
}  // namespace radiosity
