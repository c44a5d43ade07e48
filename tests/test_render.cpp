// Tests of image output: vertex radiosity smoothing, the rasteriser and EXR/PNG files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <glm/geometric.hpp>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <vector>

#include "output/image_file.h"
#include "output/render.h"
#include "util/numbers.h"

#if RADIOSITY_HAVE_IMAGES
#include <OpenImageIO/imageio.h>
#endif

namespace radiosity {
namespace {

int add_vertex(Mesh& mesh, const glm::dvec3& position) {
  mesh.vertices.push_back(position);
  return static_cast<int>(mesh.vertices.size()) - 1;
}

// Corners counter-clockwise about the normal, as the mesh builder makes them.
void add_element(Mesh& mesh, int surface, std::initializer_list<int> corners) {
  Element e;
  e.surface = surface;
  e.corner_count = static_cast<int>(corners.size());
  std::copy(corners.begin(), corners.end(), e.corners.begin());
  std::vector<glm::dvec3> p;
  for (int c : corners) p.push_back(mesh.vertices[c]);
  const glm::dvec3 doubled_area_normal = e.corner_count == 3 ? glm::cross(p[1] - p[0], p[2] - p[0])
                                                             : glm::cross(p[2] - p[0], p[3] - p[1]);
  e.area = 0.5 * glm::length(doubled_area_normal);
  e.normal = glm::normalize(doubled_area_normal);
  for (const glm::dvec3& q : p) e.centroid += q / static_cast<double>(p.size());
  mesh.elements.push_back(e);
}

// An input polygon that is one quad element with its own four vertices.
void add_quad(Mesh& mesh, int surface, const glm::dvec3& a, const glm::dvec3& b,
              const glm::dvec3& c, const glm::dvec3& d) {
  add_element(mesh, surface,
              {add_vertex(mesh, a), add_vertex(mesh, b), add_vertex(mesh, c), add_vertex(mesh, d)});
}

int vertex_at(const Mesh& mesh, const glm::dvec3& position, int skip = 0) {
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (mesh.vertices[v] == position && skip-- == 0) return static_cast<int>(v);
  }
  ADD_FAILURE() << "no vertex at " << position.x << " " << position.y << " " << position.z;
  return 0;
}

void expect_rgb_near(const glm::dvec3& actual, const glm::dvec3& expected, double tolerance) {
  EXPECT_NEAR(actual.x, expected.x, tolerance);
  EXPECT_NEAR(actual.y, expected.y, tolerance);
  EXPECT_NEAR(actual.z, expected.z, tolerance);
}

glm::dvec3 pixel(const Image& image, int row, int column) {
  const float* p = &image.rgb[3 * (static_cast<std::size_t>(row) * image.width + column)];
  return {p[0], p[1], p[2]};
}

// Grey B, so that one number says what every channel should be.
std::vector<glm::dvec3> grey(std::initializer_list<double> values) {
  std::vector<glm::dvec3> b;
  for (double v : values) b.emplace_back(v);
  return b;
}

TEST(VertexRadiosity, AveragesAcrossSharedEdgesAndWeldedSurfacesButNotCorners) {
  Mesh mesh;
  // Surface 0, in the plane z = 0 facing +z: elements A (x in [0,1]) and B (x in [1,3]) share
  // the vertices of their common edge.
  const int v00 = add_vertex(mesh, {0, 0, 0});
  const int v10 = add_vertex(mesh, {1, 0, 0});
  const int v11 = add_vertex(mesh, {1, 1, 0});
  const int v01 = add_vertex(mesh, {0, 1, 0});
  const int v30 = add_vertex(mesh, {3, 0, 0});
  const int v31 = add_vertex(mesh, {3, 1, 0});
  add_element(mesh, 0, {v00, v10, v11, v01});
  add_element(mesh, 0, {v10, v30, v31, v11});
  // Surface 1, coplanar, x in [3,4], with vertices of its own on B's edge x = 3.
  add_quad(mesh, 1, {3, 0, 0}, {4, 0, 0}, {4, 1, 0}, {3, 1, 0});
  // Surface 2 at a right angle to A, along A's edge x = 0, facing +x.
  add_quad(mesh, 2, {0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1});
  ASSERT_DOUBLE_EQ(mesh.elements[1].area, 2.0);

  const std::vector<glm::dvec3> element_b = {{1, 10, 0}, {4, 40, 0}, {7, 70, 0}, {100, 0, 9}};
  const std::vector<glm::dvec3> b = vertex_radiosity(mesh, element_b);
  ASSERT_EQ(b.size(), mesh.vertices.size());

  expect_rgb_near(b[v00], {1, 10, 0}, 1e-12);  // not mixed with the wall at 90 degrees
  expect_rgb_near(b[v10], {3, 30, 0}, 1e-12);  // (1 * A + 2 * B) / 3
  expect_rgb_near(b[v11], {3, 30, 0}, 1e-12);
  expect_rgb_near(b[v30], {5, 50, 0}, 1e-12);  // (2 * B + 1 * surface 1) / 3
  expect_rgb_near(b[vertex_at(mesh, {3, 0, 0}, 1)], {5, 50, 0}, 1e-12);
  expect_rgb_near(b[vertex_at(mesh, {4, 1, 0})], {7, 70, 0}, 1e-12);
  expect_rgb_near(b[vertex_at(mesh, {0, 0, 0}, 1)], {100, 0, 9}, 1e-12);
  expect_rgb_near(b[vertex_at(mesh, {0, 0, 1})], {100, 0, 9}, 1e-12);
}

TEST(VertexRadiosity, SmoothsOnlyWithinTheSmoothingAngle) {
  for (const double tilt_deg : {0.5 * kSmoothingAngleDeg, 2.0 * kSmoothingAngleDeg}) {
    Mesh mesh;
    add_quad(mesh, 0, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
    // Hinged on the edge x = 1, rising by tilt_deg.
    const double t = tilt_deg * kPi / 180.0;
    const glm::dvec3 far_edge(1.0 + std::cos(t), 0.0, std::sin(t));
    add_quad(mesh, 1, {1, 0, 0}, far_edge, far_edge + glm::dvec3(0, 1, 0), {1, 1, 0});
    const std::vector<glm::dvec3> b = vertex_radiosity(mesh, grey({1, 3}));
    const double expected = tilt_deg < kSmoothingAngleDeg ? 2.0 : 1.0;
    EXPECT_NEAR(b[vertex_at(mesh, {1, 0, 0})].x, expected, 1e-12) << "tilt " << tilt_deg;
    EXPECT_NEAR(b[vertex_at(mesh, {0, 0, 0})].x, 1.0, 1e-12) << "tilt " << tilt_deg;
  }
}

TEST(VertexRadiosity, RejectsRadiosityOfTheWrongSize) {
  Mesh mesh;
  add_quad(mesh, 0, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
  EXPECT_THROW(vertex_radiosity(mesh, grey({1, 2})), std::invalid_argument);
}

// The camera of the render tests: at z = -3 looking at the origin along +z, 60 degrees high.
// Seen from there, +x is on the left of the picture (right = forward x up = -x).
RenderOptions small_view(int supersample = 2) {
  RenderOptions options;
  options.width = 32;
  options.height = 32;
  options.supersample = supersample;
  options.camera.eye = {0, 0, -3};
  options.camera.target = {0, 0, 0};
  options.camera.up = {0, 1, 0};
  options.camera.fov_deg = 60.0;
  return options;
}

// Where the camera of small_view sees plane z = 0 through the centre of output pixel `column`.
double world_x_at_column(const RenderOptions& options, int column) {
  const double focal = 0.5 * options.height / std::tan(options.camera.fov_deg * kPi / 360.0);
  return -(column + 0.5 - 0.5 * options.width) * 3.0 / focal;
}

// The square [-1,1]^2 at z = 0, facing the camera, as one element.
void add_facing_square(Mesh& mesh) {
  add_quad(mesh, 0, {1, -1, 0}, {-1, -1, 0}, {-1, 1, 0}, {1, 1, 0});
}

// The same square as one polygon of two elements sharing the edge x = 0.
void add_split_square(Mesh& mesh) {
  const int a = add_vertex(mesh, {1, -1, 0});
  const int b = add_vertex(mesh, {0, -1, 0});
  const int c = add_vertex(mesh, {-1, -1, 0});
  const int d = add_vertex(mesh, {-1, 1, 0});
  const int e = add_vertex(mesh, {0, 1, 0});
  const int f = add_vertex(mesh, {1, 1, 0});
  add_element(mesh, 0, {a, b, e, f});  // x in [0, 1]
  add_element(mesh, 0, {b, c, d, e});  // x in [-1, 0]
}

TEST(Render, UniformQuadShowsRadianceOverPiOnBlack) {
  Mesh mesh;
  add_facing_square(mesh);
  const RenderOptions options = small_view();
  const Image image = render(mesh, {{3.0, 6.0, 1.5}}, options);
  ASSERT_EQ(image.width, 32);
  ASSERT_EQ(image.height, 32);
  ASSERT_EQ(image.rgb.size(), 3u * 32 * 32);
  expect_rgb_near(pixel(image, 16, 16), glm::dvec3(3.0, 6.0, 1.5) / kPi, 1e-6);
  expect_rgb_near(pixel(image, 16, 10), glm::dvec3(3.0, 6.0, 1.5) / kPi, 1e-6);
  expect_rgb_near(pixel(image, 0, 0), glm::dvec3(0.0), 0.0);
  expect_rgb_near(pixel(image, 16, 1), glm::dvec3(0.0), 0.0);
  expect_rgb_near(pixel(image, 31, 16), glm::dvec3(0.0), 0.0);
}

TEST(Render, PositiveXIsOnTheLeftOfTheCornellBoxStyleCamera) {
  Mesh mesh;
  add_quad(mesh, 0, {1, -1, 0}, {0.2, -1, 0}, {0.2, 1, 0}, {1, 1, 0});
  const Image image = render(mesh, {{kPi, 0.0, 0.0}}, small_view());
  expect_rgb_near(pixel(image, 16, 10), {1.0, 0.0, 0.0}, 1e-6);
  expect_rgb_near(pixel(image, 16, 21), {0.0, 0.0, 0.0}, 0.0);
}

TEST(Render, GouraudInterpolatesVertexRadiosityWhereFlatKeepsEachElement) {
  Mesh mesh;
  add_split_square(mesh);
  // Vertex B is 1 at x = 1, 2 on the shared edge, 3 at x = -1: Gouraud shading is 2 - x.
  const std::vector<glm::dvec3> b = grey({1, 3});
  RenderOptions options = small_view();
  const Image gouraud = render(mesh, b, options);
  options.flat = true;
  const Image flat = render(mesh, b, options);
  for (int column : {9, 12, 15, 16, 19, 22}) {
    const double x = world_x_at_column(options, column);
    EXPECT_NEAR(gouraud.rgb[3 * (16 * 32 + column)], (2.0 - x) / kPi, 1e-5) << column;
    EXPECT_NEAR(flat.rgb[3 * (16 * 32 + column)], (x > 0 ? 1.0 : 3.0) / kPi, 1e-6) << column;
  }
  EXPECT_GT(std::abs(gouraud.rgb[3 * (16 * 32 + 15)] - flat.rgb[3 * (16 * 32 + 15)]), 0.25);
}

TEST(Render, GouraudIsPerspectiveCorrect) {
  Mesh mesh;
  // A floor at y = -1 receding from z = -2 to z = 8 in two elements: vertex B is 1, 2, 3 at
  // z = -2, 3, 8, so the exact shading is 1 + (z + 2) / 5; affine screen interpolation is not.
  const int near_right = add_vertex(mesh, {2, -1, -2});
  const int near_left = add_vertex(mesh, {-2, -1, -2});
  const int mid_right = add_vertex(mesh, {2, -1, 3});
  const int mid_left = add_vertex(mesh, {-2, -1, 3});
  const int far_right = add_vertex(mesh, {2, -1, 8});
  const int far_left = add_vertex(mesh, {-2, -1, 8});
  add_element(mesh, 0, {near_right, near_left, mid_left, mid_right});
  add_element(mesh, 0, {mid_right, mid_left, far_left, far_right});
  const RenderOptions options = small_view(1);
  const Image image = render(mesh, grey({1, 3}), options);
  const double focal = 0.5 * options.height / std::tan(options.camera.fov_deg * kPi / 360.0);
  for (int row : {19, 22, 25, 28, 31}) {
    const double ray_y = -(row + 0.5 - 16.0) / focal;
    const double z = -3.0 + -1.0 / ray_y;
    EXPECT_NEAR(image.rgb[3 * (row * 32 + 16)], (1.0 + (z + 2.0) / 5.0) / kPi, 1e-5) << row;
  }
  EXPECT_EQ(image.rgb[3 * (14 * 32 + 16)], 0.0f);  // above the horizon
}

TEST(Render, ClipsElementsThatPassBehindTheEye) {
  Mesh mesh;
  // A floor under the eye and a wall beside it, both from z = -10 to 10 (the eye is at z = -3),
  // and a wall through the eye that is seen edge-on.
  add_quad(mesh, 0, {-10, -1, -10}, {-10, -1, 10}, {10, -1, 10}, {10, -1, -10});
  add_quad(mesh, 1, {0.5, -1, -10}, {0.5, 1, -10}, {0.5, 1, 10}, {0.5, -1, 10});
  add_quad(mesh, 2, {0, -1, -10}, {0, 1, -10}, {0, 1, 10}, {0, -1, 10});
  for (bool wireframe : {false, true}) {
    RenderOptions options = small_view();
    options.wireframe = wireframe;
    const Image image = render(mesh, grey({kPi, 2 * kPi, 100 * kPi}), options);
    for (float value : image.rgb) ASSERT_TRUE(std::isfinite(value));
    EXPECT_NEAR(image.rgb[3 * (31 * 32 + 20)], 1.0, 1e-6);  // floor
    EXPECT_NEAR(image.rgb[3 * (16 * 32 + 0)], 2.0, 1e-6);   // wall, at z = -2.1
    EXPECT_EQ(image.rgb[3 * (2 * 32 + 20)], 0.0f);          // sky
  }
}

TEST(Render, WireframeDrawsElementEdgesOnePixelWideButNotQuadDiagonals) {
  Mesh mesh;
  add_split_square(mesh);
  RenderOptions options = small_view();
  options.flat = true;
  options.wireframe = true;
  const Image image = render(mesh, grey({1, 3}), options);
  // The shared edge x = 0 runs between columns 15 and 16: each has one of its two sample columns
  // on the line.
  EXPECT_NEAR(image.rgb[3 * (16 * 32 + 15)], 0.5 / kPi, 1e-6);
  EXPECT_NEAR(image.rgb[3 * (16 * 32 + 16)], 1.5 / kPi, 1e-6);
  EXPECT_NEAR(image.rgb[3 * (16 * 32 + 13)], 1.0 / kPi, 1e-6);
  // The diagonal of the element x in [0, 1] crosses row 16 at x = 0.5, in column 11.
  ASSERT_GT(world_x_at_column(options, 11), 0.4);
  ASSERT_LT(world_x_at_column(options, 11), 0.6);
  EXPECT_NEAR(image.rgb[3 * (16 * 32 + 11)], 1.0 / kPi, 1e-6);
}

TEST(Render, RejectsBadOptions) {
  Mesh mesh;
  add_facing_square(mesh);
  RenderOptions options = small_view();
  options.supersample = 0;
  EXPECT_THROW(render(mesh, grey({1}), options), std::invalid_argument);
  options = small_view();
  options.camera.target = options.camera.eye;
  EXPECT_THROW(render(mesh, grey({1}), options), std::invalid_argument);
  EXPECT_THROW(render(mesh, grey({1, 2}), small_view()), std::invalid_argument);
}

// image_file.cpp is built only where OpenImageIO is.
#if RADIOSITY_HAVE_IMAGES

TEST(ImageFile, RecognisesExrAndPngInAnyCase) {
  EXPECT_TRUE(is_image_path("out.exr"));
  EXPECT_TRUE(is_image_path("dir/Out.EXR"));
  EXPECT_TRUE(is_image_path("a.b/out.Png"));
  EXPECT_FALSE(is_image_path("out.jpg"));
  EXPECT_FALSE(is_image_path("exr"));
  EXPECT_FALSE(is_image_path("dir.png/out"));
}

class ImageFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = std::filesystem::temp_directory_path() /
                 ("radiosity-test-render-" + std::to_string(getpid()) + "-" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(directory_);
    std::filesystem::create_directories(directory_);
  }
  void TearDown() override { std::filesystem::remove_all(directory_); }

  std::string path(const std::string& name) const { return (directory_ / name).string(); }
  bool directory_is_empty() const { return std::filesystem::is_empty(directory_); }

  std::filesystem::path directory_;
};

template <class T>
std::vector<T> read_back(const std::string& path, OIIO::TypeDesc type, int width, int height) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    ADD_FAILURE() << path << ": " << OIIO::geterror();
    return {};
  }
  EXPECT_EQ(in->spec().width, width);
  EXPECT_EQ(in->spec().height, height);
  EXPECT_EQ(in->spec().nchannels, 3);
  std::vector<T> values(3 * static_cast<std::size_t>(width) * height);
  EXPECT_TRUE(in->read_image(0, 0, 0, 3, type, values.data())) << in->geterror();
  return values;
}

