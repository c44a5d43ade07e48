// Tests of the OpenCL backend: kernels against double CPU references, solves, devices, limits.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "cl/device.h"
#include "cl/kernel_source.h"
#include "cl/runtime.h"
#include "formfactor/element_formfactor.h"
#include "mesh/mesh.h"
#include "opencl_test_support.h"
#include "radiosity_run.h"
#include "scene/scene.h"
#include "scene/scene_file.h"
#include "solve/opencl/device_scene.h"
#include "solve/opencl/device_sum.h"
#include "solve/opencl/kernel_setup.h"
#include "solve/opencl/kernel_signatures.h"
#include "solve/opencl/opencl_solver.h"
#include "solve/problem.h"
#include "solve/settings.h"
#include "solve/solution.h"
#include "solve/solver.h"
#include "util/byte_format.h"
#include "util/input_error.h"
#include "util/numbers.h"
#include "visibility/bvh.h"
#include "visibility/visibility.h"

namespace radiosity {
namespace {

namespace fs = std::filesystem;

using namespace test_support;

// ---------------------------------------------------------------------------------------------
// A random scene: convex planar triangles and quads with random normals, one per cell of a
// 3 x 3 x 3 grid of unit cells (so no two intersect), and seven large occluders in the centre
// cell and its face neighbours that hide many pairs partly.

// How far a polygon's centre may lie from its cell's.
constexpr double kCellJitter = 0.03;

Scene random_scene(uint32_t seed, int polygon_count) {
  Random random(seed);
  Scene scene;
  scene.source = "random scene " + std::to_string(seed);
  scene.materials = random_scene_materials();
  const std::vector<glm::dvec3> occluder_cells = {{0, 0, 0},  {0, 0, 1},  {0, 1, 0}, {1, 0, 0},
                                                  {0, 0, -1}, {0, -1, 0}, {-1, 0, 0}};
  std::vector<glm::dvec3> cells;
  for (int x = -1; x <= 1; ++x) {
    for (int y = -1; y <= 1; ++y) {
      for (int z = -1; z <= 1; ++z) {
        const glm::dvec3 cell(x, y, z);
        if (std::find(occluder_cells.begin(), occluder_cells.end(), cell) == occluder_cells.end()) {
          cells.push_back(cell);
        }
      }
    }
  }
  for (size_t i = cells.size(); i > 1; --i) std::swap(cells[i - 1], cells[random.below(i)]);
  for (const glm::dvec3& cell : occluder_cells) {
    scene.polygons.push_back(random_polygon(random, cell, 4, 0.45, kOccluderMaterial, kCellJitter));
  }
  for (int p = 0; p < polygon_count && p < static_cast<int>(cells.size()); ++p) {
    const int material = p % 4 == 0 ? kLightMaterial : (p % 2 ? kGreyMaterial : kRedMaterial);
    scene.polygons.push_back(random_polygon(random, cells[p], random.uniform() < 0.5 ? 3 : 4,
                                            random.uniform(0.2, 0.42), material, kCellJitter));
  }
  return scene;
}

// A scene with its mesh and BVH; the mesh has a row length that needs padding (n % 4 != 0).
struct RandomWorld {
  RandomWorld(uint32_t seed, int polygon_count, double max_edge)
      : scene(random_scene(seed, polygon_count)) {
    mesh = build_mesh(scene, max_edge);
    // One more small triangle (a single element) until the rows need padding.
    Random random(seed + 1);
    for (int extra = 0; mesh.elements.size() % 4 == 0; ++extra) {
      scene.polygons.push_back(random_polygon(random, glm::dvec3(-1.5 - extra, -1.5, -1.5), 3,
                                              0.4 * max_edge, kGreyMaterial, kCellJitter));
      mesh = build_mesh(scene, max_edge);
    }
    bvh = std::make_unique<PolygonBvh>(scene.polygons);
  }
  Scene scene;
  Mesh mesh;
  std::unique_ptr<PolygonBvh> bvh;
};

const RandomWorld& form_factor_world() {
  static const RandomWorld world(20240611, 20, 0.2);
  return world;
}

// ---------------------------------------------------------------------------------------------
// Comparing gathered factors K = F V from the device with the double CPU reference.

// Float tolerance of one factor: relative, with an absolute floor for factors near zero
// (the formulas cancel terms of order 1, so float keeps about 1e-7 absolute).
constexpr double kFactorRelative = 1e-4;
constexpr double kFactorFloor = 1e-3;
double factor_tolerance(double k) { return kFactorRelative * std::max(std::abs(k), kFactorFloor); }

// One device factor against the CPU's: agrees, differs only in how many of the visibility
// rays were blocked (a ray grazing an edge can go either way in float), or is wrong.
enum class FactorMatch { same, visibility_differs, wrong };

struct FactorComparison {
  FactorMatch match = FactorMatch::same;
  int cpu_visible_rays = 0, device_visible_rays = 0;
};

// `unoccluded` is the CPU's F without visibility and `visibility` the CPU's visible fraction.
FactorComparison compare_factor(double device, double cpu, double unoccluded, double visibility,
                                int rays) {
  FactorComparison result;
  if (std::isfinite(device) && std::abs(device - cpu) <= factor_tolerance(cpu)) return result;
  result.match = FactorMatch::wrong;
  if (rays <= 0 || unoccluded <= 0.0 || !std::isfinite(device)) return result;
  const long visible = std::lround(device / unoccluded * rays);
  const double implied = unoccluded * static_cast<double>(visible) / rays;
  if (visible >= 0 && visible <= rays && std::abs(device - implied) <= factor_tolerance(implied)) {
    result.match = FactorMatch::visibility_differs;
    result.cpu_visible_rays = static_cast<int>(std::lround(visibility * rays));
    result.device_visible_rays = static_cast<int>(visible);
  }
  return result;
}

// Visibility may differ on this share of the pairs that face each other, at most.
constexpr double kMaxVisibilityMismatchShare = 0.005;

struct FormFactorCase {
  FormFactorKind kind;
  int receiver_samples;
  int rays;
};

std::string case_name(const ::testing::TestParamInfo<FormFactorCase>& info) {
  return std::string(to_string(info.param.kind)) + "_samples" +
         std::to_string(info.param.receiver_samples) + "_rays" + std::to_string(info.param.rays);
}

class OpenClFormFactorMatrix : public OpenClTest,
                               public ::testing::WithParamInterface<FormFactorCase> {};

// The matrix in two bands (the second starting at an odd row), each filled by two launches, as
// the solver splits a matrix that exceeds one buffer or one launch; every entry poisoned first.
TEST_P(OpenClFormFactorMatrix, EveryEntryMatchesTheCpuCoupling) {
  const FormFactorCase c = GetParam();
  const RandomWorld& world = form_factor_world();
  const FormFactorSettings form_factor{c.kind, c.receiver_samples};
  std::unique_ptr<ElementVisibility> visibility;
  if (c.rays > 0) visibility = std::make_unique<ElementVisibility>(world.mesh, *world.bvh, c.rays);
  const RadiosityProblem problem(world.scene, world.mesh, form_factor, visibility.get());
  const size_t n = problem.size();
  const size_t stride = padded_row_length(n);
  ASSERT_NE(n % 4, 0u) << "the rows should need padding";

  ClRuntime& runtime = shared_runtime();
  const DeviceScene device_scene(runtime, problem, world.bvh.get());
  using Ff = FormFactorMatrix;
  BoundKernel<Ff> kernel(build_program(runtime, "formfactor_matrix.cl"));
  const DeviceBuffer<cl_int> row_links_buffer(runtime, n, "link counts");
  CL_CHECK(runtime.queue().enqueueFillBuffer(row_links_buffer, cl_int(0), 0, n * sizeof(cl_int)));

  const size_t split = (n / 2) | 1;
  const size_t band_rows[2][2] = {{0, split}, {split, n}};
  std::vector<float> matrix(n * stride, 0.0f);
  for (const auto& rows : band_rows) {
    const size_t first = rows[0], end = rows[1];
    const DeviceBuffer<cl_float> band(poisoned(runtime, (end - first) * stride, kPoison));
    const size_t middle = first + (end - first) / 3;
    for (const std::pair<size_t, size_t>& launch :
         {std::make_pair(first, middle), std::make_pair(middle, end)}) {
      kernel.set<Ff::n>(cl_int(n))
          .set<Ff::row_stride>(cl_int(stride))
          .set<Ff::row_begin>(cl_int(launch.first))
          .set<Ff::row_end>(cl_int(launch.second))
          .set<Ff::form_factor_kind>(cl_int(c.kind))
          .set<Ff::receiver_samples>(cl_int(c.receiver_samples))
          .set<Ff::rays>(cl_int(c.rays))
          .set<Ff::band>(band)
          .set<Ff::band_first_row>(cl_int(first))
          .set<Ff::row_links>(row_links_buffer)
          .set_from(device_scene)
          .set_from(device_scene.bvh);
      const size_t width =
          (stride + kFormFactorGroupWidth - 1) / kFormFactorGroupWidth * kFormFactorGroupWidth;
      kernel.launch(runtime, cl::NDRange(width, launch.second - launch.first),
                    cl::NDRange(kFormFactorGroupWidth, 1));
    }
    const std::vector<float> values = download<float>(runtime, band, (end - first) * stride);
    std::copy(values.begin(), values.end(), matrix.begin() + first * stride);
  }
  const std::vector<cl_int> row_links = download<cl_int>(runtime, row_links_buffer, n);

  long long facing_pairs = 0, wrong = 0, visibility_mismatches = 0, unwritten = 0;
  long long partly_visible = 0;
  std::ostringstream mismatches;
  for (size_t i = 0; i < n; ++i) {
    long long device_links = 0, cpu_links = 0, flips = 0;
    for (size_t j = 0; j < stride; ++j) {
      const float device = matrix[i * stride + j];
      if (std::isnan(device)) {
        if (++unwritten <= 10) ADD_FAILURE() << "K[" << i << "][" << j << "] was not written";
        continue;
      }
      if (j >= n) {
        ASSERT_EQ(device, 0.0f) << "padding column " << j << " of row " << i;
        continue;
      }
      device_links += device > 0.0f;
      const double cpu = problem.coupling(i, j);
      cpu_links += cpu > 0.0;
      const double unoccluded =
          full_matrix_form_factor(world.mesh, i, j, form_factor, problem.near_scale[i]);
      const double fraction = visibility && unoccluded > 0.0
                                  ? visibility->between(static_cast<int>(i), static_cast<int>(j))
                                  : 1.0;
      facing_pairs += unoccluded > 0.0;
      partly_visible += fraction > 0.0 && fraction < 1.0;
      const FactorComparison comparison = compare_factor(device, cpu, unoccluded, fraction, c.rays);
      if (comparison.match == FactorMatch::wrong) {
        if (++wrong <= 10) {
          ADD_FAILURE() << "K[" << i << "][" << j << "]: device " << device << ", cpu " << cpu
                        << " (unoccluded " << unoccluded << ", visible " << fraction << ")";
        }
      } else if (comparison.match == FactorMatch::visibility_differs) {
        if (++visibility_mismatches <= 20) {  // the count says how many more
          mismatches << "\n  K[" << i << "][" << j << "]: " << comparison.device_visible_rays
                     << " of " << c.rays << " rays visible on the device, "
                     << comparison.cpu_visible_rays << " on the cpu";
        }
      }
      flips += (device > 0.0f) != (cpu > 0.0);
    }
    EXPECT_EQ(row_links[i], device_links) << "row " << i << ": links against non-zero entries";
    EXPECT_LE(std::abs(device_links - cpu_links), flips)
        << "row " << i << ": device links " << device_links << ", cpu " << cpu_links;
  }
  EXPECT_EQ(unwritten, 0) << "entries left NaN";
  EXPECT_EQ(wrong, 0) << "entries outside the float tolerance";
  EXPECT_LE(visibility_mismatches, kMaxVisibilityMismatchShare * facing_pairs)
      << "visibility differs on " << visibility_mismatches << " of " << facing_pairs
      << " facing pairs:" << mismatches.str();
  if (visibility_mismatches > 0) {
    std::printf("visibility differs (grazing rays) on %lld of %lld facing pairs:%s\n",
                visibility_mismatches, facing_pairs, mismatches.str().c_str());
  }
  // The inputs must not be trivial: many facing pairs, and occlusion that is often partial.
  EXPECT_GT(facing_pairs, static_cast<long long>(n * n / 10));
  if (c.rays > 0) {
    EXPECT_GT(partly_visible, facing_pairs / 50);
  }
}

INSTANTIATE_TEST_SUITE_P(OpenCl, OpenClFormFactorMatrix,
                         ::testing::Values(FormFactorCase{FormFactorKind::point, 1, 0},
                                           FormFactorCase{FormFactorKind::point, 3, 16},
                                           FormFactorCase{FormFactorKind::disk, 1, 16},
                                           FormFactorCase{FormFactorKind::disk, 3, 0},
                                           FormFactorCase{FormFactorKind::analytic, 1, 0},
                                           FormFactorCase{FormFactorKind::analytic, 1, 16},
                                           FormFactorCase{FormFactorKind::analytic, 3, 0},
                                           FormFactorCase{FormFactorKind::analytic, 3, 16}),
                         case_name);

// ---------------------------------------------------------------------------------------------
// jacobi_sweep

using OpenClJacobiSweep = OpenClTest;

// A random dense matrix with positive entries and row sums below 1, random B, E, rho and areas,
// swept in two bands: next B, and the sums of the ambient step per row (row_sums: A (B' - B) per
// channel and A |B' - B| over the channels; gains: rho kappa, kappa the row's sum of K; escapes:
// A (1 - rho kappa) per channel, and A) against the sweep in double. Nothing is written past the
// rows. Then jacobi_ambient adds a scale (negative, positive, zero by channel) times the gains to
// B', down to no less than 0 (the negative scale takes some rows there), and nothing past the
// rows.
TEST_F(OpenClJacobiSweep, MatchesTheDoubleSweepInTwoBands) {
  constexpr size_t n = 301;
  const size_t stride = padded_row_length(n);
  Random random(31337);
  std::vector<float> matrix(n * stride, 0.0f);
  for (size_t i = 0; i < n; ++i) {
    std::vector<double> raw(n);
    double raw_sum = 0.0;
    for (double& k : raw) raw_sum += k = random.uniform(0.0, 1.0);
    const double row_sum = random.uniform(0.3, 0.97);
    for (size_t j = 0; j < n; ++j) {
      matrix[i * stride + j] = static_cast<float>(raw[j] * row_sum / raw_sum);
    }
  }
  std::vector<float> b[3];
  for (auto& channel : b) {
    channel.assign(stride, 0.0f);  // the padding is zero, as the solver keeps it
    for (size_t i = 0; i < n; ++i) channel[i] = static_cast<float>(random.uniform(0.0, 10.0));
  }
  std::vector<cl_float4> emission(n), reflectance(n);
  std::vector<float> areas(n);
  for (size_t i = 0; i < n; ++i) {
    emission[i] = float4_of({random.uniform(0, 2), random.uniform(0, 2), random.uniform(0, 2)});
    reflectance[i] = float4_of({random.uniform(0, 1), random.uniform(0, 1), random.uniform(0, 1)});
    areas[i] = static_cast<float>(random.uniform(0.1, 2.0));
  }

  ClRuntime& runtime = shared_runtime();
  const cl::Program program = build_program(runtime, "jacobi.cl");
  BoundKernel<JacobiSweep> sweep(program);
  const size_t split = 137;
  const size_t band_rows[2][2] = {{0, split}, {split, n}};
  DeviceBuffer<cl_float> bands[2];
  for (int k = 0; k < 2; ++k) {
    bands[k] = DeviceBuffer<cl_float>(
        upload(runtime, std::vector<float>(matrix.begin() + band_rows[k][0] * stride,
                                           matrix.begin() + band_rows[k][1] * stride)));
  }
  // Every buffer is held here until the end. The per-row sums have room for the padding rows,
  // which must stay poisoned.
  const cl_float4 poison4 = {{kPoison, kPoison, kPoison, kPoison}};
  DeviceBuffer<cl_float> previous[3], next[3];
  const DeviceBuffer<cl_float4> row_sums(poisoned(runtime, stride, poison4));
  const DeviceBuffer<cl_float4> gains(poisoned(runtime, stride, poison4));
  const DeviceBuffer<cl_float4> escapes(poisoned(runtime, stride, poison4));
  const DeviceBuffer<cl_float4> emission_buffer(upload(runtime, emission));
  const DeviceBuffer<cl_float4> reflectance_buffer(upload(runtime, reflectance));
  const DeviceBuffer<cl_float> areas_buffer(upload(runtime, areas));
  for (int c = 0; c < 3; ++c) {
    previous[c] = DeviceBuffer<cl_float>(upload(runtime, b[c]));
    next[c] = DeviceBuffer<cl_float>(poisoned(runtime, stride, kPoison));
  }
  sweep.set<JacobiSweep::n>(static_cast<cl_int>(n))
      .set<JacobiSweep::row_stride>(static_cast<cl_int>(stride))
      .set<JacobiSweep::b_red>(previous[0])
      .set<JacobiSweep::b_green>(previous[1])
      .set<JacobiSweep::b_blue>(previous[2])
      .set<JacobiSweep::next_red>(next[0])
      .set<JacobiSweep::next_green>(next[1])
      .set<JacobiSweep::next_blue>(next[2])
      .set<JacobiSweep::emission>(emission_buffer)
      .set<JacobiSweep::reflectance>(reflectance_buffer)
      .set<JacobiSweep::areas>(areas_buffer)
      .set<JacobiSweep::row_sums>(row_sums)
      .set<JacobiSweep::gains>(gains)
      .set<JacobiSweep::escapes>(escapes);

  // The second band first: the first band's rows must stay untouched until their own launch.
  for (const int k : {1, 0}) {
    sweep.set<JacobiSweep::band_first_row>(static_cast<cl_int>(band_rows[k][0]))
        .set<JacobiSweep::band>(bands[k])
        .launch(runtime, (band_rows[k][1] - band_rows[k][0]) * kGroupSize);
    if (k == 1) {
      const std::vector<float> red = download<float>(runtime, next[0], stride);
      const std::vector<cl_float4> first_sums = download<cl_float4>(runtime, row_sums, n);
      for (size_t i = 0; i < n; ++i) {
        ASSERT_EQ(std::isnan(red[i]), i < split) << "row " << i << " after the second band only";
        ASSERT_EQ(std::isnan(first_sums[i].s[3]), i < split)
            << "row " << i << "'s sums after the second band only";
      }
    }
  }
  std::vector<float> device_next[3];
  for (int c = 0; c < 3; ++c) device_next[c] = download<float>(runtime, next[c], stride);
  const std::vector<cl_float4> device_sums = download<cl_float4>(runtime, row_sums, stride);
  const std::vector<cl_float4> device_gains = download<cl_float4>(runtime, gains, stride);
  const std::vector<cl_float4> device_escapes = download<cl_float4>(runtime, escapes, stride);

  // Float sums of a few hundred positive terms: a few 1e-7 relative. The steps may cancel, so
  // their tolerance is relative to A (|B'| + |B|); 1 - rho kappa to 1 + rho kappa.
  constexpr double kRelative = 1e-5;
  int steps_down = 0;
  for (size_t i = 0; i < n; ++i) {
    SCOPED_TRACE("row " + std::to_string(i));
    double kappa = 0.0;
    for (size_t j = 0; j < n; ++j) kappa += double(matrix[i * stride + j]);
    const double area = areas[i];
    double change_scale = 0.0, cpu_change = 0.0;
    for (int c = 0; c < 3; ++c) {
      double gathered = 0.0;
      for (size_t j = 0; j < n; ++j) gathered += double(matrix[i * stride + j]) * b[c][j];
      const double rho = reflectance[i].s[c];
      const double cpu = double(emission[i].s[c]) + rho * gathered;
      ASSERT_NEAR(device_next[c][i], cpu, kRelative * cpu) << "channel " << c;
      const double step = cpu - b[c][i];
      const double size = std::abs(cpu) + std::abs(b[c][i]);
      ASSERT_NEAR(device_sums[i].s[c], area * step, kRelative * area * size)
          << "A step, channel " << c;
      steps_down += step < 0.0;
      cpu_change += std::abs(step);
      change_scale += size;
      const double gain = rho * kappa;
      ASSERT_NEAR(device_gains[i].s[c], gain, kRelative * gain) << "gain, channel " << c;
      ASSERT_NEAR(device_escapes[i].s[c], area * (1.0 - gain), kRelative * area * (1.0 + gain))
          << "escape, channel " << c;
    }
    ASSERT_NEAR(device_sums[i].s[3], area * cpu_change, kRelative * area * change_scale)
        << "A |step|";
    ASSERT_TRUE(same_bits(device_gains[i].s[3], 0.0f)) << "the gains' fourth lane";
    ASSERT_TRUE(same_bits(device_escapes[i].s[3], areas[i])) << "the escapes' area";
  }
  EXPECT_TRUE(steps_down > 0 && steps_down < static_cast<int>(3 * n)) << "steps of both signs";
  for (size_t i = n; i < stride; ++i) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_TRUE(std::isnan(device_next[c][i])) << "padding " << i << " of B was written";
    }
    for (const auto* written : {&device_sums, &device_gains, &device_escapes}) {
      EXPECT_TRUE(same_bits((*written)[i].s[0], kPoison)) << "padding row " << i << "'s sums";
    }
  }

