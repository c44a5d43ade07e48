// Rendering the solution: a z-buffered rasteriser of the elements seen from a pinhole camera.
#include "output/render.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>

#include "util/numbers.h"

namespace radiosity {

namespace {


// The near clipping plane lies this fraction of the scene's size in front of the eye: near
// enough to cut away nothing one could see, far enough to keep 1/z and screen positions finite.
constexpr double kNearPlaneFraction = 1e-5;

// Samples this little outside a triangle (in barycentric units) still count as inside, so that
// rounding cannot open a crack along an edge two triangles share; the z-buffer settles overlap.
constexpr double kCoverageSlack = 1e-9;

// Below this doubled area (in samples squared) a triangle covers no sample centre in practice,
// and its barycentric coefficients would blow up.
constexpr double kMinDoubledScreenArea = 1e-12;

// More bands than threads, so that a few expensive bands do not leave the other threads idle.
constexpr int kBandsPerThread = 4;

void check_radiosity_size(const Mesh& mesh, const std::vector<glm::dvec3>& element_radiosity) {
  if (element_radiosity.size() != mesh.elements.size()) {
    throw std::invalid_argument("radiosity has " + std::to_string(element_radiosity.size()) +
                                " values for " + std::to_string(mesh.elements.size()) +
                                " elements");
  }
}

struct Bounds {
  glm::dvec3 lo{0.0};
  glm::dvec3 hi{0.0};
  void include(const glm::dvec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  double diagonal() const { return glm::length(hi - lo); }
};

Bounds bounds_of(const std::vector<glm::dvec3>& points) {
  Bounds bounds;
  if (points.empty()) return bounds;
  bounds.lo = bounds.hi = points.front();
  for (const glm::dvec3& p : points) bounds.include(p);
  return bounds;
}

// ---- Camera ----

struct View {
  glm::dvec3 eye{0.0};
  glm::dvec3 right{0.0};
  glm::dvec3 up{0.0};
  glm::dvec3 forward{0.0};
  double focal = 0.0;  // samples per unit of x/z
  double center_x = 0.0;
  double center_y = 0.0;
  double near = 0.0;

  glm::dvec3 to_camera(const glm::dvec3& p) const {
    const glm::dvec3 d = p - eye;
    return {glm::dot(d, right), glm::dot(d, up), glm::dot(d, forward)};
  }
  // Only for points in front of the near plane.
  glm::dvec2 to_screen(const glm::dvec3& c) const {
    return {center_x + focal * c.x / c.z, center_y - focal * c.y / c.z};
  }
};

View make_view(const Camera& camera, int sample_width, int sample_height, double near) {
  const glm::dvec3 forward = camera.target - camera.eye;
  const glm::dvec3 side = glm::cross(forward, camera.up);
  if (!(glm::length(side) > 0.0)) {
    throw std::invalid_argument(
        "camera: the target must differ from the eye, and up must not point along the view");
  }
  if (!(camera.fov_deg > 0.0 && camera.fov_deg < 180.0)) {
    throw std::invalid_argument("camera: fov_deg must lie between 0 and 180, not " +
                                std::to_string(camera.fov_deg));
  }
  View view;
  view.eye = camera.eye;
  view.forward = glm::normalize(forward);
  view.right = glm::normalize(side);
  view.up = glm::cross(view.right, view.forward);
  view.focal = 0.5 * sample_height / std::tan(0.5 * camera.fov_deg * kPi / 180.0);
  view.center_x = 0.5 * sample_width;
  view.center_y = 0.5 * sample_height;
  view.near = near;
  return view;
}

// ---- Rasterising ----

// a * x + b * y + c over the screen, in sample coordinates.
struct LinearForm {
  double a = 0.0;
  double b = 0.0;
  double c = 0.0;
  double at(double x, double y) const { return a * x + b * y + c; }
};

LinearForm weighted_sum(const std::array<LinearForm, 3>& forms, double w0, double w1, double w2) {
  return {w0 * forms[0].a + w1 * forms[1].a + w2 * forms[2].a,
          w0 * forms[0].b + w1 * forms[1].b + w2 * forms[2].b,
          w0 * forms[0].c + w1 * forms[1].c + w2 * forms[2].c};
}

// The element's edges as lines on the screen, each scaled so that |form| is the distance in
// samples. For a sample inside a convex element, the nearest line is the nearest edge.
struct Outline {
  std::array<LinearForm, 4> lines;
  int count = 0;

