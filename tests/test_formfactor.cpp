// Tests of the form factors: point-to-polygon and element factors against closed forms.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <random>
#include <string>
#include <vector>

#include "formfactor/element_formfactor.h"
#include "formfactor/near_field.h"
#include "geometry/polygon_geometry.h"
#include "mesh/mesh.h"
#include "scene/scene.h"
#include "scene/scene_file.h"
#include "shared/formfactor.h"
#include "util/numbers.h"

namespace radiosity {
namespace {

const glm::dvec3 kUp(0, 0, 1);
const glm::dvec3 kDown(0, 0, -1);

// ---- Closed forms (Howell's catalogue of radiation configuration factors) ----

// Differential element to a coaxial parallel disk of radius r at distance h.
double point_to_coaxial_disk(double r, double h) { return r * r / (h * h + r * r); }

// Differential element to a parallel a x b rectangle at distance c, one corner straight above.
double point_to_parallel_rectangle_corner(double a, double b, double c) {
  const double x = a / c, y = b / c;
  const double sx = std::sqrt(1 + x * x), sy = std::sqrt(1 + y * y);
  return (x / sx * std::atan(y / sx) + y / sy * std::atan(x / sy)) / (2 * kPi);
}

// Differential element at the origin facing +z to the rectangle x in [0, a], z in [0, b] of the
// plane y = c (perpendicular to the element's plane, one edge along the element's horizon).
// From Lambert's contour integral: only the two edges parallel to x contribute.
double point_to_perpendicular_rectangle(double a, double b, double c) {
  const double s = std::sqrt(b * b + c * c);
  return (std::atan(a / c) - c / s * std::atan(a / s)) / (2 * kPi);
}

// C-11: parallel, directly opposed a x b rectangles at distance c.
double parallel_rectangles(double a, double b, double c) {
  const double x = a / c, y = b / c;
  const double x2 = x * x, y2 = y * y;
  const double sx = std::sqrt(1 + x2), sy = std::sqrt(1 + y2);
  return 2 / (kPi * x * y) *
         (std::log(std::sqrt((1 + x2) * (1 + y2) / (1 + x2 + y2))) + x * sy * std::atan(x / sy) +
          y * sx * std::atan(y / sx) - x * std::atan(x) - y * std::atan(y));
}

// C-14: from a w x l rectangle to an h x l rectangle at a right angle, sharing the edge l.
double perpendicular_rectangles_common_edge(double w, double h, double l) {
  const double hh = h / l, ww = w / l;
  const double h2 = hh * hh, w2 = ww * ww, s2 = h2 + w2;
  const double s = std::sqrt(s2);
  const double log_term = std::log((1 + w2) * (1 + h2) / (1 + s2)) +
                          w2 * std::log(w2 * (1 + s2) / ((1 + w2) * s2)) +
                          h2 * std::log(h2 * (1 + s2) / ((1 + h2) * s2));
  return (ww * std::atan(1 / ww) + hh * std::atan(1 / hh) - s * std::atan(1 / s) +
          0.25 * log_term) /
         (kPi * ww);
}

// Coaxial parallel disks of radii r1 (receiver) and r2 at distance h.
double coaxial_disks(double r1, double r2, double h) {
  const double a = r1 / h, b = r2 / h;
  const double x = 1 + (1 + b * b) / (a * a);
  return 0.5 * (x - std::sqrt(x * x - 4 * (b / a) * (b / a)));
}

// ---- Geometry helpers ----

double polygon_factor(const glm::dvec3& x, const glm::dvec3& n, const std::vector<glm::dvec3>& p,
                      const glm::dvec3& n_s) {
  return ff_polygon(x, n, p.data(), static_cast<int>(p.size()), n_s);
}

// Corners of a regular n-gon of circumradius r around `center` in a plane z = const,
// counter-clockwise about +z (facing_up) or -z.
std::vector<glm::dvec3> regular_polygon(const glm::dvec3& center, double r, int n, bool facing_up) {
  std::vector<glm::dvec3> corners;
  for (int k = 0; k < n; ++k) {
    const double angle = (facing_up ? 2 : -2) * kPi * k / n;
    corners.push_back(center + glm::dvec3(r * std::cos(angle), r * std::sin(angle), 0));
  }
  return corners;
}

// ff_polygon takes at most FF_MAX_POLYGON_CORNERS corners, so a many-sided polygon is summed as a
// fan of sectors (its center and a run of consecutive corners): the contour integrals of the
// interior edges cancel, and the sum is the factor of the whole polygon.
double fan_factor(const glm::dvec3& x, const glm::dvec3& n, const glm::dvec3& center,
                  const std::vector<glm::dvec3>& rim, const glm::dvec3& n_s) {
  constexpr int kRimEdgesPerSector = FF_MAX_POLYGON_CORNERS - 2;
  const int count = static_cast<int>(rim.size());
  double sum = 0.0;
  for (int first = 0; first < count; first += kRimEdgesPerSector) {
    std::vector<glm::dvec3> sector = {center};
    for (int k = first; k <= std::min(first + kRimEdgesPerSector, count); ++k) {
      sector.push_back(rim[k % count]);
    }
    sum += polygon_factor(x, n, sector, n_s);
  }
  return sum;
}

Polygon polygon_of(std::vector<glm::dvec3> vertices) {
  Polygon p;
  p.vertices = std::move(vertices);
  return p;
}

// A mesh of the given polygons, each cut so that no element edge is longer than max_edge.
Mesh mesh_of(const std::vector<Polygon>& polygons, double max_edge) {
  Scene scene;
  scene.materials.push_back(Material{"grey", glm::dvec3(0.5), glm::dvec3(0.0)});
  scene.polygons = polygons;
  return build_mesh(scene, max_edge);
}

constexpr double kOneElementPerPolygon = 1e9;

// Area-weighted factor from every element of surface `from` to every element of surface `to`.
double surface_factor(const Mesh& mesh, int from, int to, const FormFactorSettings& settings) {
  double weighted = 0.0, area = 0.0;
  for (const Element& receiver : mesh.elements) {
    if (receiver.surface != from) continue;
    area += receiver.area;
    for (const Element& sender : mesh.elements) {
      if (sender.surface == to) {
        weighted += receiver.area * element_form_factor(mesh, receiver, sender, settings);
      }
    }
  }
  return weighted / area;
}

FormFactorSettings analytic_with_samples(int n) {
  FormFactorSettings settings;
  settings.kind = FormFactorKind::analytic;
  settings.receiver_samples = n;
  return settings;
}

// ---- Point to polygon ----

TEST(FormFactorPolygon, CoaxialDiskAs512GonMatchesClosedForm) {
  constexpr int kSides = 512;
  for (const double r : {0.25, 1.0, 4.0}) {
    for (const double h : {0.5, 1.0, 3.0}) {
      const glm::dvec3 center(0, 0, h);
      const double f =
          fan_factor({0, 0, 0}, kUp, center, regular_polygon(center, r, kSides, false), kDown);
      // The polygon lies between its inscribed and circumscribed disks, so does its factor.
      const double inscribed = point_to_coaxial_disk(r * std::cos(kPi / kSides), h);
      const double circumscribed = point_to_coaxial_disk(r, h);
      EXPECT_GE(f, inscribed) << "r " << r << " h " << h;
      EXPECT_LE(f, circumscribed) << "r " << r << " h " << h;
      EXPECT_NEAR(f, circumscribed, circumscribed - inscribed) << "r " << r << " h " << h;
    }
  }
}

// polygon_factor from the origin, facing up, to rectangle(a, b, c) (lit towards `facing`)
// equals closed_form(a, b, c) for every a, b and c of the lists.
template <typename Rectangle, typename ClosedForm>
void expect_closed_form(const std::vector<double>& as, const std::vector<double>& bs,
                        const std::vector<double>& cs, const glm::dvec3& facing,
                        Rectangle rectangle, ClosedForm closed_form) {
  for (const double a : as) {
    for (const double b : bs) {
      for (const double c : cs) {
        EXPECT_NEAR(polygon_factor({0, 0, 0}, kUp, rectangle(a, b, c), facing),
                    closed_form(a, b, c), 1e-13)
            << "a " << a << " b " << b << " c " << c;
      }
    }
  }
}

TEST(FormFactorPolygon, ParallelRectangleWithCornerAboveMatchesClosedForm) {
  // Facing down: counter-clockwise about -z is clockwise seen from above.
  const auto rectangle = [](double a, double b, double c) {
    return std::vector<glm::dvec3>{{0, 0, c}, {0, b, c}, {a, b, c}, {a, 0, c}};
  };
  expect_closed_form({0.1, 1.0, 3.0}, {0.5, 2.0}, {0.2, 1.0, 5.0}, kDown, rectangle,
                     point_to_parallel_rectangle_corner);
  // A rectangle that covers a quadrant of the sky sees a quarter of the hemisphere's weight.
  EXPECT_NEAR(point_to_parallel_rectangle_corner(1e6, 1e6, 1), 0.25, 1e-6);
}

TEST(FormFactorPolygon, PerpendicularRectangleMatchesClosedForm) {
  const auto rectangle = [](double a, double b, double c) {
    return std::vector<glm::dvec3>{{0, c, 0}, {a, c, 0}, {a, c, b}, {0, c, b}};
  };
  expect_closed_form({0.3, 1.0, 2.0}, {0.5, 1.0, 4.0}, {0.1, 1.0, 2.5}, {0, -1, 0}, rectangle,
                     point_to_perpendicular_rectangle);
  // A wall that fills half of the horizon sees a quarter of the hemisphere's weight.
  EXPECT_NEAR(point_to_perpendicular_rectangle(1e6, 1e6, 1), 0.25, 1e-6);
}

TEST(FormFactorPolygon, StraddlingTheHorizonEqualsTheHandClippedPolygon) {
  const glm::dvec3 facing_minus_y(0, -1, 0);
  // A wall in the plane y = 1 reaching below the receiver's plane z = 0.
  const std::vector<glm::dvec3> straddling = {{-1, 1, -0.5}, {1, 1, -0.5}, {1, 1, 1}, {-1, 1, 1}};
  const std::vector<glm::dvec3> clipped = {{-1, 1, 0}, {1, 1, 0}, {1, 1, 1}, {-1, 1, 1}};
  const double f_straddling = polygon_factor({0, 0, 0}, kUp, straddling, facing_minus_y);
  EXPECT_NEAR(f_straddling, polygon_factor({0, 0, 0}, kUp, clipped, facing_minus_y), 1e-14);
  EXPECT_NEAR(f_straddling, 2 * point_to_perpendicular_rectangle(1, 1, 1), 1e-13);

  // A tilted receiver, whose horizon x + 2z = 0 cuts the square across two of its sides.
  const glm::dvec3 tilted = glm::normalize(glm::dvec3(1, 0, 2));
  const std::vector<glm::dvec3> square = {{-1, 1, -1}, {1, 1, -1}, {1, 1, 1}, {-1, 1, 1}};
  const std::vector<glm::dvec3> above = {{1, 1, -0.5}, {1, 1, 1}, {-1, 1, 1}, {-1, 1, 0.5}};
  EXPECT_NEAR(polygon_factor({0, 0, 0}, tilted, square, facing_minus_y),
              polygon_factor({0, 0, 0}, tilted, above, facing_minus_y), 1e-14);

  // A triangle whose apex alone is above the horizon.
  const std::vector<glm::dvec3> triangle = {{-1, 2, -1}, {1, 2, -1}, {0, 2, 1}};
  const std::vector<glm::dvec3> apex = {{0.5, 2, 0}, {0, 2, 1}, {-0.5, 2, 0}};
  EXPECT_NEAR(polygon_factor({0, 0, 0}, kUp, triangle, facing_minus_y),
              polygon_factor({0, 0, 0}, kUp, apex, facing_minus_y), 1e-14);

  // Entirely below the horizon: nothing.
  const std::vector<glm::dvec3> below = {{-1, 1, -2}, {1, 1, -2}, {1, 1, -1}, {-1, 1, -1}};
  EXPECT_EQ(polygon_factor({0, 0, 0}, kUp, below, facing_minus_y), 0.0);
}

TEST(FormFactorPolygon, SenderFacingAwayGivesZero) {
  // The square above the receiver, wound counter-clockwise about +z: its front faces away.
  const std::vector<glm::dvec3> facing_up = {{-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}};
  EXPECT_EQ(polygon_factor({0, 0, 0}, kUp, facing_up, kUp), 0.0);
  std::vector<glm::dvec3> facing_down(facing_up.rbegin(), facing_up.rend());
  EXPECT_NEAR(polygon_factor({0, 0, 0}, kUp, facing_down, kDown),
              4 * point_to_parallel_rectangle_corner(1, 1, 1), 1e-13);
  // The same for the approximations.
  EXPECT_EQ(ff_point({0, 0, 0}, kUp, {0, 0, 1}, kUp, 4.0), 0.0);
  EXPECT_EQ(ff_disk({0, 0, 0}, kUp, {0, 0, 1}, kUp, 4.0), 0.0);
  EXPECT_GT(ff_point({0, 0, 0}, kUp, {0, 0, 1}, kDown, 4.0), 0.0);
}

TEST(FormFactorPolygon, StableWhenSeenNearlyEdgeOn) {
  // The receiver sits a distance d in front of the plane y = d of a wall 2 wide, 1 high that
  // rises from its horizon; the wall's bottom edge subtends an angle close to pi, where acos
  // would lose half the digits (an error near sqrt(machine epsilon) / d) and atan2 loses none.
  const glm::dvec3 facing_minus_y(0, -1, 0);
  for (const double d : {1e-3, 1e-6, 1e-9}) {
    const std::vector<glm::dvec3> wall = {{-1, d, 0}, {1, d, 0}, {1, d, 1}, {-1, d, 1}};
    const double expected = 2 * point_to_perpendicular_rectangle(1, 1, d);
    EXPECT_NEAR(polygon_factor({0, 0, 0}, kUp, wall, facing_minus_y), expected, 1e-14)
        << "distance " << d;
  }
  // Far out along a plate's plane: a tiny factor, still to full relative precision.
  for (const double d : {1e-4, 1e-8}) {
    // The rectangle x in [-1, 1], z in [2, 3] of the plane y = d, seen from a receiver facing +z.
    const std::vector<glm::dvec3> plate = {{-1, d, 2}, {1, d, 2}, {1, d, 3}, {-1, d, 3}};
    const double expected =
        2 * (point_to_perpendicular_rectangle(1, 3, d) - point_to_perpendicular_rectangle(1, 2, d));
    const double s2 = std::sqrt(4 + d * d), s3 = std::sqrt(9 + d * d);
    const double expected_without_cancellation =
        2 * (d / s2 * std::atan(1 / s2) - d / s3 * std::atan(1 / s3)) / (2 * kPi);
    EXPECT_NEAR(expected, expected_without_cancellation, 1e-15);
    EXPECT_NEAR(polygon_factor({0, 0, 0}, kUp, plate, facing_minus_y),
                expected_without_cancellation, 1e-6 * expected_without_cancellation)
        << "distance " << d;
  }
}

// ---- Element to element ----

TEST(FormFactorElement, ParallelOpposedRectanglesMatchC11) {
  struct Case {
    double a, b, c;
  };
  for (const Case& k : {Case{1, 1, 1}, Case{2, 1, 0.5}, Case{1, 3, 2}}) {
    const Mesh mesh =
        mesh_of({polygon_of({{0, 0, 0}, {k.a, 0, 0}, {k.a, k.b, 0}, {0, k.b, 0}}),
                 polygon_of({{0, 0, k.c}, {0, k.b, k.c}, {k.a, k.b, k.c}, {k.a, 0, k.c}})},
                kOneElementPerPolygon);
    ASSERT_EQ(mesh.elements.size(), 2u);
    const double exact = parallel_rectangles(k.a, k.b, k.c);
    // 16 x 16 midpoint samples on the receiver: a second-order rule whose error here is
    // 0.6e-3 to 1.4e-3 of F (more for the closer, wider pair), so 2e-3 holds them all.
    const double f16 =
        element_form_factor(mesh, mesh.elements[0], mesh.elements[1], analytic_with_samples(16));
    EXPECT_NEAR(f16, exact, 2e-3 * exact) << "a " << k.a << " b " << k.b << " c " << k.c;
    // Second order: halving the spacing quarters the error, so the limit is the closed form.
    const double f8 =
        element_form_factor(mesh, mesh.elements[0], mesh.elements[1], analytic_with_samples(8));
    EXPECT_NEAR((f8 - exact) / (f16 - exact), 4.0, 0.2)
        << "f8 " << f8 << " f16 " << f16 << " exact " << exact;
  }
  // The catalogue's value for unit squares one unit apart.
  EXPECT_NEAR(parallel_rectangles(1, 1, 1), 0.19982, 5e-6);
}

// Two rectangles l long that share their edge along x (the catalogue's C-14): the receiver w
// wide in z = 0 facing +z, the sender h high in y = 0 facing +y; one element each.
struct CommonEdge {
  double w, h, l;
};
const CommonEdge kCommonEdgeCases[] = {{1, 1, 1}, {0.5, 2, 1}, {2, 1, 3}};

Mesh common_edge_pair(const CommonEdge& k) {
  return mesh_of({polygon_of({{0, 0, 0}, {k.l, 0, 0}, {k.l, k.w, 0}, {0, k.w, 0}}),
                  polygon_of({{0, 0, 0}, {0, 0, k.h}, {k.l, 0, k.h}, {k.l, 0, 0}})},
                 kOneElementPerPolygon);
}

TEST(FormFactorElement, PerpendicularRectanglesWithCommonEdgeMatchC14) {
  for (const CommonEdge& k : kCommonEdgeCases) {
    const Mesh mesh = common_edge_pair(k);
    const double exact = perpendicular_rectangles_common_edge(k.w, k.h, k.l);
    // The point factor has a logarithmic kink at the common edge, which slows the midpoint rule
    // below second order; at 16 x 16 the error is at most 1.1e-3 of F for these shapes.
    const double f =
        element_form_factor(mesh, mesh.elements[0], mesh.elements[1], analytic_with_samples(16));
    EXPECT_NEAR(f, exact, 3e-3 * exact) << "w " << k.w << " h " << k.h << " l " << k.l;
  }
  EXPECT_NEAR(perpendicular_rectangles_common_edge(1, 1, 1), 0.20004, 5e-6);
}

// The full-matrix near field (shared/pair_formfactor.h): a touching pair takes 8 x 8 Gauss
// points over its smaller element, and both directions come from that one quadrature.
TEST(FormFactorNearField, PerpendicularRectanglesWithCommonEdgeAreReciprocalAndMatchC14) {
  for (const CommonEdge& k : kCommonEdgeCases) {
    const Mesh mesh = common_edge_pair(k);
    const FormFactorSettings settings;
    const double f_01 = full_matrix_form_factor(mesh, 0, 1, settings, 1.0);
    const double f_10 = full_matrix_form_factor(mesh, 1, 0, settings, 1.0);
    const double a_0 = mesh.elements[0].area, a_1 = mesh.elements[1].area;
    const std::string what = "w " + std::to_string(k.w) + " h " + std::to_string(k.h);
    // Measured: at most 1.6e-4 of F off (the receiver's centroid alone: -65% to +9%).
    EXPECT_NEAR(f_01, perpendicular_rectangles_common_edge(k.w, k.h, k.l), 1e-3 * f_01) << what;
    EXPECT_NEAR(f_10, perpendicular_rectangles_common_edge(k.h, k.w, k.l), 1e-3 * f_10) << what;
    EXPECT_NEAR(a_0 * f_01, a_1 * f_10, 1e-12 * a_0 * f_01) << what;
  }
}

// A triangle is integrated as a square collapsed onto its first corner (no fold for the Gauss
// points to straddle): against 32 x 32 midpoint samples of its subdivision (measured: 1.9e-4
// apart; the centroid alone is 5% off).
TEST(FormFactorNearField, TouchingTriangleMatchesFineReceiverSampling) {
  const Mesh mesh = mesh_of({polygon_of({{0, 0, 0}, {1, 0, 0}, {0, 0.5, 0}}),
                             polygon_of({{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}})},
                            kOneElementPerPolygon);
  ASSERT_EQ(mesh.elements[0].corner_count, 3);
  const double fine =
      element_form_factor(mesh, mesh.elements[0], mesh.elements[1], analytic_with_samples(32));
  const double f = full_matrix_form_factor(mesh, 0, 1, FormFactorSettings{}, 1.0);
  EXPECT_NEAR(f, fine, 2e-3 * fine);
}

// In a closed room the near-field scales keep every row's sum of 1 (the centroid factors'),
// while the near pairs' reciprocity brings the columns, sum_i A_i F_ij / A_j, to 1 as well.
TEST(FormFactorNearField, ClosedCubeKeepsRowsOfOneAndBalancesColumns) {
  const Scene scene = load_obj(std::string(RADIOSITY_SCENES_DIR) + "/furnace-cube.obj");
  const Mesh mesh = build_mesh(scene, 1.0 / 4);
  const size_t n = mesh.elements.size();
  const FormFactorSettings settings;
  const NearFieldIndex near_field(mesh);
  std::vector<double> scales;
  for (size_t i = 0; i < n; ++i) scales.push_back(near_field.scale(i, settings));
  std::vector<double> column(n, 0.0), centroid_column(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    double row = 0.0;
    for (size_t j = 0; j < n; ++j) {
      const double f = full_matrix_form_factor(mesh, i, j, settings, scales[i]);
      row += f;
      column[j] += mesh.elements[i].area * f;
      centroid_column[j] += mesh.elements[i].area *
                            element_form_factor(mesh, mesh.elements[i], mesh.elements[j], settings);
    }
    ASSERT_NEAR(row, 1.0, 1e-9) << "row " << i;
  }
  double worst = 0.0, worst_centroid = 0.0;
  for (size_t j = 0; j < n; ++j) {
    worst = std::max(worst, std::abs(column[j] / mesh.elements[j].area - 1.0));
    worst_centroid =
        std::max(worst_centroid, std::abs(centroid_column[j] / mesh.elements[j].area - 1.0));
  }
  // Measured: 1.4e-3 (3.9e-2 with the centroid factors alone).
  EXPECT_GT(worst_centroid, 2e-2);
  EXPECT_LT(worst, 2e-3);
}

TEST(FormFactorElement, CoaxialDisksAsFanMeshed256GonsMatchClosedForm) {
  constexpr int kSides = 256;
  struct Case {
    double r1, r2, h;
  };
  for (const Case& k : {Case{1, 1, 1}, Case{0.5, 1.5, 1}, Case{1, 0.5, 2}}) {
    const Mesh mesh = mesh_of({polygon_of(regular_polygon({0, 0, 0}, k.r1, kSides, true)),
                               polygon_of(regular_polygon({0, 0, k.h}, k.r2, kSides, false))},
                              kOneElementPerPolygon);
    ASSERT_EQ(mesh.elements.size(), 2u * (kSides - 2));
    const double exact = coaxial_disks(k.r1, k.r2, k.h);
    // The polygons miss (2 pi / 256)^2 / 6 = 1e-4 of the disks' area. The receiver's fan
    // slivers reach across the disk, so n x n samples on each are a midpoint rule with a spacing
    // of about 2 r1 / n: second order, off by up to 0.5% at n = 4 and four times that at n = 2.
    const double f2 = surface_factor(mesh, 0, 1, analytic_with_samples(2));
    const double f4 = surface_factor(mesh, 0, 1, analytic_with_samples(4));
    const std::string where =
        "r1 " + std::to_string(k.r1) + " r2 " + std::to_string(k.r2) + " h " + std::to_string(k.h);
    EXPECT_NEAR(f4, exact, 1e-2 * exact) << where;
    EXPECT_NEAR((f2 - exact) / (f4 - exact), 4.0, 0.6) << where;
    // Richardson's extrapolation removes the h^2 term; what is left is below 1e-3 of F.
    EXPECT_NEAR((4 * f4 - f2) / 3, exact, 1e-3 * exact) << where;
  }
  EXPECT_NEAR(coaxial_disks(1, 1, 1), 0.5 * (3 - std::sqrt(5.0)), 1e-15);
}

TEST(FormFactorElement, PointAndDiskConvergeForFarApartSmallPatches) {
  // Sides of 0.01 and less would lose the closed form's digits to cancellation.
  double previous_point_error = 1.0, previous_disk_error = 1.0;
  for (const double side : {0.2, 0.05, 0.0125}) {
    const Mesh mesh =
        mesh_of({polygon_of({{0, 0, 0}, {side, 0, 0}, {side, side, 0}, {0, side, 0}}),
                 polygon_of({{0, 0, 1}, {0, side, 1}, {side, side, 1}, {side, 0, 1}})},
                kOneElementPerPolygon);
    const double exact = parallel_rectangles(side, side, 1);
    FormFactorSettings settings;
    settings.kind = FormFactorKind::point;
    const double point = element_form_factor(mesh, mesh.elements[0], mesh.elements[1], settings);
    settings.kind = FormFactorKind::disk;
    const double disk = element_form_factor(mesh, mesh.elements[0], mesh.elements[1], settings);
    const double point_error = std::abs(point - exact) / exact;
    const double disk_error = std::abs(disk - exact) / exact;
    // Both are exact to first order; the relative error falls with the square of side/distance.
    EXPECT_LT(point_error, side * side)
        << "side " << side << " point " << point << " exact " << exact;
    EXPECT_LT(disk_error, side * side) << "side " << side << " disk " << disk << " exact " << exact;
    // A quarter of the side: a sixteenth of the error.
    EXPECT_LT(point_error, 0.1 * previous_point_error) << "side " << side;
    EXPECT_LT(disk_error, 0.1 * previous_disk_error) << "side " << side;
    previous_point_error = point_error;
    previous_disk_error = disk_error;
  }
}

TEST(FormFactorElement, PointIsClampedForTouchingNeighbours) {
  // Two long strips of width w sharing their long edge at a right angle: the centroid-to-
  // centroid point factor is 1 / (pi w) before the clamp.
  const double w = 1e-3;
  const Mesh mesh = mesh_of({polygon_of({{0, 0, 0}, {1, 0, 0}, {1, w, 0}, {0, w, 0}}),
                             polygon_of({{0, 0, 0}, {0, 0, w}, {1, 0, w}, {1, 0, 0}})},
                            kOneElementPerPolygon);
  FormFactorSettings settings;
  settings.kind = FormFactorKind::point;
  EXPECT_EQ(element_form_factor(mesh, mesh.elements[0], mesh.elements[1], settings), 1.0);
  settings.kind = FormFactorKind::disk;
  const double disk = element_form_factor(mesh, mesh.elements[0], mesh.elements[1], settings);
  EXPECT_GT(disk, 0.0);
  EXPECT_LT(disk, 1.0);
  // The strips are long, so the exact value is nearly that of the infinite right-angle wedge,
  // 1 - sqrt(2) / 2, minus an end loss of order w.
  const double analytic =
      element_form_factor(mesh, mesh.elements[0], mesh.elements[1], analytic_with_samples(16));
  EXPECT_NEAR(analytic, 1 - std::sqrt(0.5), 0.01);
}

TEST(FormFactorPolygon, AlwaysWithinZeroAndOneAndAdditive) {
  std::mt19937_64 random(20240611);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const auto random_unit = [&] {
    while (true) {
      const glm::dvec3 v(uniform(random), uniform(random), uniform(random));
      const double length = glm::length(v);
      if (length > 0.1 && length < 1.0) return v / length;
    }
  };
  for (int trial = 0; trial < 4000; ++trial) {
    // A convex polygon: 3 to 8 points at increasing angles on a circle in a random plane.
    const glm::dvec3 n_s = random_unit();
    const glm::dvec3 u = glm::normalize(glm::cross(n_s, random_unit()));
    const glm::dvec3 v = glm::cross(n_s, u);
    const glm::dvec3 center(uniform(random), uniform(random), uniform(random));
    const double radius = 0.05 + std::abs(uniform(random));
    const int corner_count = 3 + trial % 6;
    std::vector<double> angles;
    for (int k = 0; k < corner_count; ++k) angles.push_back(kPi * (uniform(random) + 1.0));
    std::sort(angles.begin(), angles.end());
    std::vector<glm::dvec3> corners;
    for (double a : angles)
      corners.push_back(center + radius * (std::cos(a) * u + std::sin(a) * v));
    // Receivers anywhere, some very close to the sender's plane.
    glm::dvec3 x(uniform(random), uniform(random), uniform(random));
    if (trial % 4 == 0) x = center + 1e-7 * uniform(random) * n_s + 0.5 * radius * u;
    const glm::dvec3 n_r = random_unit();
    const double area = polygon_area(corners);

    const double f = polygon_factor(x, n_r, corners, n_s);
    const std::string where = "trial " + std::to_string(trial);
    ASSERT_GE(f, 0.0) << where;
    ASSERT_LE(f, 1.0) << where;
    const double point = ff_point(x, n_r, center, n_s, area);
    const double disk = ff_disk(x, n_r, center, n_s, area);
    ASSERT_TRUE(point >= 0.0 && point <= 1.0) << where << ": " << point;
    ASSERT_TRUE(disk >= 0.0 && disk <= 1.0) << where << ": " << disk;

    // Cut along the chord from corner 0 to corner 2: both halves are convex, factors add.
    const std::vector<glm::dvec3> first(corners.begin(), corners.begin() + 3);
    std::vector<glm::dvec3> second = {corners[0]};
    second.insert(second.end(), corners.begin() + 2, corners.end());
    const double halves = polygon_factor(x, n_r, first, n_s) +
                          (second.size() >= 3 ? polygon_factor(x, n_r, second, n_s) : 0.0);
    ASSERT_NEAR(f, halves, 1e-9) << where;
  }
}

// ---- Whole scenes ----

// Largest distance of a polygon's vertices from its Newell plane.
double non_planarity(const Polygon& p) {
  const glm::dvec3 normal = polygon_normal(p.vertices);
  const glm::dvec3 centroid = polygon_centroid(p.vertices);
  double distance = 0.0;
  for (const glm::dvec3& v : p.vertices) {
    distance = std::max(distance, std::abs(glm::dot(normal, v - centroid)));
  }
  return distance;
}

bool wholly_in_front_of(const Mesh& mesh, const Element& e, const Element& plane) {
  for (int k = 0; k < e.corner_count; ++k) {
    if (glm::dot(plane.normal, mesh.corner(e, k) - plane.centroid) <= 0.0) return false;
  }
  return true;
}

// Compares A_a F_ab with A_b F_ba on random pairs of non-adjacent elements: farther apart than
// twice the max edge, each wholly in front of the other (a pair that straddles a plane has a
// kinked integrand and a first-order error). Returns how many pairs were compared.
int expect_reciprocity(const Scene& scene, const Mesh& mesh, double max_edge,
                       const std::vector<bool>& surface_used, double tolerance) {
  const FormFactorSettings settings = analytic_with_samples(8);
  std::mt19937_64 random(7);
  std::uniform_int_distribution<size_t> pick(0, mesh.elements.size() - 1);
  int compared = 0;
  for (int trial = 0; trial < 20000 && compared < 400; ++trial) {
    const Element& a = mesh.elements[pick(random)];
    const Element& b = mesh.elements[pick(random)];
    if (a.surface == b.surface || !surface_used[a.surface] || !surface_used[b.surface]) continue;
    if (glm::length(a.centroid - b.centroid) < 2 * max_edge) continue;
    if (!wholly_in_front_of(mesh, a, b) || !wholly_in_front_of(mesh, b, a)) continue;
    const double ab = a.area * element_form_factor(mesh, a, b, settings);
    const double ba = b.area * element_form_factor(mesh, b, a, settings);
    EXPECT_NEAR(ab, ba, tolerance * std::max(ab, ba))
        << "surfaces " << a.surface << " and " << b.surface << " of " << scene.source;
    ++compared;
  }
  return compared;
}

TEST(FormFactorElement, ReciprocityOnTheCornellBox) {
  const Scene scene = load_obj(std::string(RADIOSITY_SCENES_DIR) + "/cornell-box.obj");
  const double max_edge = 100.0;
  const Mesh mesh = build_mesh(scene, max_edge);
  // The published left wall is twisted by 3.2 mm; see the disabled test below.
  std::vector<bool> planar;
  for (const Polygon& p : scene.polygons) planar.push_back(non_planarity(p) < 1e-6);
  // 8 x 8 receiver samples: the worst of all such pairs is off by 2.4e-3 (4 x 4: 9.6e-3).
  EXPECT_GE(expect_reciprocity(scene, mesh, max_edge, planar, 1e-2), 300);
}

// Fails today: the left wall of cornell-box.obj is 1.07 mm off its plane (accepted by the
// planarity check). The mesh keeps the twisted corners while every element's normal is the
// polygon's Newell normal, so the receiver side (cosine from that normal) and the sender side
// (contour integral over the twisted corners) describe different surfaces. At grazing angles
// the two differ by up to 4.5%, whatever the sample count (8 or 64 x 64 alike).
TEST(FormFactorElement, ReciprocityOnTheTwistedCornellLeftWall) {
  const Scene scene = load_obj(std::string(RADIOSITY_SCENES_DIR) + "/cornell-box.obj");
  const double max_edge = 100.0;
  const Mesh mesh = build_mesh(scene, max_edge);
  std::vector<bool> used(scene.polygons.size(), false);
  constexpr int kFloor = 0, kLeftWall = 4;
  used[kFloor] = used[kLeftWall] = true;
  ASSERT_GT(non_planarity(scene.polygons[kLeftWall]), 1.0);
  EXPECT_GE(expect_reciprocity(scene, mesh, max_edge, used, 1e-2), 100);
}

TEST(FormFactorElement, ClosureInTheFurnaceCube) {
  const Scene scene = load_obj(std::string(RADIOSITY_SCENES_DIR) + "/furnace-cube.obj");
  const Mesh mesh = build_mesh(scene, 1.0 / 8);
  ASSERT_EQ(mesh.elements.size(), 6u * 64);
  // Each receiver point sees the five other faces, which tile its whole hemisphere: the exact
  // point-to-polygon factors sum to 1 at every sample, up to rounding.
  for (const int samples : {1, 3}) {
    const FormFactorSettings settings = analytic_with_samples(samples);
    double worst = 0.0;
    for (const Element& receiver : mesh.elements) {
      double sum = 0.0;
      for (const Element& sender : mesh.elements) {
        sum += element_form_factor(mesh, receiver, sender, settings);
      }
      worst = std::max(worst, std::abs(sum - 1.0));
      ASSERT_NEAR(sum, 1.0, 1e-9) << "samples " << samples << " receiver at " << receiver.centroid.x
                                  << " " << receiver.centroid.y << " " << receiver.centroid.z;
    }
    RecordProperty("worst_closure_error_samples_" + std::to_string(samples), std::to_string(worst));
  }
}

}  // namespace
}  // namespace radiosity