  // jacobi_ambient on B' (past the rows zero, as the solver keeps the padding, with gains there
  // that must not be added; room for the whole launch): B' + scale * gain, one float product and
  // sum per channel, at least 0.
  BoundKernel<JacobiAmbient> ambient(program);
  const cl_float4 scale = {{-12.0f, 1.5f, 0.0f, 123.0f}};
  const size_t launched = round_up(n, kGroupSize);
  std::vector<cl_float4> gains_and_past(device_gains.begin(), device_gains.begin() + n);
  gains_and_past.resize(launched, cl_float4{{1.0f, 1.0f, 1.0f, 1.0f}});
  const DeviceBuffer<cl_float4> ambient_gains(upload(runtime, gains_and_past));
  DeviceBuffer<cl_float> stepped[3];
  for (int c = 0; c < 3; ++c) {
    std::vector<float> channel(device_next[c].begin(), device_next[c].begin() + n);
    channel.resize(launched, 0.0f);
    stepped[c] = DeviceBuffer<cl_float>(upload(runtime, channel));
  }
  ambient.set<JacobiAmbient::n>(static_cast<cl_int>(n))
      .set<JacobiAmbient::scale>(scale)
      .set<JacobiAmbient::gains>(ambient_gains)
      .set<JacobiAmbient::red>(stepped[0])
      .set<JacobiAmbient::green>(stepped[1])
      .set<JacobiAmbient::blue>(stepped[2])
      .launch(runtime, launched);
  int floored = 0;
  for (int c = 0; c < 3; ++c) {
    const std::vector<float> after = download<float>(runtime, stepped[c], launched);
    for (size_t i = 0; i < n; ++i) {
      const double step = double(scale.s[c]) * device_gains[i].s[c];
      floored += device_next[c][i] + step < 0.0;
      ASSERT_NEAR(after[i], std::max(device_next[c][i] + step, 0.0),
                  1e-6 * (std::abs(device_next[c][i]) + std::abs(step)))
          << "row " << i << ", channel " << c << " after the ambient step";
      if (scale.s[c] == 0.0f) {
        ASSERT_TRUE(same_bits(after[i], device_next[c][i])) << "row " << i << ", no step";
      }
    }
    for (size_t i = n; i < launched; ++i) {
      EXPECT_TRUE(same_bits(after[i], 0.0f)) << "past the rows: " << i << " of channel " << c;
    }
  }
  EXPECT_GT(floored, 0) << "no row reached the floor";
}