  // The plane through the eye and the edge meets the screen in the edge's image, also where the
  // edge crosses the near plane, which projecting its end points could not give.
  void add_edge(const View& view, const glm::dvec3& from, const glm::dvec3& to) {
    const glm::dvec3 n = glm::cross(from, to);
    // Screen point (x, y) looks along ((x - cx) / f, -(y - cy) / f, 1); the line is n . ray = 0.
    const LinearForm line{n.x, -n.y, -n.x * view.center_x + n.y * view.center_y + n.z * view.focal};
    const double norm = std::hypot(line.a, line.b);
    // An edge seen end-on has no line, and its element is seen edge-on and draws nothing.
    if (norm > 0.0) lines[count++] = {line.a / norm, line.b / norm, line.c / norm};
  }

  double distance(double x, double y) const {
    double nearest = std::numeric_limits<double>::infinity();
    for (int k = 0; k < count; ++k) nearest = std::min(nearest, std::abs(lines[k].at(x, y)));
    return nearest;
  }
};

struct ShadedVertex {
  glm::dvec3 camera{0.0};  // position in camera space
  glm::dvec3 radiance{0.0};
};

using Triangle = std::array<ShadedVertex, 3>;

// The part of a triangle in front of the near plane: 0, 3 or 4 corners in order.
int clip_to_near(const Triangle& triangle, double near, std::array<ShadedVertex, 4>& clipped) {
  int count = 0;
  for (int i = 0; i < 3; ++i) {
    const ShadedVertex& from = triangle[i];
    const ShadedVertex& to = triangle[(i + 1) % 3];
    const bool from_in_front = from.camera.z >= near;
    if (from_in_front) clipped[count++] = from;
    if (from_in_front != (to.camera.z >= near)) {
      const double t = (near - from.camera.z) / (to.camera.z - from.camera.z);
      ShadedVertex cut{glm::mix(from.camera, to.camera, t),
                       glm::mix(from.radiance, to.radiance, t)};
      cut.camera.z = near;
      clipped[count++] = cut;
    }
  }
  return count;
}

// The samples of a band of rows: 1/z (0 where nothing was drawn) and radiance.
struct SampleBand {
  int width = 0;
  int row_begin = 0;
  int row_end = 0;
  std::vector<double> inverse_depth;
  std::vector<glm::vec3> radiance;

  SampleBand(int sample_width, int max_rows)
      : width(sample_width),
        inverse_depth(static_cast<std::size_t>(sample_width) * max_rows),
        radiance(inverse_depth.size()) {}

