// Tests of the exported meshes (PLY, glTF), of their vertex field across the T-vertices of the
// hierarchy, and of the pictures of every iteration.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <glm/geometric.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "cl/device.h"
#include "output/exported_mesh.h"
#include "output/ply_file.h"
#include "output/render.h"
#include "output/vertex_field.h"
#include "radiosity_run.h"
#include "scene/scene_file.h"
#include "solve/solver.h"

#if RADIOSITY_HAVE_IMAGES
#include <OpenImageIO/imageio.h>
#endif

namespace radiosity {
namespace {

namespace fs = std::filesystem;
using test_run::contents;
using test_run::run_radiosity;

const std::string kCornellBox = RADIOSITY_SCENES_DIR "/cornell-box.json";

class Export : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "radiosity-export-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// A PLY as this test reads it back: the binary layout write_ply declares, checked line by line.
struct PlyMesh {
  std::vector<glm::vec3> positions;
  std::vector<std::array<std::uint8_t, 3>> colours;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

template <class T>
T take(const std::string& bytes, std::size_t& at) {
  T value;
  if (at + sizeof(T) > bytes.size()) throw std::runtime_error("PLY: the data ends early");
  std::memcpy(&value, bytes.data() + at, sizeof(T));
  at += sizeof(T);
  return value;
}

PlyMesh read_ply(const std::string& file) {
  const std::string bytes = contents(file);
  const std::size_t end = bytes.find("end_header\n");
  if (bytes.rfind("ply\n", 0) != 0 || end == std::string::npos)
    throw std::runtime_error("not a PLY");
  std::istringstream header(bytes.substr(0, end));
  std::vector<std::string> properties;
  long long vertices = -1, faces = -1;
  for (std::string line; std::getline(header, line);) {
    if (line.rfind("comment", 0) == 0 || line == "ply") continue;
    if (line.rfind("element vertex ", 0) == 0)
      vertices = std::stoll(line.substr(15));
    else if (line.rfind("element face ", 0) == 0)
      faces = std::stoll(line.substr(13));
    else
      properties.push_back(line);
  }
  const std::vector<std::string> expected = {"format binary_little_endian 1.0",
                                             "property float x",
                                             "property float y",
                                             "property float z",
                                             "property uchar red",
                                             "property uchar green",
                                             "property uchar blue",
                                             "property list uchar uint vertex_indices"};
  if (properties != expected || vertices < 0 || faces < 0) throw std::runtime_error("PLY header");
  PlyMesh mesh;
  std::size_t at = end + 11;
  for (long long v = 0; v < vertices; ++v) {
    glm::vec3 p;
    for (int c = 0; c < 3; ++c) p[c] = take<float>(bytes, at);
    mesh.positions.push_back(p);
    std::array<std::uint8_t, 3> colour;
    for (auto& c : colour) c = take<std::uint8_t>(bytes, at);
    mesh.colours.push_back(colour);
  }
  for (long long f = 0; f < faces; ++f) {
    if (take<std::uint8_t>(bytes, at) != 3) throw std::runtime_error("PLY: a face is no triangle");
    std::array<std::uint32_t, 3> t;
    for (auto& i : t) i = take<std::uint32_t>(bytes, at);
    mesh.triangles.push_back(t);
  }
  if (at != bytes.size()) throw std::runtime_error("PLY: bytes after the last face");
  return mesh;
}

// The JSON chunk of a .glb.
nlohmann::json glb_json(const std::string& file) {
  const std::string bytes = contents(file);
  std::size_t at = 12;
  const auto length = take<std::uint32_t>(bytes, at);
  at += 4;
  return nlohmann::json::parse(bytes.substr(at, length));
}

// A 2 x 2 grid of unit quads, one polygon: 9 shared vertices, 8 triangles.
Mesh grid_mesh() {
  Mesh mesh;
  for (int y = 0; y <= 2; ++y) {
    for (int x = 0; x <= 2; ++x) mesh.vertices.push_back({x, y, 0});
  }
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 2; ++x) {
      Element e;
      e.corner_count = 4;
      e.corners = {3 * y + x, 3 * y + x + 1, 3 * y + x + 4, 3 * y + x + 3};
      e.normal = {0, 0, 1};
      e.area = 1.0;
      e.centroid = {x + 0.5, y + 0.5, 0};
      mesh.elements.push_back(e);
    }
  }
  return mesh;
}

// A quad of side 2 beside two of side 1, as a hierarchy's leaves are: their shared corner
// (2, 1) lies on the middle of the large quad's edge x = 2.
Mesh t_vertex_mesh() {
  Mesh mesh;
  const auto quad = [&mesh](glm::dvec3 lo, double side) {
    Element e;
    e.corner_count = 4;
    const int first = static_cast<int>(mesh.vertices.size());
    for (const glm::dvec3& d : {glm::dvec3(0, 0, 0), glm::dvec3(side, 0, 0),
                                glm::dvec3(side, side, 0), glm::dvec3(0, side, 0)}) {
      mesh.vertices.push_back(lo + d);
    }
    e.corners = {first, first + 1, first + 2, first + 3};
    e.normal = {0, 0, 1};
    e.area = side * side;
    e.centroid = lo + glm::dvec3(side / 2, side / 2, 0);
    mesh.elements.push_back(e);
  };
  quad({0, 0, 0}, 2.0);
  quad({2, 0, 0}, 1.0);
  quad({2, 1, 0}, 1.0);
  return mesh;
}

TEST(VertexField, SplitsTheLargerElementsEdgeAtAVertexOfItsSmallerNeighbours) {
  const Mesh mesh = t_vertex_mesh();
  const std::vector<glm::dvec3> b = {glm::dvec3(1.0), glm::dvec3(4.0), glm::dvec3(7.0)};
  const VertexField field = vertex_field(mesh, b);
  // The large quad: a fan of 5 triangles from its centre over its 5 outline vertices.
  EXPECT_EQ(field.first_triangle[1] - field.first_triangle[0], 5);
  EXPECT_EQ(field.first_triangle[3] - field.first_triangle[1], 4);
  int middle = -1;
  for (std::size_t v = 0; v < field.positions.size(); ++v) {
    if (field.positions[v] == glm::dvec3(2, 1, 0)) {
      EXPECT_EQ(middle, -1) << "one vertex at the T";
      middle = static_cast<int>(v);
    }
  }
  ASSERT_GE(middle, 0);
  // (4 * 1 + 1 * 4 + 1 * 7) / 6: the large quad counts in the mean at its edge's split.
  EXPECT_NEAR(field.radiosity[middle].x, 15.0 / 6.0, 1e-12);
  int uses = 0;
  for (int t = field.first_triangle[0]; t < field.first_triangle[1]; ++t) {
    for (int v : field.triangles[t]) uses += v == middle;
  }
  EXPECT_EQ(uses, 2);
  // The small quads' corners there take the same value.
  const std::vector<glm::dvec3> at_vertices = vertex_radiosity(mesh, b);
  EXPECT_NEAR(at_vertices[mesh.elements[1].corners[3]].x, 15.0 / 6.0, 1e-12);
  EXPECT_NEAR(at_vertices[mesh.elements[2].corners[0]].x, 15.0 / 6.0, 1e-12);
}

// Live mode blends a new B into the field of the mesh it has: the same values, centres of the
// T's fan included, as a field made anew, on a hierarchy's leaves as on the small T.
TEST(VertexField, ANewRadiosityBlendsToTheFieldMadeAnew) {
  SolveSettings settings;
  settings.method = Method::hierarchical;
  settings.hierarchical.eps = 1e-3;
  const HierarchicalResult solved = solve_hierarchical(
      load_scene(std::string(RADIOSITY_SCENES_DIR) + "/cornell-box.json").scene, settings);
  for (const Mesh& mesh : {t_vertex_mesh(), solved.leaves}) {
    std::vector<glm::dvec3> first, second;
    for (size_t i = 0; i < mesh.elements.size(); ++i) {
      first.push_back(glm::dvec3(1.0 + i % 7, 2.0, 0.5 * (i % 3)));
      second.push_back(glm::dvec3(3.0 - i % 5, 0.25 * (i % 11), 1.0));
    }
    const VertexField field = vertex_field(mesh, first);
    const std::vector<glm::dvec3> blended = blend_radiosity(field, second);
    const VertexField anew = vertex_field(mesh, second);
    ASSERT_EQ(blended.size(), anew.radiosity.size());
    for (size_t v = 0; v < blended.size(); ++v) {
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(blended[v][c], anew.radiosity[v][c], 1e-12);
    }
    EXPECT_GT(field.positions.size(), mesh.elements.size());
  }
}

TEST(VertexField, RendersWithoutAJumpAcrossTheT) {
  const Mesh mesh = t_vertex_mesh();
  const std::vector<glm::dvec3> b = {glm::dvec3(1.0), glm::dvec3(4.0), glm::dvec3(7.0)};
  RenderOptions options;
  options.width = options.height = 800;
  options.supersample = 1;
  options.camera.eye = {1.5, 1.0, 5.0};
  options.camera.target = {1.5, 1.0, 0.0};
  options.camera.fov_deg = 40.0;
  const Image image = render(mesh, b, options);
  // Looking down -z with +y up: x to the right, y upwards on the screen.
  const double focal = 0.5 * options.height / std::tan(20.0 * 3.14159265358979323846 / 180.0);
  const auto pixel_at = [&](double x, double y) {
    const int column = static_cast<int>(0.5 * options.width + focal * (x - 1.5) / 5.0);
    const int row = static_cast<int>(0.5 * options.height - focal * (y - 1.0) / 5.0);
    return image.rgb[3 * (static_cast<std::size_t>(row) * options.width + column)];
  };
  // Halfway between the corner (2, 0) and the T at (2, 1), both sides take the mean of 1.6 and
  // 2.5 (over pi); interpolating the large quad's corners alone would give 1.75.
  for (const double y : {0.25, 0.5, 0.75}) {
    const double left = pixel_at(2.0 - 0.004, y), right = pixel_at(2.0 + 0.004, y);
    EXPECT_NEAR(left, right, 0.02 * right) << "y " << y;
  }
  EXPECT_NEAR(pixel_at(2.0 - 0.004, 0.5), 2.05 / 3.14159265358979323846, 0.01);
}

TEST_F(Export, PlyLoadsBackWithItsVerticesAndTriangles) {
  const Mesh mesh = grid_mesh();
  const std::vector<glm::dvec3> b = {{1, 1, 1}, {2, 2, 2}, {3, 3, 3}, {4, 4, 4}};
  {
    OutputFile file(path("grid.ply"));
    write_ply(file, exported_mesh(mesh, b, 0.0));
    commit_output(file);
  }
  const PlyMesh ply = read_ply(path("grid.ply"));
  EXPECT_EQ(ply.positions.size(), 9u);
  EXPECT_EQ(ply.triangles.size(), 8u);
  for (const auto& t : ply.triangles) {
    for (std::uint32_t i : t) EXPECT_LT(i, ply.positions.size());
  }
  // The centre vertex is the mean of all four; the brightest corner the brightest colour.
  int centre = -1, brightest = -1;
  for (std::size_t v = 0; v < ply.positions.size(); ++v) {
    if (ply.positions[v] == glm::vec3(1, 1, 0)) centre = static_cast<int>(v);
    if (ply.positions[v] == glm::vec3(2, 2, 0)) brightest = static_cast<int>(v);
  }
  ASSERT_GE(centre, 0);
  ASSERT_GE(brightest, 0);
  EXPECT_LT(ply.colours[centre][0], ply.colours[brightest][0]);
  EXPECT_GT(ply.colours[centre][0], 0);
}

TEST_F(Export, TheCommandWritesPlyAndGlbOfOneMesh) {
  const auto run = run_radiosity({kCornellBox, "--quiet", "--max-edge", "100", "--export",
                                  path("box.ply"), "--export", path("box.glb")},
                                 dir_.string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const PlyMesh ply = read_ply(path("box.ply"));
  const nlohmann::json gltf = glb_json(path("box.glb"));
  const auto& primitive = gltf["meshes"][0]["primitives"][0];
  const auto& accessors = gltf["accessors"];
  EXPECT_EQ(ply.positions.size(),
            accessors[primitive["attributes"]["POSITION"].get<int>()]["count"]);
  EXPECT_EQ(3 * ply.triangles.size(), accessors[primitive["indices"].get<int>()]["count"]);
  EXPECT_TRUE(primitive["attributes"].contains("_RADIANCE"));
  EXPECT_TRUE(primitive["attributes"].contains("COLOR_0"));
  EXPECT_EQ(gltf["extensionsUsed"], nlohmann::json({"KHR_materials_unlit"}));
  EXPECT_EQ(gltf["cameras"].size(), 1u);
  for (const auto& t : ply.triangles) {
    for (std::uint32_t i : t) ASSERT_LT(i, ply.positions.size());
  }
}

TEST_F(Export, RefusesAnUnknownExtensionBeforeSolving) {
  const auto run = run_radiosity({kCornellBox, "--export", path("box.obj")}, dir_.string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--export: '" + path("box.obj") + "' must end in .glb or .ply"),
            std::string::npos)
      << run.err;
}

// Where a surface of triangles is not continuous: a vertex strictly inside another triangle's
// edge on the same surface (a T-junction, where a crack and a jump of colour show), and two
// vertices at one position of one surface with different values.
struct SeamFaults {
  int t_junctions = 0;
  int value_jumps = 0;
};

SeamFaults seam_faults(const std::vector<glm::dvec3>& position,
                       const std::vector<glm::dvec3>& value,
                       const std::vector<std::array<std::uint32_t, 3>>& triangles) {
  const double min_cosine = std::cos(kSmoothingAngleDeg * 3.14159265358979323846 / 180.0);
  std::vector<glm::dvec3> normal;
  double edge_sum = 0.0;
  for (const auto& t : triangles) {
    normal.push_back(glm::normalize(
        glm::cross(position[t[1]] - position[t[0]], position[t[2]] - position[t[0]])));
    for (int k = 0; k < 3; ++k) edge_sum += glm::length(position[t[(k + 1) % 3]] - position[t[k]]);
  }
  // Edges in a grid of cells about as large as an edge, so each corner meets only a few.
  const double cell = edge_sum / (3.0 * triangles.size());
  const auto key = [cell](const glm::dvec3& p) {
    return std::make_tuple(std::lround(std::floor(p.x / cell)), std::lround(std::floor(p.y / cell)),
                           std::lround(std::floor(p.z / cell)));
  };
  std::map<std::tuple<long, long, long>, std::vector<std::pair<int, int>>> edges_in;
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 a = position[triangles[i][k]], b = position[triangles[i][(k + 1) % 3]];
      const auto lo = key(glm::min(a, b) - 1e-6 * cell), hi = key(glm::max(a, b) + 1e-6 * cell);
      for (long x = std::get<0>(lo); x <= std::get<0>(hi); ++x) {
        for (long y = std::get<1>(lo); y <= std::get<1>(hi); ++y) {
          for (long z = std::get<2>(lo); z <= std::get<2>(hi); ++z) {
            edges_in[{x, y, z}].push_back({static_cast<int>(i), k});
          }
        }
      }
    }
  }
  SeamFaults faults;
  std::map<std::tuple<long, long, long>, std::vector<std::pair<int, std::uint32_t>>> corners_at;
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    for (std::uint32_t v : triangles[i]) {
      const glm::dvec3& p = position[v];
      corners_at[key(p)].push_back({static_cast<int>(i), v});
      for (const auto& [j, k] : edges_in[key(p)]) {
        if (glm::dot(normal[i], normal[j]) < min_cosine) continue;
        const glm::dvec3 a = position[triangles[j][k]], b = position[triangles[j][(k + 1) % 3]];
        const double length = glm::length(b - a);
        const double t = glm::dot(p - a, b - a) / (length * length);
        if (t > 1e-6 && t < 1 - 1e-6 && glm::length(a + t * (b - a) - p) < 1e-6 * length) {
          ++faults.t_junctions;
        }
      }
    }
  }
  for (const auto& [cell_key, corners] : corners_at) {
    for (const auto& [i, v] : corners) {
      for (const auto& [j, w] : corners) {
        if (v < w && glm::length(position[v] - position[w]) < 1e-6 * cell &&
            glm::dot(normal[i], normal[j]) >= min_cosine &&
            glm::length(value[v] - value[w]) > 1e-9 * glm::length(value[v])) {
          ++faults.value_jumps;
        }
      }
    }
  }
  return faults;
}