// ---------------------------------------------------------------------------------------------
// reduce_sum

// The solver's DeviceSum: one reduce_sum launch per level until one value is left.
float device_sum(ClRuntime& runtime, BoundKernel<ReduceSum>& kernel,
                 const DeviceBuffer<cl_float>& values, size_t count,
                 DeviceBuffer<cl_float> (&scratch)[2]) {
  const DeviceBuffer<cl_float>* input = &values;
  int target = 0;
  do {
    const size_t groups = std::max<size_t>(1, (count + 2 * kGroupSize - 1) / (2 * kGroupSize));
    kernel.set<ReduceSum::count>(static_cast<cl_int>(count))
        .set<ReduceSum::values>(*input)
        .set<ReduceSum::group_sums>(scratch[target])
        .launch(runtime, groups * kGroupSize);
    input = &scratch[target];
    target ^= 1;
    count = groups;
  } while (count > 1);
  return download<float>(runtime, *input, 1)[0];
}

// reduce.cl's tree of float additions, on the host. OpenCL rounds float addition correctly
// and the kernel is built without fast-math, so every device must give these bits.
float tree_sum(std::vector<float> values) {
  do {
    const size_t groups =
        std::max<size_t>(1, (values.size() + 2 * kGroupSize - 1) / (2 * kGroupSize));
    std::vector<float> sums(groups);
    for (size_t g = 0; g < groups; ++g) {
      float partial[kGroupSize];
      for (size_t l = 0; l < kGroupSize; ++l) {
        const size_t first = g * 2 * kGroupSize + l;
        const float a = first < values.size() ? values[first] : 0.0f;
        const float b = first + kGroupSize < values.size() ? values[first + kGroupSize] : 0.0f;
        partial[l] = a + b;
      }
      for (size_t span = kGroupSize / 2; span > 0; span >>= 1) {
        for (size_t l = 0; l < span; ++l) partial[l] += partial[l + span];
      }
      sums[g] = partial[0];
    }
    values = std::move(sums);
  } while (values.size() > 1);
  return values[0];
}

using OpenClReduceSum = OpenClTest;

TEST_F(OpenClReduceSum, MatchesTheDoubleSumAndRepeatsBitForBit) {
  ClRuntime& runtime = shared_runtime();
  BoundKernel<ReduceSum> kernel(build_program(runtime, "reduce.cl"));
  Random random(4242);
  for (const size_t count : {1, 255, 256, 257, 511, 512, 513, 100000}) {
    // Positive, as the sums of the solver are, over 16 binary orders of magnitude.
    std::vector<float> values(count);
    double cpu = 0.0;
    for (float& v : values) {
      v = static_cast<float>(random.uniform(0.001, 1.0) * std::exp2(random.uniform(-8, 8)));
      cpu += v;
    }
    const DeviceBuffer<cl_float> input(upload(runtime, values));
    const size_t groups = std::max<size_t>(1, (count + 2 * kGroupSize - 1) / (2 * kGroupSize));
    float sums[2];
    for (float& sum : sums) {
      DeviceBuffer<cl_float> scratch[2];
      for (DeviceBuffer<cl_float>& s : scratch) {
        s = DeviceBuffer<cl_float>(poisoned(runtime, groups, kPoison));
      }
      sum = device_sum(runtime, kernel, input, count, scratch);
    }
    EXPECT_NEAR(sums[0], cpu, 1e-5 * cpu) << count << " values";
    EXPECT_TRUE(same_bits(sums[0], sums[1]))
        << count << " values: " << sums[0] << " then " << sums[1];
    const float host_tree = tree_sum(values);
    EXPECT_TRUE(same_bits(sums[0], host_tree))
        << count << " values: device " << sums[0] << ", the same tree on the host " << host_tree;
  }
}