  void reset(int begin, int end) {
    row_begin = begin;
    row_end = end;
    const std::size_t used = static_cast<std::size_t>(width) * (end - begin);
    std::fill_n(inverse_depth.begin(), used, 0.0);
    std::fill_n(radiance.begin(), used, glm::vec3(0.0f));
  }
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y - row_begin) * width + x;
  }
};

int clamped_index(double coordinate, int lo, int hi) {
  return static_cast<int>(std::clamp(coordinate, static_cast<double>(lo), static_cast<double>(hi)));
}

// Depth-tested, with radiance interpolated perspective-correctly (linear in 1/z and radiance/z).
void draw_triangle(const View& view, const Triangle& triangle, const Outline* outline,
                   double half_line_width, SampleBand& band) {
  std::array<glm::dvec2, 3> p;
  std::array<double, 3> w;
  for (int i = 0; i < 3; ++i) {
    p[i] = view.to_screen(triangle[i].camera);
    w[i] = 1.0 / triangle[i].camera.z;
  }
  const double doubled_area =
      (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y);
  if (!(std::abs(doubled_area) > kMinDoubledScreenArea)) return;

  std::array<LinearForm, 3> barycentric;
  for (int i = 0; i < 3; ++i) {
    const glm::dvec2& pj = p[(i + 1) % 3];
    const glm::dvec2& pk = p[(i + 2) % 3];
    barycentric[i] = {(pj.y - pk.y) / doubled_area, (pk.x - pj.x) / doubled_area,
                      (pj.x * pk.y - pk.x * pj.y) / doubled_area};
  }
  const LinearForm inverse_depth = weighted_sum(barycentric, w[0], w[1], w[2]);
  std::array<LinearForm, 3> radiance_over_depth;
  for (int c = 0; c < 3; ++c) {
    radiance_over_depth[c] =
        weighted_sum(barycentric, w[0] * triangle[0].radiance[c], w[1] * triangle[1].radiance[c],
                     w[2] * triangle[2].radiance[c]);
  }

  // Sample (x, y) has its centre at (x + 0.5, y + 0.5).
  const double min_x = std::min({p[0].x, p[1].x, p[2].x});
  const double max_x = std::max({p[0].x, p[1].x, p[2].x});
  const double min_y = std::min({p[0].y, p[1].y, p[2].y});
  const double max_y = std::max({p[0].y, p[1].y, p[2].y});
  const int x_begin = clamped_index(std::ceil(min_x - 0.5), 0, band.width);
  const int x_end = clamped_index(std::floor(max_x - 0.5) + 1.0, 0, band.width);
  const int y_begin = clamped_index(std::ceil(min_y - 0.5), band.row_begin, band.row_end);
  const int y_end = clamped_index(std::floor(max_y - 0.5) + 1.0, band.row_begin, band.row_end);

  for (int y = y_begin; y < y_end; ++y) {
    const double sy = y + 0.5;
    for (int x = x_begin; x < x_end; ++x) {
      const double sx = x + 0.5;
      if (barycentric[0].at(sx, sy) < -kCoverageSlack ||
          barycentric[1].at(sx, sy) < -kCoverageSlack ||
          barycentric[2].at(sx, sy) < -kCoverageSlack) {
        continue;
      }
      const double depth_weight = inverse_depth.at(sx, sy);
      const std::size_t index = band.index(x, y);
      if (!(depth_weight > band.inverse_depth[index])) continue;
      band.inverse_depth[index] = depth_weight;
      if (outline != nullptr && outline->distance(sx, sy) < half_line_width) {
        band.radiance[index] = glm::vec3(0.0f);
      } else {
        band.radiance[index] = glm::vec3(glm::dvec3(radiance_over_depth[0].at(sx, sy),
                                                    radiance_over_depth[1].at(sx, sy),
                                                    radiance_over_depth[2].at(sx, sy)) /
                                         depth_weight);
      }
    }
  }
}

// A conservative screen box of an element, to skip it quickly in bands it cannot reach.
struct ScreenBox {
  float min_x, max_x, min_y, max_y;
};

class Rasterizer {
 public:
  Rasterizer(const Mesh& mesh, const View& view, const std::vector<glm::dvec3>& element_radiosity,
             const RenderOptions& options)
      : mesh_(mesh),
        view_(view),
        field_(vertex_field(mesh, element_radiosity)),
        flat_(options.flat),
        wireframe_(options.wireframe),
        // Each of the two elements beside an edge darkens its own side: one pixel in all.
        half_line_width_(0.5 * options.supersample) {
    camera_.reserve(field_.positions.size());
    for (const glm::dvec3& v : field_.positions) camera_.push_back(view.to_camera(v));
    const std::vector<glm::dvec3>& radiosity = flat_ ? element_radiosity : field_.radiosity;
    radiance_.reserve(radiosity.size());
    for (const glm::dvec3& b : radiosity) radiance_.push_back(b / kPi);
    boxes_.reserve(mesh.elements.size());
    for (std::size_t i = 0; i < mesh.elements.size(); ++i) boxes_.push_back(screen_box(i));
  }

  void draw(SampleBand& band) const {
    for (std::size_t i = 0; i < mesh_.elements.size(); ++i) {
      if (may_touch(boxes_[i], band)) draw_element(i, band);
    }
  }