HierarchicalResult hierarchical_solution(const std::string& scene_file) {
  SolveSettings settings;
  settings.method = Method::hierarchical;
  settings.hierarchical.eps = 1e-4;
  return solve_hierarchical(load_scene(scene_file).scene, settings);
}

// Seam faults of the exported mesh.
SeamFaults exported_seam_faults(const HierarchicalResult& result) {
  const ExportedMesh exported = exported_mesh(result.leaves, result.solution.radiosity, 0.0);
  const std::vector<glm::dvec3> positions(exported.positions.begin(), exported.positions.end());
  const std::vector<glm::dvec3> radiance(exported.radiance.begin(), exported.radiance.end());
  return seam_faults(positions, radiance, exported.triangles);
}

TEST_F(Export, TheHierarchysSharedEdgesAgreeOnBothSides) {
  const HierarchicalResult result = hierarchical_solution(kCornellBox);
  const Mesh& leaves = result.leaves;
  const std::vector<glm::dvec3>& b = result.solution.radiosity;

  // The leaves as they are, each with its own corners and its own B: the check sees their
  // T-vertices and the jumps between them.
  std::vector<glm::dvec3> leaf_positions, leaf_values;
  std::vector<std::array<std::uint32_t, 3>> leaf_triangles;
  for (std::size_t i = 0; i < leaves.elements.size(); ++i) {
    const Element& e = leaves.elements[i];
    const auto first = static_cast<std::uint32_t>(leaf_positions.size());
    for (int k = 0; k < e.corner_count; ++k) {
      leaf_positions.push_back(leaves.corner(e, k));
      leaf_values.push_back(b[i]);
    }
    for (int t = 0; t + 2 < e.corner_count; ++t) {
      leaf_triangles.push_back({first, first + t + 1, first + t + 2});
    }
  }
  const SeamFaults raw = seam_faults(leaf_positions, leaf_values, leaf_triangles);
  EXPECT_GT(raw.t_junctions, 100);
  EXPECT_GT(raw.value_jumps, 100);

  const SeamFaults faults = exported_seam_faults(result);
  EXPECT_EQ(faults.t_junctions, 0);
  EXPECT_EQ(faults.value_jumps, 0);
  std::printf("%zu leaves: %d T-junctions and %d jumps as leaves\n", leaves.elements.size(),
              raw.t_junctions, raw.value_jumps);
}