// DeviceSum itself, of floats (reduce_sum) and of float4s (reduce_sum4, the Jacobi sweep's
// sums): each lane of float4 values summed by its own tree, so the bits tree_sum gives that
// lane's values, the same on a second call, within 1e-5 of the double sum of the values' sizes
// (one lane of either sign, as the sweep's steps are; one of ones, whose sum is the count
// exactly). Made for one value, each sums many (its scratch grows, up to three levels).
TEST_F(OpenClReduceSum, DeviceSumAddsEachOfFourLanesByTheSameTree) {
  ClRuntime& runtime = shared_runtime();
  DeviceSum<cl_float> one_lane(runtime, 1);
  DeviceSum<cl_float4> four_lanes(runtime, 1);
  Random random(4343);
  for (const size_t count : {1, 255, 256, 257, 511, 512, 513, 100000, 300000}) {
    SCOPED_TRACE(std::to_string(count) + " values");
    std::vector<cl_float4> values(count);
    std::vector<float> lanes[4];
    double cpu[4] = {}, sizes[4] = {};
    for (cl_float4& v : values) {
      v.s[0] = static_cast<float>(random.uniform(0.001, 1.0) * std::exp2(random.uniform(-8, 8)));
      v.s[1] = static_cast<float>(random.uniform(-1.0, 1.0));
      v.s[2] = static_cast<float>(random.uniform(0.0, 100.0));
      v.s[3] = 1.0f;
      for (int k = 0; k < 4; ++k) {
        lanes[k].push_back(v.s[k]);
        cpu[k] += v.s[k];
        sizes[k] += std::abs(v.s[k]);
      }
    }
    const DeviceBuffer<cl_float4> input(upload(runtime, values));
    const std::array<double, 4> sums = four_lanes(input, count);
    const std::array<double, 4> again = four_lanes(input, count);
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(sums[k], cpu[k], 1e-5 * sizes[k]) << "lane " << k;
      EXPECT_TRUE(same_bits(float(sums[k]), float(again[k]))) << "lane " << k << " repeated";
      EXPECT_TRUE(same_bits(float(sums[k]), tree_sum(lanes[k])))
          << "lane " << k << ": device " << sums[k] << ", the tree on the host "
          << tree_sum(lanes[k]);
    }
    EXPECT_EQ(sums[3], double(count));
    const DeviceBuffer<cl_float> first_lane(upload(runtime, lanes[0]));
    EXPECT_TRUE(same_bits(float(one_lane(first_lane, count)), tree_sum(lanes[0])));
  }
}

// ---------------------------------------------------------------------------------------------
// select_in_groups + select_shooter

// The CPU's choice: the largest A (r + g + b), the lowest index among equals.
int cpu_shooter(const std::vector<cl_float4>& unshot, const std::vector<float>& areas) {
  int best = 0;
  double best_power = -1.0;
  for (size_t i = 0; i < unshot.size(); ++i) {
    const cl_float4& u = unshot[i];
    const double power = double(areas[i]) * (double(u.s[0]) + double(u.s[1]) + double(u.s[2]));
    if (power > best_power) {
      best_power = power;
      best = static_cast<int>(i);
    }
  }
  return best;
}

using OpenClSelectShooter = OpenClTest;