 private:
  // The corners bound the element: its other field vertices lie on its edges or inside.
  ScreenBox screen_box(std::size_t element_index) const {
    const Element& e = mesh_.elements[element_index];
    constexpr float kInfinity = std::numeric_limits<float>::infinity();
    ScreenBox box{kInfinity, -kInfinity, kInfinity, -kInfinity};  // empty: touches no band
    int behind = 0;
    for (int k = 0; k < e.corner_count; ++k) {
      const glm::dvec3& c = camera_[field_.corner_vertex[4 * element_index + k]];
      if (c.z < view_.near) {
        ++behind;
        continue;
      }
      const glm::dvec2 s = view_.to_screen(c);
      box.min_x = std::min(box.min_x, static_cast<float>(s.x));
      box.max_x = std::max(box.max_x, static_cast<float>(s.x));
      box.min_y = std::min(box.min_y, static_cast<float>(s.y));
      box.max_y = std::max(box.max_y, static_cast<float>(s.y));
    }
    if (behind == e.corner_count) return box;
    // The cut across the near plane can reach anywhere on the screen.
    if (behind > 0) return {-kInfinity, kInfinity, -kInfinity, kInfinity};
    return box;
  }

  // One sample of margin covers the rounding of the box to float.
  static bool may_touch(const ScreenBox& box, const SampleBand& band) {
    return box.max_y >= band.row_begin - 1.0f && box.min_y <= band.row_end + 1.0f &&
           box.max_x >= -1.0f && box.min_x <= band.width + 1.0f;
  }

  void draw_element(std::size_t element_index, SampleBand& band) const {
    const Element& e = mesh_.elements[element_index];
    Outline outline;
    if (wireframe_) {
      const int* corners = &field_.corner_vertex[4 * element_index];
      for (int k = 0; k < e.corner_count; ++k) {
        outline.add_edge(view_, camera_[corners[k]], camera_[corners[(k + 1) % e.corner_count]]);
      }
    }
    const Outline* drawn_outline = wireframe_ ? &outline : nullptr;
    for (int t = field_.first_triangle[element_index]; t < field_.first_triangle[element_index + 1];
         ++t) {
      Triangle triangle;
      for (int k = 0; k < 3; ++k) {
        const int v = field_.triangles[t][k];
        triangle[k].camera = camera_[v];
        triangle[k].radiance = radiance_[flat_ ? element_index : static_cast<std::size_t>(v)];
      }
      std::array<ShadedVertex, 4> clipped;
      const int count = clip_to_near(triangle, view_.near, clipped);
      for (int f = 0; f + 2 < count; ++f) {
        draw_triangle(view_, {clipped[0], clipped[f + 1], clipped[f + 2]}, drawn_outline,
                      half_line_width_, band);
      }
    }
  }