// The thesis's box and the occluder scene: quads, triangles and the faces of a block.
TEST_F(Export, OtherScenesHaveNoSeamsEither) {
  for (const char* scene : {"thesis-box.json", "occluder.json", "bright-cube.json"}) {
    const SeamFaults faults =
        exported_seam_faults(hierarchical_solution(std::string(RADIOSITY_SCENES_DIR "/") + scene));
    EXPECT_EQ(faults.t_junctions, 0) << scene;
    EXPECT_EQ(faults.value_jumps, 0) << scene;
  }
}

#if RADIOSITY_HAVE_IMAGES
double mean_of_png(const std::string& file) {
  auto in = OIIO::ImageInput::open(file);
  if (!in) return -1.0;
  const OIIO::ImageSpec& spec = in->spec();
  std::vector<float> pixels(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
  in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data());
  double sum = 0.0;
  for (float p : pixels) sum += p;
  return sum / pixels.size();
}

TEST_F(Export, APictureOfEveryIterationAtOneExposure) {
  std::vector<std::pair<std::string, std::string>> runs = {{"jacobi", "cpu"},
                                                           {"hierarchical", "cpu"}};
  // On OpenCL each iteration's B (and the hierarchy's tree) is read back from the device.
  if (!list_devices().empty()) {
    runs.push_back({"jacobi", "opencl"});
    runs.push_back({"hierarchical", "opencl"});
  }
  for (const auto& [method, backend] : runs) {
    const std::string frames = path(method + "-" + backend);
    const auto run = run_radiosity({kCornellBox, "--quiet",      "--method",
                                    method,      "--backend",    backend,
                                    "--eps",     "1e-3",         "--max-edge",
                                    "100",       "--width",      "64",
                                    "--height",  "64",           "--image-every-iteration",
                                    frames,      "--report",     path(method + ".json"),
                                    "--image",   frames + ".png"},
                                   dir_.string());
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const int iterations = nlohmann::json::parse(contents(path(method + ".json")))["iterations"];
    ASSERT_GE(iterations, 2) << method;
    int count = 0;
    for (const auto& entry : fs::directory_iterator(frames))
      count += entry.path().extension() == ".png";
    EXPECT_EQ(count, iterations) << method;
    char last[32];
    std::snprintf(last, sizeof last, "/iteration-%04d.png", iterations);
    // One exposure: the light spreads and the pictures brighten, to the final picture itself.
    EXPECT_LT(mean_of_png(frames + "/iteration-0001.png"), mean_of_png(frames + last)) << method;
    EXPECT_EQ(contents(frames + last), contents(frames + ".png")) << method << " " << backend;
  }
}
#endif

TEST_F(Export, PicturesOfEveryIterationAreRefusedForTheDirectMethod) {
  const auto run =
      run_radiosity({kCornellBox, "--method", "direct", "--image-every-iteration", path("frames")},
                    dir_.string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("error: --image-every-iteration:"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(path("frames")));
}

}  // namespace
}  // namespace radiosity