TEST_F(OpenClSelectShooter, PicksTheLargestUnshotPowerAndMovesItToShot) {
  ClRuntime& runtime = shared_runtime();
  const cl::Program program = build_program(runtime, "progressive.cl");
  BoundKernel<SelectInGroups> select_groups(program);
  BoundKernel<SelectShooter> select(program);
  struct Tie {
    int low, high;
    float power_scale;
  };
  struct SelectCase {
    size_t n;
    std::vector<Tie> ties;
    int shot_before;  // has_shot is 1 here from the start
  };
  // With 70000 elements the 256 groups of 256 work-items stride over the array: 65541 is
  // work-item 5 of group 0 and 300 is in group 1, so the tie crosses groups against the index
  // order; 7 and 65543 are both work-item 7's.
  const SelectCase cases[] = {{1000, {{300, 301, 4.0f}, {5, 999, 3.0f}}, 301},
                              {70000, {{300, 65541, 4.0f}, {7, 65543, 3.0f}}, 65541}};
  Random random(99);
  for (const SelectCase& c : cases) {
    const size_t n = c.n;
    const size_t groups = std::min<size_t>(kGroupSize, (n + kGroupSize - 1) / kGroupSize);
    std::vector<cl_float4> unshot(n);
    std::vector<float> areas(n);
    for (size_t i = 0; i < n; ++i) {
      unshot[i] =
          float4_of({random.uniform(), random.uniform(), random.uniform()}, random.uniform());
      areas[i] = static_cast<float>(random.uniform(0.5, 1.5));
    }
    // Random powers are below 4.5; the ties are above, so they are picked first.
    for (const Tie& tie : c.ties) {
      for (const int i : {tie.low, tie.high}) {
        unshot[i] = {{tie.power_scale, tie.power_scale, tie.power_scale, 0.0f}};
        areas[i] = 1.25f;
      }
    }
    std::vector<cl_int> has_shot(n, 0);
    has_shot[c.shot_before] = 1;
    const DeviceBuffer<cl_float4> unshot_buffer(upload(runtime, unshot));
    const DeviceBuffer<cl_int> has_shot_buffer(upload(runtime, has_shot));
    const DeviceBuffer<cl_float> areas_buffer(upload(runtime, areas));
    const DeviceBuffer<cl_float> group_power(runtime, groups, "group powers");
    const DeviceBuffer<cl_int> group_index(runtime, groups, "group indices");
    const DeviceBuffer<cl_int> shooter(runtime, 2, "shooter");
    const DeviceBuffer<cl_float4> shot(runtime, 1, "shot");
    select_groups.set<SelectInGroups::n>(static_cast<cl_int>(n))
        .set<SelectInGroups::unshot>(unshot_buffer)
        .set<SelectInGroups::areas>(areas_buffer)
        .set<SelectInGroups::group_power>(group_power)
        .set<SelectInGroups::group_index>(group_index);
    select.set<SelectShooter::groups>(static_cast<cl_int>(groups))
        .set<SelectShooter::group_power>(group_power)
        .set<SelectShooter::group_index>(group_index)
        .set<SelectShooter::unshot>(unshot_buffer)
        .set<SelectShooter::shooter>(shooter)
        .set<SelectShooter::shot>(shot)
        .set<SelectShooter::has_shot>(has_shot_buffer);
    const std::vector<int> expected_order = {c.ties[0].low, c.ties[0].high, c.ties[1].low,
                                             c.ties[1].high};
    for (size_t round = 0; round < expected_order.size() + 2; ++round) {
      const std::string what = std::to_string(n) + " elements, round " + std::to_string(round);
      const int expected = cpu_shooter(unshot, areas);
      if (round < expected_order.size()) {
        ASSERT_EQ(expected, expected_order[round]) << what;
      }
      CL_CHECK(runtime.queue().enqueueFillBuffer(group_power, kPoison, 0, groups * sizeof(float)));
      CL_CHECK(
          runtime.queue().enqueueFillBuffer(group_index, kIntPoison, 0, groups * sizeof(cl_int)));
      CL_CHECK(runtime.queue().enqueueFillBuffer(shooter, kIntPoison, 0, 2 * sizeof(cl_int)));
      CL_CHECK(runtime.queue().enqueueFillBuffer(shot, kPoison, 0, sizeof(cl_float4)));
      select_groups.launch(runtime, groups * kGroupSize);
      select.launch(runtime, kGroupSize);
      const std::vector<cl_int> chosen = download<cl_int>(runtime, shooter, 2);
      const cl_float4 device_shot = download<cl_float4>(runtime, shot, 1)[0];
      const std::vector<cl_float4> device_unshot = download<cl_float4>(runtime, unshot_buffer, n);
      const std::vector<cl_int> device_has_shot = download<cl_int>(runtime, has_shot_buffer, n);
      ASSERT_EQ(chosen[0], expected) << what;
      EXPECT_EQ(chosen[1], has_shot[expected] ? 0 : 1) << what << ": shooter[1], first shot";
      has_shot[expected] = 1;
      const cl_float4 old = unshot[expected];
      unshot[expected] = {{0.0f, 0.0f, 0.0f, 0.0f}};
      for (int k = 0; k < 4; ++k) {
        EXPECT_TRUE(same_bits(device_shot.s[k], old.s[k]))
            << what << ": shot[" << k << "] " << device_shot.s[k] << ", unshot was " << old.s[k];
      }
      for (size_t i = 0; i < n; ++i) {
        ASSERT_EQ(device_has_shot[i], has_shot[i]) << what << ", has_shot of " << i;
        for (int k = 0; k < 4; ++k) {
          ASSERT_TRUE(same_bits(device_unshot[i].s[k], unshot[i].s[k]))
              << what << ", unshot[" << i << "][" << k << "]: device " << device_unshot[i].s[k]
              << ", expected " << unshot[i].s[k];
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// shoot and unshot_power

using OpenClShoot = OpenClTest;

// Half an ulp of x: the most a float addition that gives x loses.
double half_ulp(float x) {
  return 0.5 * (double(std::nextafter(std::abs(x), std::numeric_limits<float>::infinity())) -
                double(std::abs(x)));
}

// Four shots from random senders into random B (large against what a shot adds, as in a bright
// room), the compensation of earlier additions (up to half an ulp of B, either sign) and unshot
// radiosity: every receiver gets rho K times the shot, K the CPU's coupling (or what one ray more
// or less visible gives), in B and in the unshot radiosity, each channel with the same factor.
// B is summed with Kahan's compensation: B - lost grows by the shot within float rounding of the
// shot alone (1e-6 of it, where B itself rounds to 1e-7 of B), and what is lost stays within
// half an ulp of the new B. Links are counted on a shooter's first shot only.
TEST_F(OpenClShoot, ReceiversGatherTheShotAsOnTheCpu) {
  const RandomWorld world(555, 10, 0.25);
  constexpr int kRays = 16;
  const ElementVisibility visibility(world.mesh, *world.bvh, kRays);
  ClRuntime& runtime = shared_runtime();
  BoundKernel<Shoot> shoot(build_program(runtime, "progressive.cl"));
  Random random(2718);
  for (const FormFactorSettings form_factor : {FormFactorSettings{FormFactorKind::analytic, 1},
                                               FormFactorSettings{FormFactorKind::disk, 3}}) {
    const RadiosityProblem problem(world.scene, world.mesh, form_factor, &visibility);
    const size_t n = problem.size();
    const DeviceScene device_scene(runtime, problem, world.bvh.get());
    std::vector<cl_float4> radiosity(n), lost(n), unshot(n);
    for (size_t i = 0; i < n; ++i) {
      radiosity[i] =
          float4_of({random.uniform(0.5, 2), random.uniform(0.5, 2), random.uniform(0.5, 2)});
      lost[i] = float4_of(glm::dvec3(0.0));
      for (int k = 0; k < 3; ++k) {
        lost[i].s[k] = static_cast<float>(random.uniform(-1, 1) * half_ulp(radiosity[i].s[k]));
      }
      unshot[i] =
          float4_of({random.uniform(0, 0.05), random.uniform(0, 0.05), random.uniform(0, 0.05)});
    }
    const DeviceBuffer<cl_float4> radiosity_buffer(upload(runtime, radiosity));
    const DeviceBuffer<cl_float4> lost_buffer(upload(runtime, lost));
    const DeviceBuffer<cl_float4> unshot_buffer(upload(runtime, unshot));
    const DeviceBuffer<cl_uint> links(upload(runtime, std::vector<cl_uint>{17}));
    const DeviceBuffer<cl_int> shooter(runtime, 2, "shooter");
    const DeviceBuffer<cl_float4> shot(runtime, 1, "shot");
    // What B sums (B - lost, exact in double) and the unshot radiosity, in double.
    const auto summed = [n](const std::vector<cl_float4>& values,
                            const std::vector<cl_float4>* lost) {
      std::vector<std::array<double, 4>> out(n);
      for (size_t i = 0; i < n; ++i) {
        for (int k = 0; k < 4; ++k)
          out[i][k] = double(values[i].s[k]) - (lost ? (*lost)[i].s[k] : 0.0);
      }
      return out;
    };
    cl_uint link_count = 17;
    long long receivers = 0, compensated = 0;
    for (int round = 0; round < 4; ++round) {
      const int sender = static_cast<int>(random.below(n));
      const int first_shot = round % 2 == 0;
      const cl_float4 shot_value =
          float4_of({random.uniform(1, 5), random.uniform(1, 5), random.uniform(1, 5)});
      const std::string what =
          std::string(to_string(form_factor.kind)) + ", shooter " + std::to_string(sender);
      CL_CHECK(runtime.queue().enqueueWriteBuffer(shooter, CL_TRUE, 0, 2 * sizeof(cl_int),
                                                  std::vector<cl_int>{sender, first_shot}.data()));
      CL_CHECK(
          runtime.queue().enqueueWriteBuffer(shot, CL_TRUE, 0, sizeof shot_value, &shot_value));
      shoot.set<Shoot::n>(cl_int(n))
          .set<Shoot::form_factor_kind>(cl_int(form_factor.kind))
          .set<Shoot::receiver_samples>(cl_int(form_factor.receiver_samples))
          .set<Shoot::rays>(cl_int(kRays))
          .set<Shoot::shooter>(shooter)
          .set<Shoot::shot>(shot)
          .set<Shoot::radiosity>(radiosity_buffer)
          .set<Shoot::radiosity_lost>(lost_buffer)
          .set<Shoot::unshot>(unshot_buffer)
          .set<Shoot::links>(links)
          .set_from(device_scene)
          .set_from(device_scene.bvh);
      shoot.launch(runtime, (n + kShootGroupSize - 1) / kShootGroupSize * kShootGroupSize,
                   kShootGroupSize);
      const std::vector<cl_float4> new_radiosity =
          download<cl_float4>(runtime, radiosity_buffer, n);
      const std::vector<cl_float4> new_lost = download<cl_float4>(runtime, lost_buffer, n);
      const std::vector<cl_float4> new_unshot = download<cl_float4>(runtime, unshot_buffer, n);
      const cl_uint new_links = download<cl_uint>(runtime, links, 1)[0];
      const auto sums_before = summed(radiosity, &lost),
                 sums_after = summed(new_radiosity, &new_lost);
      const auto unshot_before = summed(unshot, nullptr),
                 unshot_after = summed(new_unshot, nullptr);
      long long cpu_links = 0, flips = 0, device_links = 0;
      for (size_t j = 0; j < n; ++j) {
        const double cpu = problem.coupling(j, sender);
        const double unoccluded =
            full_matrix_form_factor(world.mesh, j, sender, form_factor, problem.near_scale[j]);
        const double fraction =
            unoccluded > 0.0 ? visibility.between(static_cast<int>(j), sender) : 1.0;
        cpu_links += cpu > 0.0;
        // Anything written means K > 0 (the kernel returns before writing otherwise).
        const bool received = !same_bits4(new_unshot[j], unshot[j]) ||
                              !same_bits4(new_radiosity[j], radiosity[j]) ||
                              !same_bits4(new_lost[j], lost[j]);
        bool visibility_differs = false;
        for (const auto& [before, after, name, compensated_sum] :
             {std::make_tuple(&sums_before, &sums_after, "radiosity", true),
              std::make_tuple(&unshot_before, &unshot_after, "unshot", false)}) {
          // The factor the device used, from the largest channel of what it added.
          int c = 0;
          for (int k = 1; k < 3; ++k) {
            const double weight_k = problem.reflectance[j][k] * shot_value.s[k];
            if (weight_k > problem.reflectance[j][c] * shot_value.s[c]) c = k;
          }
          const double weight = problem.reflectance[j][c] * shot_value.s[c];
          const double device_factor = ((*after)[j][c] - (*before)[j][c]) / weight;
          const FactorComparison comparison =
              compare_factor(device_factor, cpu, unoccluded, fraction, kRays);
          ASSERT_NE(comparison.match, FactorMatch::wrong)
              << what << ", receiver " << j << ", " << name << ": device factor " << device_factor
              << ", cpu " << cpu;
          visibility_differs |= comparison.match == FactorMatch::visibility_differs;
          for (int k = 0; k < 3; ++k) {
            // Every channel gets the same factor: rho_k K shot_k added.
            const double added = device_factor * problem.reflectance[j][k] * shot_value.s[k];
            const double expected = (*before)[j][k] + added;
            const double tolerance = compensated_sum ? 1e-6 * std::abs(added) + 1e-12
                                                     : 1e-6 * (std::abs(expected) + 1e-3);
            ASSERT_NEAR((*after)[j][k], expected, tolerance)
                << what << ", receiver " << j << ", " << name << " channel " << k;
          }
          EXPECT_EQ((*after)[j][3], (*before)[j][3]) << "w of " << name;
        }
        if (received) {
          for (int k = 0; k < 3; ++k) {
            ASSERT_LE(std::abs(new_lost[j].s[k]), half_ulp(new_radiosity[j].s[k]))
                << what << ", receiver " << j << ": lost " << new_lost[j].s[k] << " of B "
                << new_radiosity[j].s[k] << ", channel " << k;
            compensated += new_lost[j].s[k] != 0.0f;
          }
        }
        device_links += received;
        flips += visibility_differs;
      }
      receivers += cpu_links;
      const cl_uint added = new_links - link_count;
      if (first_shot) {
        EXPECT_LE(std::abs(static_cast<long long>(added) - cpu_links), flips)
            << what << ": links added " << added << ", cpu " << cpu_links;
        EXPECT_GE(added, device_links) << what << ": links added against receivers that changed";
      } else {
        EXPECT_EQ(added, 0u) << what << ": a repeated shooter counted links";
      }
      link_count = new_links;
      radiosity = new_radiosity;
      lost = new_lost;
      unshot = new_unshot;
    }
    EXPECT_GT(receivers, static_cast<long long>(n / 4)) << "too few receivers to test";
    EXPECT_GT(compensated, receivers) << "additions that lost something, kept";
  }
}

TEST_F(OpenClShoot, UnshotPowerIsAreaTimesChannelSum) {
  ClRuntime& runtime = shared_runtime();
  BoundKernel<UnshotPower> weigh(build_program(runtime, "progressive.cl"));
  constexpr size_t n = 1000;  // not a multiple of the group size: the tail must stay untouched
  const size_t launched = (n + kGroupSize - 1) / kGroupSize * kGroupSize;
  Random random(161803);
  std::vector<cl_float4> unshot(launched);
  std::vector<float> areas(launched);
  for (size_t i = 0; i < launched; ++i) {
    unshot[i] = float4_of({random.uniform(0, 3), random.uniform(0, 3), random.uniform(0, 3)},
                          random.uniform(0, 100));
    areas[i] = static_cast<float>(random.uniform(0.01, 2.0));
  }
  const DeviceBuffer<cl_float> power(poisoned(runtime, launched, kPoison));
  const DeviceBuffer<cl_float4> unshot_buffer(upload(runtime, unshot));
  const DeviceBuffer<cl_float> areas_buffer(upload(runtime, areas));
  weigh.set<UnshotPower::n>(static_cast<cl_int>(n))
      .set<UnshotPower::unshot>(unshot_buffer)
      .set<UnshotPower::areas>(areas_buffer)
      .set<UnshotPower::power>(power)
      .launch(runtime, launched);
  const std::vector<float> device = download<float>(runtime, power, launched);
  for (size_t i = 0; i < launched; ++i) {
    if (i >= n) {
      ASSERT_TRUE(std::isnan(device[i])) << "entry " << i << " past n was written";
      continue;
    }
    const double cpu = double(areas[i]) *
                       (double(unshot[i].s[0]) + double(unshot[i].s[1]) + double(unshot[i].s[2]));
    ASSERT_NEAR(device[i], cpu, 1e-6 * cpu) << "element " << i;
  }
}

// ---------------------------------------------------------------------------------------------
// Whole solves: the OpenCL backend against the CPU backend.

Scene scene_file(const std::string& name) {
  return load_obj(std::string(RADIOSITY_SCENES_DIR) + "/" + name);
}

struct SolveCase {
  const char* file;
  double max_edge;
};
const SolveCase kSolveCases[] = {
    {"thesis-box.obj", 0.2}, {"occluder.obj", 0.5}, {"cornell-box.obj", 100.0}};

SolveSettings solve_settings(Method method, Backend backend, double tolerance) {
  SolveSettings settings;
  settings.method = method;
  settings.backend = backend;
  settings.tolerance = tolerance;
  settings.visibility_rays = 16;
  // The device computes the row of every element, and so does the CPU with its skips off: both
  // count the same links (tests/test_skipped_effects.cpp: the skips keep B).
  if (backend == Backend::cpu) settings.skip_unneeded_effects = false;
  return settings;
}

struct RadiosityDifference {
  double max = 0.0, mean = 0.0;
  size_t worst = 0;
  int compared = 0;
};

// Relative difference per channel where the reference is above 1e-3 of its brightest value.
RadiosityDifference difference(const std::vector<glm::dvec3>& actual,
                               const std::vector<glm::dvec3>& reference) {
  double brightest = 0.0;
  for (const glm::dvec3& b : reference) brightest = std::max({brightest, b.x, b.y, b.z});
  RadiosityDifference d;
  double sum = 0.0;
  for (size_t i = 0; i < reference.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      if (reference[i][c] <= 1e-3 * brightest) continue;
      const double relative = std::abs(actual[i][c] - reference[i][c]) / reference[i][c];
      sum += relative;
      ++d.compared;
      if (relative > d.max) {
        d.max = relative;
        d.worst = i;
      }
    }
  }
  d.mean = d.compared > 0 ? sum / d.compared : 0.0;
  return d;
}

using OpenClSolve = OpenClTest;

TEST_F(OpenClSolve, JacobiMatchesTheCpuBackend) {
  for (const SolveCase& c : kSolveCases) {
    const Scene scene = scene_file(c.file);
    const Mesh mesh = build_mesh(scene, c.max_edge);
    ASSERT_GE(mesh.elements.size(), 100u) << c.file;
    ASSERT_LE(mesh.elements.size(), 300u) << c.file;
    const Solution cpu = solve(scene, mesh, solve_settings(Method::jacobi, Backend::cpu, 1e-6));
    const Solution device = solve(
        scene, mesh, solve_settings(Method::jacobi, Backend::opencl, 1e-6), &shared_runtime());
    ASSERT_TRUE(cpu.converged) << c.file;
    EXPECT_TRUE(device.converged) << c.file;
    EXPECT_NEAR(device.iterations, cpu.iterations, 1) << c.file;
    EXPECT_NEAR(device.links, cpu.links, 4) << c.file << ": links (a few rays may graze)";
    ASSERT_EQ(device.radiosity.size(), cpu.radiosity.size());
    const RadiosityDifference d = difference(device.radiosity, cpu.radiosity);
    EXPECT_GT(d.compared, 0) << c.file;
    EXPECT_LE(d.max, 1e-4) << c.file << ": element " << d.worst << ", device "
                           << device.radiosity[d.worst].x << " " << device.radiosity[d.worst].y
                           << " " << device.radiosity[d.worst].z << ", cpu "
                           << cpu.radiosity[d.worst].x << " " << cpu.radiosity[d.worst].y << " "
                           << cpu.radiosity[d.worst].z;
  }
}

// Shooter order can differ where two unshot powers are equal in float but not in double, so
// the answers agree to the convergence tolerance rather than to float rounding.
TEST_F(OpenClSolve, ProgressiveMatchesTheCpuBackend) {
  // The device checks convergence every few shots, so it may shoot up to that many more.
  constexpr int kShotsPerCheck = 16;
  for (const SolveCase& c : kSolveCases) {
    const Scene scene = scene_file(c.file);
    const Mesh mesh = build_mesh(scene, c.max_edge);
    const Solution cpu =
        solve(scene, mesh, solve_settings(Method::progressive, Backend::cpu, 1e-5));
    const Solution device = solve(
        scene, mesh, solve_settings(Method::progressive, Backend::opencl, 1e-5), &shared_runtime());
    ASSERT_TRUE(cpu.converged) << c.file;
    EXPECT_TRUE(device.converged) << c.file;
    EXPECT_LE(device.residual, 1e-5) << c.file;
    EXPECT_NEAR(device.iterations, cpu.iterations, kShotsPerCheck) << c.file;
    EXPECT_NEAR(device.links, cpu.links, 4) << c.file << ": links (a few rays may graze)";
    const RadiosityDifference d = difference(device.radiosity, cpu.radiosity);
    EXPECT_GT(d.compared, 0) << c.file;
    EXPECT_LE(d.max, 2e-3) << c.file << ": element " << d.worst << ", device "
                           << device.radiosity[d.worst].x << ", cpu " << cpu.radiosity[d.worst].x;
    EXPECT_LE(d.mean, 2e-4) << c.file;
  }
}

// ---------------------------------------------------------------------------------------------
// Devices: listing and choosing.

std::string lowercase(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

std::string uppercase(std::string text) {
  for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return text;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The InputError message of `choose`, or "" (and a failure) when it throws none.
template <typename Choose>
std::string input_error_of(Choose choose) {
  try {
    choose();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

::testing::AssertionResult lists_every_device(const std::string& message,
                                              const std::vector<DeviceEntry>& devices) {
  for (const DeviceEntry& d : devices) {
    if (!contains(message, std::to_string(d.index) + ": " + d.description())) {
      return ::testing::AssertionFailure()
             << "'" << message << "' does not list " << d.index << ": " << d.description();
    }
  }
  return ::testing::AssertionSuccess();
}

using OpenClDevices = OpenClTest;

TEST_F(OpenClDevices, ListedInOrderWithNamesAndMemory) {
  const std::vector<DeviceEntry> devices = list_devices();
  ASSERT_FALSE(devices.empty());
  for (size_t i = 0; i < devices.size(); ++i) {
    EXPECT_EQ(devices[i].index, static_cast<int>(i));
    EXPECT_FALSE(devices[i].name.empty()) << i;
    EXPECT_FALSE(devices[i].platform_name.empty()) << i;
    EXPECT_TRUE(contains(devices[i].description(), devices[i].name)) << devices[i].description();
    EXPECT_TRUE(contains(devices[i].description(), devices[i].platform_name))
        << devices[i].description();
    EXPECT_GT(devices[i].global_memory, 0u) << i;
    EXPECT_GT(devices[i].max_allocation, 0u) << i;
    EXPECT_LE(devices[i].max_allocation, devices[i].global_memory) << i;
    EXPECT_GT(devices[i].compute_units, 0u) << i;
  }
}

TEST_F(OpenClDevices, ChosenByIndexOrCaseInsensitiveName) {
  const ScopedEnvironment no_device_variable(kDeviceEnvironmentVariable, std::nullopt);
  const std::vector<DeviceEntry> devices = list_devices();
  ASSERT_FALSE(devices.empty());
  EXPECT_EQ(choose_device("0").index, 0);
  EXPECT_EQ(choose_device(std::to_string(devices.size() - 1)).index,
            static_cast<int>(devices.size() - 1));
  // Without a selector: the first GPU, else the first device.
  const auto gpu =
      std::find_if(devices.begin(), devices.end(), [](const DeviceEntry& d) { return d.is_gpu; });
  EXPECT_EQ(choose_device("").index, gpu != devices.end() ? gpu->index : 0);
  for (const DeviceEntry& d : devices) {
    // A middle part of the device name in the other case, and the platform name in lower case.
    const std::string name_part = d.name.size() > 4 ? d.name.substr(1, d.name.size() - 2) : d.name;
    for (const std::string& selector : {uppercase(name_part), lowercase(d.platform_name)}) {
      const DeviceEntry chosen = choose_device(selector);
      // The first device that matches, which is this one or one listed before it.
      EXPECT_LE(chosen.index, d.index) << selector;
      EXPECT_TRUE(
          contains(lowercase(chosen.platform_name + " " + chosen.name), lowercase(selector)))
          << "'" << selector << "' chose " << chosen.description();
    }
  }
}

TEST_F(OpenClDevices, UnknownNameOrIndexThrowsAListOfTheDevices) {
  const ScopedEnvironment no_device_variable(kDeviceEnvironmentVariable, std::nullopt);
  const std::vector<DeviceEntry> devices = list_devices();
  const std::string unknown = input_error_of([] { choose_device("no-such-device-anywhere"); });
  EXPECT_TRUE(contains(unknown, "no-such-device-anywhere")) << unknown;
  EXPECT_TRUE(lists_every_device(unknown, devices));
  const std::string past_end = std::to_string(devices.size());
  const std::string out_of_range = input_error_of([&] { choose_device(past_end); });
  EXPECT_TRUE(contains(out_of_range, past_end)) << out_of_range;
  EXPECT_TRUE(lists_every_device(out_of_range, devices));
  const std::string huge = input_error_of([] { choose_device("99999999999999999999999"); });
  EXPECT_TRUE(lists_every_device(huge, devices));
}

TEST_F(OpenClDevices, EnvironmentVariableChoosesWhenNoSelectorIsGiven) {
  const std::vector<DeviceEntry> devices = list_devices();
  const int last = static_cast<int>(devices.size()) - 1;
  {
    const ScopedEnvironment variable(kDeviceEnvironmentVariable, std::to_string(last));
    EXPECT_EQ(choose_device("").index, last);
    EXPECT_EQ(choose_device("0").index, 0) << "a selector wins over " << kDeviceEnvironmentVariable;
  }
  {
    const ScopedEnvironment variable(kDeviceEnvironmentVariable, uppercase(devices[last].name));
    const DeviceEntry chosen = choose_device("");
    EXPECT_TRUE(contains(lowercase(chosen.platform_name + " " + chosen.name),
                         lowercase(devices[last].name)))
        << chosen.description();
  }
  {
    const ScopedEnvironment variable(kDeviceEnvironmentVariable, "no-such-device-anywhere");
    const std::string message = input_error_of([] { choose_device(""); });
    EXPECT_TRUE(contains(message, kDeviceEnvironmentVariable)) << message;
    EXPECT_TRUE(lists_every_device(message, devices));
  }
}

// ---------------------------------------------------------------------------------------------
// Device memory: refused with the numbers, or the matrix split into bands.

// A runtime on the default device that sees RADIOSITY_DEVICE_MEMORY_LIMIT=limit.
std::unique_ptr<ClRuntime> runtime_with_memory_limit(const std::string& limit) {
  const ScopedEnvironment variable(kMemoryLimitVariable, limit);
  return std::make_unique<ClRuntime>(choose_device(""));
}

// The number of MiB after `word` in `message` ("needs 3.7 MiB"), or -1.
double mebibytes_after(const std::string& message, const std::string& word) {
  const size_t at = message.find(word);
  if (at == std::string::npos) return -1.0;
  double value = -1.0;
  char unit[8] = {};
  if (std::sscanf(message.c_str() + at + word.size(), "%lf %7s", &value, unit) != 2) return -1.0;
  const std::string units(unit);
  if (units.rfind("GiB", 0) == 0) return value * 1024;
  return units.rfind("MiB", 0) == 0 ? value : -1.0;
}

using OpenClMemory = OpenClTest;

TEST_F(OpenClMemory, AMatrixLargerThanTheDeviceIsRefusedWithTheNumbers) {
  const Scene scene = scene_file("cornell-box.obj");
  const Mesh mesh = build_mesh(scene, default_max_edge(scene));
  const size_t n = mesh.elements.size();
  const double matrix_mebibytes = double(n) * padded_row_length(n) * sizeof(float) / (1 << 20);
  constexpr size_t kLimit = 1'500'000;
  ASSERT_GT(matrix_mebibytes, 2.0 * kLimit / (1 << 20)) << n << " elements";
  const std::unique_ptr<ClRuntime> runtime = runtime_with_memory_limit(std::to_string(kLimit));
  EXPECT_EQ(runtime->device().global_memory, kLimit);
  const std::string message = input_error_of([&] {
    solve(scene, mesh, solve_settings(Method::jacobi, Backend::opencl, 1e-4), runtime.get());
  });
  EXPECT_TRUE(contains(message, runtime->device().name)) << message;
  EXPECT_TRUE(contains(message, "has " + format_bytes(kLimit))) << message;
  EXPECT_GE(mebibytes_after(message, "needs "), matrix_mebibytes - 0.05) << message;
}

TEST_F(OpenClMemory, AMatrixInSeveralBandsGivesTheSameBits) {
  const Scene scene = scene_file("cornell-box.obj");
  const Mesh mesh = build_mesh(scene, 100.0);
  const size_t n = mesh.elements.size();
  constexpr size_t kBands = 3;
  const size_t band_bytes = padded_row_length(n) * sizeof(float) * ((n + kBands - 1) / kBands);
  const std::unique_ptr<ClRuntime> banded =
      runtime_with_memory_limit("100000000," + std::to_string(band_bytes));
  ASSERT_EQ(banded->device().max_allocation, band_bytes);
  const std::unique_ptr<ClRuntime> whole = std::make_unique<ClRuntime>(choose_device(""));
  ASSERT_GE(whole->device().max_allocation, n * padded_row_length(n) * sizeof(float));
  const SolveSettings settings = solve_settings(Method::jacobi, Backend::opencl, 1e-6);
  const Solution in_bands = solve(scene, mesh, settings, banded.get());
  const Solution in_one = solve(scene, mesh, settings, whole.get());
  const auto& totals = banded->profiler().totals();
  EXPECT_EQ(totals.at("formfactor_matrix").launches, static_cast<long long>(kBands));
  EXPECT_EQ(totals.at("jacobi_sweep").launches,
            static_cast<long long>(kBands) * in_bands.iterations);
  EXPECT_EQ(whole->profiler().totals().at("formfactor_matrix").launches, 1);
  EXPECT_EQ(in_bands.iterations, in_one.iterations);
  EXPECT_EQ(in_bands.links, in_one.links);
  EXPECT_TRUE(
      same_bits(static_cast<float>(in_bands.residual), static_cast<float>(in_one.residual)));
  ASSERT_EQ(in_bands.radiosity.size(), in_one.radiosity.size());
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(in_bands.radiosity[i][c], in_one.radiosity[i][c])
          << "element " << i << ", channel " << c;
    }
  }
}

TEST_F(OpenClMemory, TheCommandLineExitsWithTheMessageAndWritesNoReport) {
  const TemporaryDirectory scratch;
  ASSERT_FALSE(scratch.path().empty());
  const fs::path report = scratch.path() / "r.json";
  const ScopedEnvironment limit(kMemoryLimitVariable, "1000000");
  const test_run::Run run =
      test_run::run_radiosity({std::string(RADIOSITY_SCENES_DIR) + "/cornell-box.json", "--backend",
                               "opencl", "--report", report.string()},
                              scratch.path().string());
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_TRUE(contains(run.err, "error: ")) << run.err;
  EXPECT_GT(mebibytes_after(run.err, "needs "), 1.0) << run.err;
  EXPECT_TRUE(contains(run.err, "has " + format_bytes(1000000))) << run.err;
  EXPECT_FALSE(fs::exists(report)) << "a failed run wrote " << report;
}

// The kernel `name` of a program given as source text, built without options (as
// "<name>_test").
cl::Kernel kernel_from_source(ClRuntime& runtime, const std::string& name,
                              const std::string& source) {
  return make_kernel(runtime.build(name + "_test", source, ""), name.c_str());
}

// ---------------------------------------------------------------------------------------------
// A launch with an event, and a read on the read queue that waits for it.

using OpenClReadQueue = OpenClTest;

// Values a kernel computes slowly (a linear congruential step per round, per work-item), read
// on the read queue behind the event of the launch that writes them, profiled and not: the read
// sees every value (never the poison before them), and the launch is counted as a profiled
// kernel or in the host's totals.
TEST_F(OpenClReadQueue, AReadWaitingForALaunchEventSeesItsValues) {
  constexpr cl_uint kCount = 4096, kRounds = 20000;
  ClRuntime& runtime = shared_runtime();
  cl::Kernel kernel =
      kernel_from_source(runtime, "step_slowly",
                         "__kernel void step_slowly(__global uint* out, uint rounds) {\n"
                         "  uint v = get_global_id(0);\n"
                         "  for (uint r = 0; r < rounds; ++r) v = v * 1664525u + 1013904223u;\n"
                         "  out[get_global_id(0)] = v;\n"
                         "}\n");
  std::vector<cl_uint> expected(kCount);
  for (cl_uint i = 0; i < kCount; ++i) {
    cl_uint v = i;
    for (cl_uint r = 0; r < kRounds; ++r) v = v * 1664525u + 1013904223u;
    expected[i] = v;
  }
  for (const bool profiled : {true, false}) {
    SCOPED_TRACE(profiled ? "profiled" : "not profiled");
    runtime.set_profiling(profiled);
    runtime.profiler().reset();
    runtime.reset_host_totals();
    const cl::Buffer out = poisoned(runtime, kCount, cl_uint(0xDEADBEEF));
    CL_CHECK(runtime.queue().finish());
    kernel.setArg(0, out);
    kernel.setArg(1, kRounds);
    const std::vector<cl::Event> written = {
        runtime.launch_with_event(kernel, "step_slowly", cl::NDRange(kCount))};
    CL_CHECK(runtime.queue().flush());
    std::vector<cl_uint> read(kCount, 0);
    CL_CHECK(runtime.read_queue().enqueueReadBuffer(out, CL_TRUE, 0, kCount * sizeof(cl_uint),
                                                    read.data(), &written));
    EXPECT_EQ(read, expected);
    CL_CHECK(runtime.queue().finish());
    const auto& totals = runtime.profiler().totals();
    const auto& host = runtime.host_totals();
    EXPECT_EQ(totals.count("step_slowly"), profiled ? 1u : 0u);
    EXPECT_EQ(host.count("step_slowly"), profiled ? 0u : 1u);
  }
  runtime.set_profiling(true);
}

// ---------------------------------------------------------------------------------------------
// A kernel that keeps its arguments: it skips only the sets that change nothing.

using OpenClKeptArguments = OpenClTest;

// Launches of out[i] = in[i] * factor + offset[i] that set every argument each time, where from
// one launch to the next nothing changes, one buffer changes, the scalar changes, or a buffer is
// released and a new one made in its place (whose handle may be the old one's): each launch's
// output is the CPU's for the arguments it was given, never the one before's.
TEST_F(OpenClKeptArguments, EachLaunchUsesTheArgumentsItWasGiven) {
  constexpr size_t kCount = 1000;
  ClRuntime& runtime = shared_runtime();
  ArgumentKeepingKernel kernel(kernel_from_source(
      runtime, "scale_and_add",
      "__kernel void scale_and_add(__global const float* in, __global float* out,\n"
      "                            float factor, __global const float* offset) {\n"
      "  size_t i = get_global_id(0);\n"
      "  out[i] = in[i] * factor + offset[i];\n"
      "}\n"));
  std::mt19937 random(7);
  std::uniform_real_distribution<float> value(-4.0f, 4.0f);
  const auto fresh = [&] {
    std::vector<float> values(kCount);
    for (float& v : values) v = value(random);
    return values;
  };
  const std::vector<float> a = fresh(), b = fresh(), offset = fresh();
  const cl::Buffer in_a = upload(runtime, a), in_b = upload(runtime, b);
  cl::Buffer offsets = upload(runtime, offset);
  const auto run = [&](const cl::Buffer& in, const std::vector<float>& in_values, float factor,
                       const cl::Buffer& offset_buffer, const std::vector<float>& offset_values) {
    const cl::Buffer out = poisoned(runtime, kCount, -1.0e30f);
    CL_CHECK(kernel.setArg(0, in));
    CL_CHECK(kernel.setArg(1, out));
    CL_CHECK(kernel.setArg(2, factor));
    CL_CHECK(kernel.setArg(3, offset_buffer));
    runtime.launch(kernel, "scale_and_add", cl::NDRange(kCount));
    const std::vector<float> got = download<float>(runtime, out, kCount);
    for (size_t i = 0; i < kCount; ++i) {
      ASSERT_EQ(got[i], in_values[i] * factor + offset_values[i]) << "at " << i;
    }
  };
  {
    SCOPED_TRACE("first launch");
    run(in_a, a, 2.0f, offsets, offset);
  }
  {
    SCOPED_TRACE("the same arguments but a new output");
    run(in_a, a, 2.0f, offsets, offset);
  }
  {
    SCOPED_TRACE("another input");
    run(in_b, b, 2.0f, offsets, offset);
  }
  {
    SCOPED_TRACE("another factor");
    run(in_b, b, -0.5f, offsets, offset);
  }
  {
    SCOPED_TRACE("the offsets released and made again");
    const std::vector<float> other = fresh();
    offsets = cl::Buffer();
    offsets = upload(runtime, other);
    run(in_b, b, -0.5f, offsets, other);
  }
}

// ---------------------------------------------------------------------------------------------
// Program builds: failures with the log, and the binary cache on disk.

using OpenClProgramBuild = OpenClTest;

TEST_F(OpenClProgramBuild, AFailedBuildThrowsWithTheLogAndTheOptions) {
  const TemporaryDirectory kernels;
  ASSERT_FALSE(kernels.path().empty());
  std::ofstream(kernels.path() / "jacobi.cl")
      << "__kernel void jacobi_sweep(__global float* b) { b[0] = undeclared_in_broken_kernel; }\n";
  const ScopedEnvironment directory(kKernelDirectoryVariable, kernels.path().string());
  const std::string source = program_source("jacobi.cl");
  ASSERT_TRUE(contains(source, "undeclared_in_broken_kernel")) << "the folder was not read";
  std::string message;
  try {
    shared_runtime().build("jacobi", source, kGroupOptions);
    ADD_FAILURE() << "the broken program built";
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  EXPECT_TRUE(contains(message, "jacobi")) << message;
  EXPECT_TRUE(contains(message, kGroupOptions)) << message;
  EXPECT_TRUE(contains(message, "undeclared_in_broken_kernel")) << "no build log in: " << message;
  // A solve that needs the program fails the same way.
  const Scene scene = scene_file("thesis-box.obj");
  const Mesh mesh = build_mesh(scene, 0.25);
  try {
    solve(scene, mesh, solve_settings(Method::jacobi, Backend::opencl, 1e-4), &shared_runtime());
    ADD_FAILURE() << "the solve ran with a broken program";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), "undeclared_in_broken_kernel")) << e.what();
  }
}

std::map<std::string, fs::file_time_type> cache_files(const fs::path& directory) {
  std::map<std::string, fs::file_time_type> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(directory)) {
    files[entry.path().filename().string()] = entry.last_write_time();
  }
  return files;
}

void expect_same_bits(const Solution& actual, const Solution& expected, const std::string& what) {
  EXPECT_EQ(actual.iterations, expected.iterations) << what;
  ASSERT_EQ(actual.radiosity.size(), expected.radiosity.size()) << what;
  for (size_t i = 0; i < actual.radiosity.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(actual.radiosity[i][c], expected.radiosity[i][c]) << what << ", element " << i;
    }
  }
}

TEST_F(OpenClProgramBuild, BinariesAreCachedOnDiskAndReused) {
  const TemporaryDirectory cache;
  ASSERT_FALSE(cache.path().empty());
  const ScopedEnvironment variable(kProgramCacheVariable, cache.path().string());
  const Scene scene = scene_file("thesis-box.obj");
  const Mesh mesh = build_mesh(scene, 0.25);
  const SolveSettings settings = solve_settings(Method::jacobi, Backend::opencl, 1e-5);
  const Solution first =
      solve(scene, mesh, settings, std::make_unique<ClRuntime>(choose_device("")).get());

  std::map<std::string, fs::file_time_type> files = cache_files(cache.path());
  for (const char* program : {"formfactor_matrix-", "jacobi-", "reduce-"}) {
    const auto found = std::find_if(files.begin(), files.end(), [&](const auto& file) {
      return file.first.rfind(program, 0) == 0 && file.first.size() > 4 &&
             file.first.substr(file.first.size() - 4) == ".bin";
    });
    ASSERT_NE(found, files.end()) << "no " << program << "*.bin in " << cache.path();
    EXPECT_GT(fs::file_size(cache.path() / found->first), 0u) << found->first;
  }
  for (const auto& [name, time] : files) {
    EXPECT_FALSE(contains(name, ".partial")) << name << " left behind";
  }
  // Files dated a day back keep that date when they are read, not when they are rebuilt.
  const fs::file_time_type day_ago = fs::file_time_type::clock::now() - std::chrono::hours(24);
  for (auto& [name, time] : files) {
    fs::last_write_time(cache.path() / name, day_ago);
    time = fs::last_write_time(cache.path() / name);
  }
  const Solution cached =
      solve(scene, mesh, settings, std::make_unique<ClRuntime>(choose_device("")).get());
  expect_same_bits(cached, first, "from the cached binaries");
  EXPECT_EQ(cache_files(cache.path()), files) << "the cached binaries were rebuilt";

  // A damaged binary is rebuilt from source and replaced.
  const auto jacobi = std::find_if(files.begin(), files.end(), [](const auto& file) {
    return file.first.rfind("jacobi-", 0) == 0;
  });
  const fs::path damaged = cache.path() / jacobi->first;
  const std::string garbage = "not a program binary";
  std::ofstream(damaged, std::ios::binary | std::ios::trunc) << garbage;
  const Solution rebuilt =
      solve(scene, mesh, settings, std::make_unique<ClRuntime>(choose_device("")).get());
  expect_same_bits(rebuilt, first, "after rebuilding a damaged binary");
  EXPECT_NE(test_run::contents(damaged), garbage) << "the damaged binary was not replaced";
}

}  // namespace
}  // namespace radiosity