TEST_F(ImageFileTest, ExrKeepsLinearRadiance) {
  Image image;
  image.width = 3;
  image.height = 2;
  image.rgb = {0.0f, 0.25f, 0.5f, 1.0f, 5.25f, 100.0f, 1e-4f, 0.0f, 0.0f,
               0.3f, 0.6f,  0.9f, 2.0f, 0.0f,  0.125f, 7.0f,  8.0f, 9.0f};
  write_image(path("frame.exr"), image);
  EXPECT_EQ(read_back<float>(path("frame.exr"), OIIO::TypeDesc::FLOAT, 3, 2), image.rgb);
}

TEST_F(ImageFileTest, PngMapsTheLitPercentileToNinetyPercentInSrgb) {
  Image image;
  image.width = 4;
  image.height = 1;
  image.rgb = {0.25f, 0.25f, 0.25f, 0.25f, 0.25f, 0.25f, 0.25f, 0.25f, 0.25f, 0.0f, 0.0f, 0.0f};
  write_image(path("grey.png"), image);
  // 0.9 encodes to 1.055 * 0.9^(1/2.4) - 0.055 = 0.95469 -> 243; black stays 0.
  const std::vector<std::uint8_t> expected = {243, 243, 243, 243, 243, 243, 243, 243, 243, 0, 0, 0};
  EXPECT_EQ(read_back<std::uint8_t>(path("grey.png"), OIIO::TypeDesc::UINT8, 4, 1), expected);

  // One stop down: 0.45 encodes to 0.70141 -> 179.
  write_image(path("darker.png"), image, -1.0);
  EXPECT_EQ(read_back<std::uint8_t>(path("darker.png"), OIIO::TypeDesc::UINT8, 4, 1)[0], 179);
}

TEST_F(ImageFileTest, PngOfABlackImageStaysBlack) {
  Image image;
  image.width = 2;
  image.height = 2;
  image.rgb.assign(12, 0.0f);
  write_image(path("black.PNG"), image);
  EXPECT_EQ(read_back<std::uint8_t>(path("black.PNG"), OIIO::TypeDesc::UINT8, 2, 2),
            std::vector<std::uint8_t>(12, 0));
}

TEST_F(ImageFileTest, FailureThrowsNamingThePathAndLeavesNoFile) {
  Image image;
  image.width = 1;
  image.height = 1;
  image.rgb = {1.0f, 1.0f, 1.0f};
  const std::string missing = path("no-such-directory/out.exr");
  try {
    write_image(missing, image);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(missing), std::string::npos) << error.what();
  }
  EXPECT_TRUE(directory_is_empty());

  image.rgb.pop_back();
  EXPECT_THROW(write_image(path("short.exr"), image), std::runtime_error);
  EXPECT_THROW(write_image(path("out.tiff"), image), std::runtime_error);
  EXPECT_TRUE(directory_is_empty());
}

#endif  // RADIOSITY_HAVE_IMAGES

}  // namespace
}  // namespace radiosity