  const Mesh& mesh_;
  const View& view_;
  const VertexField field_;
  bool flat_;
  bool wireframe_;
  double half_line_width_;
  std::vector<glm::dvec3> camera_;    // per field vertex
  std::vector<glm::dvec3> radiance_;  // per element if flat, else per field vertex
  std::vector<ScreenBox> boxes_;      // per element
};

// Box filter: each output pixel is the mean of its supersample x supersample samples.
void downsample(const SampleBand& band, int supersample, Image& image) {
  const float weight = 1.0f / static_cast<float>(supersample * supersample);
  for (int row = band.row_begin / supersample; row < band.row_end / supersample; ++row) {
    for (int column = 0; column < image.width; ++column) {
      glm::vec3 sum(0.0f);
      for (int dy = 0; dy < supersample; ++dy) {
        for (int dx = 0; dx < supersample; ++dx) {
          sum += band.radiance[band.index(column * supersample + dx, row * supersample + dy)];
        }
      }
      float* pixel = &image.rgb[3 * (static_cast<std::size_t>(row) * image.width + column)];
      pixel[0] = sum.x * weight;
      pixel[1] = sum.y * weight;
      pixel[2] = sum.z * weight;
    }
  }
}

// Runs body(worker) on `workers` threads; every started thread is joined even if one fails to
// start, since destroying a joinable std::thread terminates the program.
template <class Body>
void run_workers(int workers, const Body& body) {
  std::vector<std::thread> threads;
  threads.reserve(workers);
  try {
    for (int w = 0; w < workers; ++w) threads.emplace_back(body, w);
  } catch (...) {
    for (std::thread& thread : threads) thread.join();
    throw;
  }
  for (std::thread& thread : threads) thread.join();
}

// ---- Lines over the picture ----

// Draws each segment one pixel wide (a DDA over the longer screen axis), after clipping it to
// the part in front of the near plane.
void draw_segments(const View& view, const std::vector<ColoredSegment>& segments, Image& image) {
  for (const ColoredSegment& segment : segments) {
    glm::dvec3 a = view.to_camera(segment.from), b = view.to_camera(segment.to);
    if (a.z < view.near && b.z < view.near) continue;
    if (a.z < view.near) a += (b - a) * ((view.near - a.z) / (b.z - a.z));
    if (b.z < view.near) b += (a - b) * ((view.near - b.z) / (a.z - b.z));
    const glm::dvec2 p = view.to_screen(a), q = view.to_screen(b);
    const double length = std::max(std::abs(q.x - p.x), std::abs(q.y - p.y));
    const int steps = static_cast<int>(std::min(std::ceil(length), 1e5));
    for (int k = 0; k <= steps; ++k) {
      const glm::dvec2 at = steps > 0 ? p + (q - p) * (double(k) / steps) : p;
      const int x = static_cast<int>(std::floor(at.x)), y = static_cast<int>(std::floor(at.y));
      if (x < 0 || y < 0 || x >= image.width || y >= image.height) continue;
      float* pixel = &image.rgb[3 * (static_cast<std::size_t>(y) * image.width + x)];
      for (int c = 0; c < 3; ++c) pixel[c] = static_cast<float>(segment.radiance[c]);
    }
  }
}

}  // namespace

Image render(const Mesh& mesh, const std::vector<glm::dvec3>& element_radiosity,
             const RenderOptions& options) {
  check_radiosity_size(mesh, element_radiosity);
  if (options.width < 1 || options.height < 1 || options.supersample < 1) {
    throw std::invalid_argument("render: width, height and supersample must be positive, not " +
                                std::to_string(options.width) + ", " +
                                std::to_string(options.height) + ", " +
                                std::to_string(options.supersample));
  }
  const int supersample = options.supersample;
  Bounds scene = bounds_of(mesh.vertices);
  scene.include(options.camera.eye);
  const View view = make_view(options.camera, options.width * supersample,
                              options.height * supersample, kNearPlaneFraction * scene.diagonal());
  const Rasterizer rasterizer(mesh, view, element_radiosity, options);

  Image image;
  image.width = options.width;
  image.height = options.height;
  image.rgb.assign(3 * static_cast<std::size_t>(options.width) * options.height, 0.0f);

  const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int band_rows =
      (options.height + kBandsPerThread * threads - 1) / (kBandsPerThread * threads);
  const int band_count = (options.height + band_rows - 1) / band_rows;
  const int workers = std::min(threads, band_count);
  // Allocated here: a failed allocation inside a thread could not be reported.
  std::vector<SampleBand> bands(workers,
                                SampleBand(options.width * supersample, band_rows * supersample));
  std::atomic<int> next_band{0};
  run_workers(workers, [&](int worker) {
    SampleBand& samples = bands[worker];
    for (int band = next_band++; band < band_count; band = next_band++) {
      const int row_begin = band * band_rows;
      const int row_end = std::min(options.height, row_begin + band_rows);
      samples.reset(row_begin * supersample, row_end * supersample);
      rasterizer.draw(samples);
      downsample(samples, supersample, image);
    }
  });
  if (!options.segments.empty()) {
    draw_segments(make_view(options.camera, options.width, options.height, view.near),
                  options.segments, image);
  }
  return image;
}

}  // namespace radiosity
