// Tests of the device hierarchical-radiosity kernels one at a time (prefix sums, the oracle,
// splits, candidate links, the compaction of a refine round, gather, push/pull), each against a
// double CPU reference on random inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <glm/geometric.hpp>
#include <numeric>
#include <ostream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "mesh/hierarchy.h"
#include "mesh/hierarchy_geometry.h"
#include "opencl_test_support.h"
#include "scene/scene.h"
#include "scene/scene_file.h"
#include "solve/cpu/hierarchical.h"
#include "solve/hierarchical_link.h"
#include "solve/opencl/device_bvh.h"
#include "solve/opencl/device_scan.h"
#include "solve/opencl/kernel_setup.h"
#include "visibility/bvh.h"
#include "visibility/sampling.h"

namespace radiosity {
namespace {

using namespace test_support;

constexpr double kPi = 3.14159265358979323846;
constexpr cl_uint kUintPoison = 0xDEADBEEFu;
constexpr cl_uchar kBytePoison = 0xAB;
// Where the level sizes start in a refine round's counts (ROUND_LEVELS_AT of the kernels).
constexpr int kRoundLevelsAt = 4;
// The levels they count (LEVEL_COUNT of the kernels, by default), after which the second pair
// of a round's counters lies.
constexpr int kLevelCount = 16;

// Sets the arguments in order and launches over `count` work-items in groups of kGroupSize, as
// hierarchical_opencl.cpp does.
template <typename... Args>
void launch(cl::Kernel& kernel, size_t count, const Args&... args) {
  set_args(kernel, 0, args...);
  shared_runtime().launch(kernel, "test",
                          cl::NDRange(round_up(std::max<size_t>(count, 1), kGroupSize)),
                          cl::NDRange(kGroupSize));
}

glm::dvec3 dvec3_of(const cl_float4& v) { return glm::dvec3(v.s[0], v.s[1], v.s[2]); }

cl_float4 poison4() { return {{kPoison, kPoison, kPoison, kPoison}}; }

uint32_t bits_of(float f) {
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  return bits;
}

bool same_bits4(const cl_float4& a, const cl_float4& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// ---------------------------------------------------------------------------------------------
// Inputs: random planar polygons and random quadtrees over them.

constexpr int kGreyMaterial = 0, kRedMaterial = 1, kLightMaterial = 2, kOccluderMaterial = 3;

// A convex planar polygon with a random normal: corners on an ellipse at increasing angles, so
// counter-clockwise about the normal.
Polygon random_polygon(Random& random, const glm::dvec3& center, int corner_count, double radius,
                       int material) {
  const glm::dvec3 normal = random.direction();
  const glm::dvec3 helper = std::abs(normal.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 tangent = glm::normalize(glm::cross(normal, helper));
  const glm::dvec3 bitangent = glm::cross(normal, tangent);
  const double axis_a = radius, axis_b = radius * random.uniform(0.55, 1.0);
  const double start = random.uniform(0, 2 * kPi);
  const double step = 2 * kPi / corner_count;
  Polygon polygon;
  polygon.material = material;
  for (int k = 0; k < corner_count; ++k) {
    const double angle = start + step * (k + random.uniform(-0.3, 0.3));
    polygon.vertices.push_back(center + axis_a * std::cos(angle) * tangent +
                               axis_b * std::sin(angle) * bitangent);
  }
  return polygon;
}

// Triangles and quads, one per cell of a 3 x 3 x 3 grid of unit cells around the origin (so
// none intersect and every coordinate is below 1.5 in magnitude), the cells of the centre cross
// holding seven large quads that hide many pairs partly.
Scene grid_scene(uint32_t seed) {
  Random random(seed);
  Scene scene;
  scene.source = "grid scene " + std::to_string(seed);
  scene.materials = {Material{"grey", glm::dvec3(0.5), glm::dvec3(0.0)},
                     Material{"red", glm::dvec3(0.8, 0.3, 0.2), glm::dvec3(0.0)},
                     Material{"light", glm::dvec3(0.3), glm::dvec3(5.0, 4.0, 3.0)},
                     Material{"occluder", glm::dvec3(0.2), glm::dvec3(0.0)}};
  int p = 0;
  for (int x = -1; x <= 1; ++x) {
    for (int y = -1; y <= 1; ++y) {
      for (int z = -1; z <= 1; ++z) {
        const glm::dvec3 cell(x, y, z);
        if (std::abs(x) + std::abs(y) + std::abs(z) <= 1) {
          scene.polygons.push_back(random_polygon(random, cell, 4, 0.45, kOccluderMaterial));
          continue;
        }
        const int material = p % 4 == 0 ? kLightMaterial : (p % 2 ? kGreyMaterial : kRedMaterial);
        ++p;
        scene.polygons.push_back(random_polygon(random, cell, random.uniform() < 0.5 ? 3 : 4,
                                                random.uniform(0.25, 0.42), material));
      }
    }
  }
  return scene;
}

// Splits `splits` random leaves above `max_level`; children are numbered after their parents,
// as both solvers number them.
void split_randomly(Hierarchy& h, Random& random, int splits, int max_level) {
  for (int done = 0; done < splits;) {
    const int n = static_cast<int>(random.below(h.size()));
    if (!h.is_leaf(n) || h.level[n] >= max_level) continue;
    h.split(n);
    ++done;
  }
}

// The node arrays of a hierarchy as the device holds them (DeviceHierarchy::upload_roots, for
// every node): float values, 4 corners per node with a triangle's last corner repeated.
struct NodeValues {
  std::vector<cl_float4> corners, normals, centroids, reflectance, emission, radiosity, gathered;
  std::vector<cl_int> corner_counts, surfaces, parents, first_child, levels;
  std::vector<cl_float> areas;

  size_t size() const { return areas.size(); }

  // Room for nodes up to `count`, poisoned.
  void pad_to(size_t count) {
    corners.resize(4 * count, poison4());
    for (auto* v : {&normals, &centroids, &reflectance, &emission, &radiosity, &gathered}) {
      v->resize(count, poison4());
    }
    for (auto* v : {&corner_counts, &surfaces, &parents, &first_child, &levels}) {
      v->resize(count, kIntPoison);
    }
    areas.resize(count, kPoison);
  }
};

NodeValues node_values(const Hierarchy& h) {
  NodeValues v;
  for (size_t n = 0; n < h.size(); ++n) {
    const int count = h.corner_count[n];
    for (int k = 0; k < 4; ++k) {
      v.corners.push_back(float4_of(h.corners[n][std::min(k, count - 1)]));
    }
    v.corner_counts.push_back(count);
    v.normals.push_back(float4_of(h.normal[n]));
    v.centroids.push_back(float4_of(h.centroid[n]));
    v.areas.push_back(static_cast<float>(h.area[n]));
    v.surfaces.push_back(h.surface[n]);
    v.reflectance.push_back(float4_of(h.reflectance[n]));
    v.emission.push_back(float4_of(h.emission[n]));
    v.radiosity.push_back(float4_of(h.radiosity[n]));
    v.gathered.push_back(float4_of(h.gathered[n]));
    v.parents.push_back(h.parent[n]);
    v.first_child.push_back(h.first_child[n]);
    v.levels.push_back(h.level[n]);
  }
  return v;
}

// The node arrays on the device, in the order of NODE_ARGS (hierarchy_refine.cl).
struct NodeBuffers {
  NodeBuffers(ClRuntime& runtime, const NodeValues& v)
      : corners(upload(runtime, v.corners)),
        corner_counts(upload(runtime, v.corner_counts)),
        normals(upload(runtime, v.normals)),
        centroids(upload(runtime, v.centroids)),
        areas(upload(runtime, v.areas)),
        surfaces(upload(runtime, v.surfaces)),
        reflectance(upload(runtime, v.reflectance)),
        emission(upload(runtime, v.emission)),
        radiosity(upload(runtime, v.radiosity)),
        gathered(upload(runtime, v.gathered)),
        parents(upload(runtime, v.parents)),
        first_child(upload(runtime, v.first_child)),
        levels(upload(runtime, v.levels)) {}

  // MESH_ARGS of common.cl from argument `first`; returns the next free index.
  int bind_mesh(cl::Kernel& kernel, int first) const {
    return set_args(kernel, first, corners, corner_counts, normals, centroids, areas, surfaces);
  }

  NodeValues download_all(ClRuntime& runtime, size_t count) const {
    NodeValues v;
    v.corners = download<cl_float4>(runtime, corners, 4 * count);
    v.corner_counts = download<cl_int>(runtime, corner_counts, count);
    v.normals = download<cl_float4>(runtime, normals, count);
    v.centroids = download<cl_float4>(runtime, centroids, count);
    v.areas = download<cl_float>(runtime, areas, count);
    v.surfaces = download<cl_int>(runtime, surfaces, count);
    v.reflectance = download<cl_float4>(runtime, reflectance, count);
    v.emission = download<cl_float4>(runtime, emission, count);
    v.radiosity = download<cl_float4>(runtime, radiosity, count);
    v.gathered = download<cl_float4>(runtime, gathered, count);
    v.parents = download<cl_int>(runtime, parents, count);
    v.first_child = download<cl_int>(runtime, first_child, count);
    v.levels = download<cl_int>(runtime, levels, count);
    return v;
  }

  cl::Buffer corners, corner_counts, normals, centroids, areas, surfaces, reflectance, emission,
      radiosity, gathered, parents, first_child, levels;
};

// A node's geometry as the device sees it (the float values), in double for the references.
struct NodeGeometry {
  std::array<glm::dvec3, 4> corners;
  int count = 0;
  glm::dvec3 normal, centroid;
  double area = 0.0;
  int surface = 0;
};

NodeGeometry geometry_of(const NodeValues& v, size_t n) {
  NodeGeometry g;
  for (int k = 0; k < 4; ++k) g.corners[k] = dvec3_of(v.corners[4 * n + k]);
  g.count = v.corner_counts[n];
  g.normal = dvec3_of(v.normals[n]);
  g.centroid = dvec3_of(v.centroids[n]);
  g.area = v.areas[n];
  g.surface = v.surfaces[n];
  return g;
}

// Index of the first element where a and b differ, or -1.
template <typename T>
long first_difference(const std::vector<T>& a, const std::vector<T>& b) {
  const auto found = std::mismatch(a.begin(), a.end(), b.begin(), b.end());
  return found.first == a.end() && found.second == b.end() ? -1 : found.first - a.begin();
}

using HierarchicalKernel = OpenClTest;

// ---------------------------------------------------------------------------------------------
// Prefix sums (scan.cl through DeviceScan)

// Random counts, many of them zero, as flags and link counts are. Sizes around one block of
// 2 * kGroupSize, several blocks whose groups add up the totals before them (up to 2048
// blocks), beyond that (the totals scanned again), and a small one again on the grown scratch
// buffers of the same DeviceScan. The sums are of integers, so the device must give exactly
// std::exclusive_scan's values, the same on a second run, and write nothing past out[count].
TEST_F(HierarchicalKernel, PrefixSumsMatchExclusiveScan) {
  ClRuntime& runtime = shared_runtime();
  Random random(1001);
  const size_t counts[] = {0, 1, 511, 512, 513, 262145, 1048576, 1048577, 1000};
  DeviceScan scan(runtime);
  for (const size_t count : counts) {
    SCOPED_TRACE("count " + std::to_string(count));
    // Count 0 still gets one value, which the scan must not read.
    std::vector<cl_uint> in(std::max<size_t>(count, 1));
    for (cl_uint& value : in) {
      value = random.uniform() < 0.3 ? 0u : static_cast<cl_uint>(1 + random.below(2000));
    }
    // The exclusive scan over count + 1 values whose last one is ignored, so the last output
    // is the total; one value more that must stay poisoned.
    std::vector<uint64_t> values(count + 1, 0), sums(count + 1);
    std::copy(in.begin(), in.begin() + count, values.begin());
    std::exclusive_scan(values.begin(), values.end(), sums.begin(), uint64_t{0});
    ASSERT_LT(sums[count], uint64_t{1} << 32) << "the inputs must not overflow uint";
    std::vector<cl_uint> expected(sums.begin(), sums.end());
    expected.push_back(kUintPoison);
    const cl::Buffer in_buffer = upload(runtime, in);
    std::vector<cl_uint> results[2];
    for (std::vector<cl_uint>& result : results) {
      const cl::Buffer out = poisoned(runtime, count + 2, kUintPoison);
      scan(in_buffer, out, count);
      result = download<cl_uint>(runtime, out, count + 2);
    }
    const long wrong = first_difference(results[0], expected);
    EXPECT_EQ(wrong, -1) << "value " << wrong << ": " << results[0][wrong] << ", expected "
                         << expected[wrong];
    EXPECT_EQ(results[0][count], expected[count]) << "the total";
    EXPECT_EQ(first_difference(results[1], results[0]), -1) << "the second run differs";
  }
}

// ---------------------------------------------------------------------------------------------
// decide_links

// Random links between random nodes: B and E per channel (a fifth of the nodes emit), F
// log-uniform, V 1 or partial, areas log-uniform around min_area, levels up to max_depth, a
// third of the nodes with children already. Decisions, refined slots and split_wanted against
// hr_refine in double on the same (float) values. Links whose power lies within 1e-4 of their
// threshold are drawn again: the kernel's float power differs from the double one by a few
// 1e-7 relative, and must not tie. The launch covers a bound beyond the link count
// (link_begin[node_count]); the links past it are stale and must come out kept, with no slot,
// naming no leaf. The counters are the pair the kernel is told, the leaves to split counted
// once each; the other pair is left alone.
TEST_F(HierarchicalKernel, DecideLinksMatchesTheDoubleOracle) {
  constexpr int kNodes = 400, kLinks = 6000, kCounted = 5500, kMaxDepth = 6;
  constexpr float kEps = 3e-3f, kShadowEps = 5e-4f, kMinArea = 0.01f;
  Random random(2002);
  std::vector<cl_float4> radiosity(kNodes), emission(kNodes);
  std::vector<cl_float> areas(kNodes);
  std::vector<cl_int> levels(kNodes), first_child(kNodes);
  for (int n = 0; n < kNodes; ++n) {
    radiosity[n] =
        float4_of({random.uniform(0.1, 5), random.uniform(0.1, 5), random.uniform(0.1, 5)});
    emission[n] = random.uniform() < 0.2
                      ? float4_of({random.uniform(0.5, 5), 0.0, random.uniform(0, 2)})
                      : float4_of(glm::dvec3(0.0));
    areas[n] = static_cast<float>(std::pow(10.0, random.uniform(-3, 0)));
    levels[n] = static_cast<int>(random.below(kMaxDepth + 1));
    first_child[n] = random.uniform() < 0.3 ? static_cast<int>(random.below(kNodes)) : -1;
  }
  const auto channel_sum = [](const cl_float4& v) { return double(v.s[0]) + v.s[1] + v.s[2]; };
  const auto splittable = [&](int n) {
    return first_child[n] >= 0 || hr_may_split(levels[n], double(areas[n]), kMaxDepth, kMinArea);
  };
  std::vector<cl_int> receivers(kLinks), senders(kLinks);
  std::vector<cl_float> form_factors(kLinks), visibilities(kLinks);
  for (int k = 0; k < kLinks; ++k) {
    const int r = static_cast<int>(random.below(kNodes));
    const int s = (r + 1 + static_cast<int>(random.below(kNodes - 1))) % kNodes;
    receivers[k] = r;
    senders[k] = s;
    visibilities[k] =
        random.uniform() < 0.6 ? 1.0f : static_cast<float>(random.uniform(0.05, 0.95));
    const double threshold = visibilities[k] < 1.0f ? kShadowEps : kEps;
    double power;
    do {
      form_factors[k] = static_cast<float>(std::pow(10.0, random.uniform(-4, -0.3)));
      power = channel_sum(radiosity[s]) * form_factors[k] * double(areas[r]);
    } while (std::abs(power - threshold) <= 1e-4 * threshold);
  }

  ClRuntime& runtime = shared_runtime();
  cl::Kernel decide = make_kernel(build_program(runtime, "hierarchy_refine.cl"), "decide_links");
  const cl::Buffer receivers_buffer = upload(runtime, receivers);
  const cl::Buffer senders_buffer = upload(runtime, senders);
  const cl::Buffer form_factors_buffer = upload(runtime, form_factors);
  const cl::Buffer visibilities_buffer = upload(runtime, visibilities);
  const cl::Buffer radiosity_buffer = upload(runtime, radiosity);
  const cl::Buffer emission_buffer = upload(runtime, emission);
  const cl::Buffer areas_buffer = upload(runtime, areas);
  const cl::Buffer levels_buffer = upload(runtime, levels);
  const cl::Buffer first_child_buffer = upload(runtime, first_child);
  std::vector<cl_int> link_begin(kNodes + 1, kIntPoison);
  link_begin[kNodes] = kCounted;
  const cl::Buffer link_begin_buffer = upload(runtime, link_begin);

  std::vector<cl_uchar> expected_decisions(kLinks);
  std::vector<cl_uint> expected_split(kNodes, 0);
  int counts[3] = {}, shadow_refined = 0;
  for (int k = 0; k < kLinks; ++k) {
    const int r = receivers[k], s = senders[k];
    const int d =
        hr_refine(channel_sum(radiosity[s]), channel_sum(emission[s]) > 0.0,
                  double(form_factors[k]), double(visibilities[k]), double(areas[r]),
                  double(areas[s]), splittable(r), splittable(s), double(kEps), double(kShadowEps));
    if (k >= kCounted) {
      expected_decisions[k] = HR_KEEP;
      continue;
    }
    expected_decisions[k] = static_cast<cl_uchar>(d);
    ++counts[d];
    const double power = channel_sum(radiosity[s]) * form_factors[k] * double(areas[r]);
    shadow_refined += d != HR_KEEP && power <= kEps;
    if (d == HR_SPLIT_RECEIVER && first_child[r] < 0) expected_split[r] = 1;
    if (d == HR_SPLIT_SENDER && first_child[s] < 0) expected_split[s] = 1;
  }
  // Every branch of the oracle is taken.
  for (int d = 0; d < 3; ++d) EXPECT_GT(counts[d], kLinks / 20) << "decision " << d;
  EXPECT_GT(shadow_refined, 20) << "partly occluded links refined below eps";

  const cl::Buffer decisions = poisoned(runtime, kLinks, kBytePoison);
  const cl::Buffer refined_slots = poisoned(runtime, kLinks, kUintPoison);
  const cl::Buffer links_by_slot = poisoned(runtime, kLinks, kIntPoison);
  // The pair at 2 and 3; 0 and 1 hold the other round's counts.
  const cl::Buffer counters = upload(runtime, std::vector<cl_uint>{31, 7, 0, 0});
  // The kernel only sets flags; split_nodes leaves them cleared for it, so must the test.
  const cl::Buffer split_wanted = poisoned(runtime, kNodes, cl_uint(0));
  launch(decide, kLinks, cl_int(kLinks), cl_int(kNodes), link_begin_buffer, receivers_buffer,
         senders_buffer, form_factors_buffer, visibilities_buffer, radiosity_buffer,
         emission_buffer, areas_buffer, levels_buffer, first_child_buffer, kEps, kShadowEps,
         kMinArea, cl_int(kMaxDepth), split_wanted, counters, cl_int(2), decisions, refined_slots,
         links_by_slot);
  const std::vector<cl_uchar> device_decisions = download<cl_uchar>(runtime, decisions, kLinks);
  const std::vector<cl_uint> device_slots = download<cl_uint>(runtime, refined_slots, kLinks);
  const std::vector<cl_int> device_links = download<cl_int>(runtime, links_by_slot, kLinks);
  const std::vector<cl_uint> all_counters = download<cl_uint>(runtime, counters, 4);
  EXPECT_EQ(all_counters[0], 31u);
  EXPECT_EQ(all_counters[1], 7u);
  const std::vector<cl_uint> device_counters(all_counters.begin() + 2, all_counters.end());
  const std::vector<cl_uint> device_split = download<cl_uint>(runtime, split_wanted, kNodes);

  // Refined links get the slots 0 .. count - 1, one each, in any order; kept links none.
  int wrong = 0;
  std::vector<int> slot_users(kLinks, 0);
  cl_uint refined_links = 0;
  for (int k = 0; k < kLinks && wrong < 10; ++k) {
    const bool refined = expected_decisions[k] != HR_KEEP;
    refined_links += refined;
    const bool slot_ok =
        refined ? device_slots[k] < cl_uint(kLinks) : device_slots[k] == kUintPoison;
    if (refined && slot_ok) ++slot_users[device_slots[k]];
    if (device_decisions[k] != expected_decisions[k] || !slot_ok) {
      ++wrong;
      ADD_FAILURE() << "link " << k << " (" << receivers[k] << " <- " << senders[k]
                    << "): decision " << int(device_decisions[k]) << " slot " << device_slots[k]
                    << ", expected " << int(expected_decisions[k]);
    }
  }
  EXPECT_EQ(device_counters[0], refined_links);
  for (cl_uint slot = 0; slot < refined_links; ++slot) {
    ASSERT_EQ(slot_users[slot], 1) << "candidate slot " << slot;
    // The link of each slot, the inverse.
    ASSERT_EQ(device_slots[device_links[slot]], slot) << "link of candidate slot " << slot;
  }
  EXPECT_EQ(device_links[refined_links], kIntPoison) << "a slot past the refined links";
  const long split_wrong = first_difference(device_split, expected_split);
  EXPECT_EQ(split_wrong, -1) << "split_wanted of node " << split_wrong << ": "
                             << device_split[split_wrong] << ", expected "
                             << expected_split[split_wrong];
  // Each flagged leaf counted once, however many links flag it.
  const cl_uint leaves = std::accumulate(expected_split.begin(), expected_split.end(), 0u);
  EXPECT_EQ(device_counters[1], leaves);
  EXPECT_GT(leaves, 20u);
}

// ---------------------------------------------------------------------------------------------
// split_nodes

// A random hierarchy (27 roots, 350 splits up to level 3: some 1,400 nodes, three blocks of the
// split slots' prefix sum) with random B and Bg; a random 40% of its leaves split on the
// device, at the exclusive prefix sum of the flags (complete, or its first pass that the kernel
// completes), and the same leaves by Hierarchy::split in id order. The device children come from
// float parents, the CPU's from double ones: coordinates (below 2 in magnitude) agree within 1e-6,
// about 8 float ulps after a few midpoints; areas within that times the perimeter (how far an area
// moves when its corners move that far). Everything copied from the parent is copied bit for bit;
// other nodes keep their values.
class SplitNodes : public OpenClTest, public ::testing::WithParamInterface<bool> {};

TEST_P(SplitNodes, MatchHierarchySplit) {
  const bool first_pass_only = GetParam();
  constexpr double kCoordinateTolerance = 1e-6;
  Random random(3003);
  Hierarchy h(grid_scene(3003));
  split_randomly(h, random, 350, 3);
  for (size_t n = 0; n < h.size(); ++n) {
    h.radiosity[n] =
        glm::dvec3{random.uniform(0.1, 3), random.uniform(0.1, 3), random.uniform(0.1, 3)};
    h.gathered[n] =
        glm::dvec3{random.uniform(0.1, 1), random.uniform(0.1, 1), random.uniform(0.1, 1)};
  }
  const size_t node_count = h.size();
  std::vector<cl_uint> split_wanted(node_count), split_slots(node_count + 1, 0);
  for (size_t n = 0; n < node_count; ++n) {
    split_wanted[n] = h.is_leaf(static_cast<int>(n)) && random.uniform() < 0.4;
  }
  std::exclusive_scan(split_wanted.begin(), split_wanted.end(), split_slots.begin(), 0u);
  const size_t splits = split_slots[node_count - 1] + split_wanted[node_count - 1];
  split_slots[node_count] = static_cast<cl_uint>(splits);
  ASSERT_GT(splits, 10u);
  const size_t capacity = node_count + HR_CHILD_COUNT * splits;
  // Room for one more split past the children, which must stay poisoned.
  const size_t allocated = capacity + HR_CHILD_COUNT;

  NodeValues before = node_values(h);
  before.pad_to(allocated);
  std::vector<cl_int> link_begin(allocated, kIntPoison), link_count(allocated, kIntPoison);
  for (size_t n = 0; n < node_count; ++n) {
    link_begin[n] = static_cast<int>(1000 + n);
    link_count[n] = static_cast<int>(n % 7);
  }

  ClRuntime& runtime = shared_runtime();
  cl::Kernel split = make_kernel(build_program(runtime, "hierarchy_refine.cl"), "split_nodes");
  const NodeBuffers nodes(runtime, before);
  DeviceScan scan(runtime);
  const cl::Buffer slots_buffer = first_pass_only ? poisoned(runtime, node_count + 1, kUintPoison)
                                                  : upload(runtime, split_slots);
  const cl::Buffer link_begin_buffer = upload(runtime, link_begin);
  const cl::Buffer link_count_buffer = upload(runtime, link_count);
  // The round's counts: three the kernel leaves alone, then the nodes per level before the
  // round, to which the kernel adds the children it makes.
  constexpr int kLevels = 8;
  std::vector<cl_uint> round_counts(kRoundLevelsAt + kLevels, 0);
  for (int i = 0; i < kRoundLevelsAt; ++i) round_counts[i] = 1000 + i;
  for (size_t n = 0; n < node_count; ++n) ++round_counts[kRoundLevelsAt + h.level[n]];
  const cl::Buffer round_counts_buffer = upload(runtime, round_counts);
  // split_wanted is read and cleared, with room for the children's flags after it.
  std::vector<cl_uint> wanted_and_room = split_wanted;
  wanted_and_room.resize(allocated, kUintPoison);
  const cl::Buffer wanted_buffer = upload(runtime, wanted_and_room);
  if (first_pass_only) {
    ASSERT_GE(DeviceScan::blocks(node_count), 3u);
    ASSERT_TRUE(scan.partial(wanted_buffer, slots_buffer, node_count));
  }
  // The round's counters at 0: 1000 links refined, 1001 leaves to split (a launch reads only
  // whether the second is zero). With none to split, nothing changes.
  const auto split_launch = [&](const cl::Buffer& counts) {
    launch(split, HR_CHILD_COUNT * node_count, cl_int(node_count), cl_int(0), wanted_buffer,
           slots_buffer, cl_int(first_pass_only), scan.block_totals(node_count), nodes.corners,
           nodes.corner_counts, nodes.normals, nodes.centroids, nodes.areas, nodes.surfaces,
           nodes.reflectance, nodes.emission, nodes.radiosity, nodes.gathered, nodes.parents,
           nodes.first_child, nodes.levels, link_begin_buffer, link_count_buffer, counts);
  };
  std::vector<cl_uint> no_splits = round_counts;
  no_splits[1] = 0;
  const cl::Buffer no_splits_buffer = upload(runtime, no_splits);
  split_launch(no_splits_buffer);
  EXPECT_EQ(download<cl_uint>(runtime, wanted_buffer, allocated), wanted_and_room);
  EXPECT_EQ(download<cl_uint>(runtime, no_splits_buffer, no_splits.size()), no_splits);
  EXPECT_EQ(download<cl_int>(runtime, nodes.first_child, node_count),
            std::vector<cl_int>(h.first_child.begin(), h.first_child.end()));
  split_launch(round_counts_buffer);
  const std::vector<cl_uint> wanted_after = download<cl_uint>(runtime, wanted_buffer, allocated);
  const std::vector<cl_uint> counts_after =
      download<cl_uint>(runtime, round_counts_buffer, kRoundLevelsAt + kLevels);
  const std::vector<cl_uint> sizes_after(counts_after.begin() + kRoundLevelsAt, counts_after.end());
  for (int i = 0; i < kRoundLevelsAt; ++i) EXPECT_EQ(counts_after[i], round_counts[i]);
  const NodeValues after = nodes.download_all(runtime, allocated);
  const std::vector<cl_int> begin_after = download<cl_int>(runtime, link_begin_buffer, allocated);
  const std::vector<cl_int> count_after = download<cl_int>(runtime, link_count_buffer, allocated);
  for (size_t n = capacity; n < allocated; ++n) {
    EXPECT_EQ(after.parents[n], kIntPoison) << "node " << n << " past the children was written";
    EXPECT_EQ(begin_after[n], kIntPoison) << "node " << n << " past the children was written";
  }

  Hierarchy reference = h;
  for (size_t n = 0; n < node_count; ++n) {
    if (split_wanted[n]) reference.split(static_cast<int>(n));
  }
  ASSERT_EQ(reference.size(), capacity);
  std::vector<cl_uint> expected_sizes(kLevels, 0);
  for (size_t n = 0; n < capacity; ++n) ++expected_sizes[reference.level[n]];
  EXPECT_EQ(sizes_after, expected_sizes) << "nodes per level after the splits";
  for (size_t n = 0; n < capacity; ++n) {
    ASSERT_EQ(wanted_after[n], 0u) << "split flag of node " << n << " left for the next round";
  }
  EXPECT_EQ(wanted_after[capacity], kUintPoison) << "a flag past the children was written";

  // The old nodes: only the first child of a split one changes.
  for (size_t n = 0; n < node_count; ++n) {
    SCOPED_TRACE("old node " + std::to_string(n));
    EXPECT_EQ(after.first_child[n], reference.first_child[n]);
    for (int k = 0; k < 4; ++k) {
      EXPECT_TRUE(same_bits4(after.corners[4 * n + k], before.corners[4 * n + k]))
          << "corner " << k;
    }
    EXPECT_EQ(after.corner_counts[n], before.corner_counts[n]);
    EXPECT_TRUE(same_bits4(after.normals[n], before.normals[n]));
    EXPECT_TRUE(same_bits4(after.centroids[n], before.centroids[n]));
    EXPECT_TRUE(same_bits(after.areas[n], before.areas[n]));
    EXPECT_EQ(after.surfaces[n], before.surfaces[n]);
    EXPECT_TRUE(same_bits4(after.reflectance[n], before.reflectance[n]));
    EXPECT_TRUE(same_bits4(after.emission[n], before.emission[n]));
    EXPECT_TRUE(same_bits4(after.radiosity[n], before.radiosity[n]));
    EXPECT_TRUE(same_bits4(after.gathered[n], before.gathered[n]));
    EXPECT_EQ(after.parents[n], before.parents[n]);
    EXPECT_EQ(after.levels[n], before.levels[n]);
    EXPECT_EQ(begin_after[n], link_begin[n]);
    EXPECT_EQ(count_after[n], link_count[n]);
    if (HasFailure()) return;
  }
  // The children.
  for (size_t n = node_count; n < capacity; ++n) {
    SCOPED_TRACE("child " + std::to_string(n));
    const int p = reference.parent[n];
    ASSERT_EQ(after.parents[n], p);
    const int count = reference.corner_count[n];
    EXPECT_EQ(after.corner_counts[n], count);
    double perimeter = 0.0;
    for (int k = 0; k < count; ++k) {
      perimeter += glm::length(reference.corners[n][(k + 1) % count] - reference.corners[n][k]);
    }
    for (int k = 0; k < 4; ++k) {
      const glm::dvec3 expected = reference.corners[n][std::min(k, count - 1)];
      const cl_float4 device = after.corners[4 * n + k];
      EXPECT_LE(glm::length(dvec3_of(device) - expected), kCoordinateTolerance) << "corner " << k;
      EXPECT_EQ(device.s[3], 0.0f);
    }
    if (count == 3) {
      EXPECT_TRUE(same_bits4(after.corners[4 * n + 3], after.corners[4 * n + 2]))
          << "a triangle repeats its last corner";
    }
    EXPECT_LE(glm::length(dvec3_of(after.centroids[n]) - reference.centroid[n]),
              kCoordinateTolerance);
    EXPECT_NEAR(after.areas[n], reference.area[n], kCoordinateTolerance * perimeter);
    EXPECT_TRUE(same_bits4(after.normals[n], before.normals[p]));
    EXPECT_EQ(after.surfaces[n], reference.surface[n]);
    EXPECT_TRUE(same_bits4(after.reflectance[n], before.reflectance[p]));
    EXPECT_TRUE(same_bits4(after.emission[n], before.emission[p]));
    EXPECT_TRUE(same_bits4(after.radiosity[n], before.radiosity[p]));
    const cl_float4 zero = {{0.0f, 0.0f, 0.0f, 0.0f}};
    EXPECT_TRUE(same_bits4(after.gathered[n], zero));
    EXPECT_EQ(after.first_child[n], -1);
    EXPECT_EQ(after.levels[n], reference.level[n]);
    EXPECT_EQ(begin_after[n], 0);
    EXPECT_EQ(count_after[n], 0);
    if (HasFailure()) return;
  }
}

INSTANTIATE_TEST_SUITE_P(HierarchicalKernel, SplitNodes, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? "FromTheScansFirstPass" : "FromCompleteSlots";
                         });

// ---------------------------------------------------------------------------------------------
// candidate_form_factors, candidate_visibility

// Nodes of a random hierarchy over a scene (unless given, the grid scene with 40 splits up to
// level 2) and about `pairs` random pairs of them on different surfaces, 1% of them a node with
// itself.
struct CandidateCase {
  CandidateCase(uint32_t seed, int pairs) : CandidateCase(grid_scene(seed), seed, pairs, 40, 2) {}
  CandidateCase(Scene pair_scene, uint32_t seed, int pairs, int splits, int max_level)
      : scene(std::move(pair_scene)), h(scene) {
    Random random(seed);
    split_randomly(h, random, splits, max_level);
    values = node_values(h);
    for (size_t n = 0; n < h.size(); ++n) geometry.push_back(geometry_of(values, n));
    for (int i = 0; i < pairs; ++i) {
      const int r = static_cast<int>(random.below(h.size()));
      const int s = static_cast<int>(random.below(h.size()));
      if (i % 100 == 0 || geometry[r].surface != geometry[s].surface) {
        receivers.push_back(r);
        senders.push_back(i % 100 == 0 ? r : s);
      }
    }
  }
  Scene scene;
  Hierarchy h;
  NodeValues values;
  std::vector<NodeGeometry> geometry;
  std::vector<cl_int> receivers, senders;
};

// Whether hr_link_form_factor's straddle test (corners against the other plane, with
// HR_PLANE_TOLERANCE) is within 1e-5 of flipping: float dot products of coordinates below 2 are
// good to about 1e-6, and the two branches give different values, so such pairs are left out.
bool straddle_test_is_close(const NodeGeometry& r, const NodeGeometry& s) {
  const double tolerance = HR_PLANE_TOLERANCE * std::sqrt(std::max(r.area, s.area));
  for (const auto& [a, b] : {std::make_pair(&r, &s), std::make_pair(&s, &r)}) {
    for (int k = 0; k < b->count; ++k) {
      const double height = glm::dot(a->normal, b->corners[k] - a->centroid);
      if (std::abs(height + tolerance) < 1e-5) return true;
    }
  }
  return false;
}

bool straddles(const NodeGeometry& r, const NodeGeometry& s) {
  const double tolerance = HR_PLANE_TOLERANCE * std::sqrt(std::max(r.area, s.area));
  return !hr_all_in_front(s.corners.data(), s.count, r.normal, r.centroid, tolerance) ||
         !hr_all_in_front(r.corners.data(), r.count, s.normal, s.centroid, tolerance);
}

// V that candidate_form_factors leaves for candidate_visibility (VISIBILITY_UNTRACED of
// hierarchy_links.cl).
constexpr float kVisibilityUntraced = -1.0f;

// F of every pair against hr_link_form_factor in double on the same float geometry, for each
// kind and a few receiver sample counts; without rays V is 1 exactly where F > 0, 0 elsewhere. The
// formulas cancel terms of order 1, so float keeps about 1e-7 absolute: relative 1e-4 with a floor
// of 1e-3 (the tolerance of test_opencl.cpp's form-factor matrix, whose formulas these are), the
// floor times A_s / A_r for straddling pairs, whose estimate from the sender is scaled by that (and
// its error with it). A node and itself gets exactly 0.
TEST_F(HierarchicalKernel, CandidateFormFactorsMatchTheDoubleFormula) {
  constexpr double kRelative = 1e-4, kFloor = 1e-3;
  const CandidateCase c(4004, 3000);
  std::vector<cl_int> receivers, senders;
  for (size_t i = 0; i < c.receivers.size(); ++i) {
    if (straddle_test_is_close(c.geometry[c.receivers[i]], c.geometry[c.senders[i]])) continue;
    receivers.push_back(c.receivers[i]);
    senders.push_back(c.senders[i]);
  }
  const size_t count = receivers.size();
  ASSERT_GT(count, 2000u);

  ClRuntime& runtime = shared_runtime();
  cl::Kernel kernel =
      make_kernel(build_program(runtime, "hierarchy_links.cl"), "candidate_form_factors");
  const NodeBuffers nodes(runtime, c.values);
  const DeviceBvh no_bvh(runtime, nullptr);
  const cl::Buffer receivers_buffer = upload(runtime, receivers);
  const cl::Buffer senders_buffer = upload(runtime, senders);
  for (const int kind : {FF_KIND_POINT, FF_KIND_DISK, FF_KIND_ANALYTIC}) {
    for (const int samples : {1, 2, 3}) {
      SCOPED_TRACE("kind " + std::to_string(kind) + ", samples " + std::to_string(samples));
      const cl::Buffer form_factors = poisoned(runtime, count, kPoison);
      const cl::Buffer visibilities = poisoned(runtime, count, kPoison);
      int next = set_args(kernel, 0, cl_int(count), receivers_buffer, senders_buffer, cl_int(kind),
                          cl_int(samples), cl_int(0));
      set_args(kernel, no_bvh.bind(kernel, nodes.bind_mesh(kernel, next)), form_factors,
               visibilities);
      runtime.launch(kernel, "test", cl::NDRange(round_up(count, kGroupSize)),
                     cl::NDRange(kGroupSize));
      const std::vector<cl_float> device = download<cl_float>(runtime, form_factors, count);
      const std::vector<cl_float> device_v = download<cl_float>(runtime, visibilities, count);
      int wrong = 0, positive = 0, straddling = 0;
      for (size_t i = 0; i < count && wrong < 10; ++i) {
        ASSERT_TRUE(same_bits(device_v[i], device[i] > 0.0f ? 1.0f : 0.0f))
            << "pair " << i << ": F " << device[i] << ", V " << device_v[i];
        const NodeGeometry& r = c.geometry[receivers[i]];
        const NodeGeometry& s = c.geometry[senders[i]];
        double expected = 0.0;
        if (receivers[i] != senders[i]) {
          expected = hr_link_form_factor(r.corners.data(), r.count, r.normal, r.centroid, r.area,
                                         s.corners.data(), s.count, s.normal, s.centroid, s.area,
                                         kind, samples);
        }
        const bool straddling_pair = straddles(r, s);
        positive += expected > 0.0;
        straddling += expected > 0.0 && straddling_pair;
        const double floor = kFloor * (straddling_pair ? std::max(1.0, s.area / r.area) : 1.0);
        const bool ok =
            receivers[i] == senders[i]
                ? same_bits(device[i], 0.0f)
                : std::abs(device[i] - expected) <= kRelative * std::max(std::abs(expected), floor);
        if (!ok) {
          ++wrong;
          ADD_FAILURE() << "pair " << i << " (" << receivers[i] << " <- " << senders[i]
                        << "): device " << device[i] << ", expected " << expected;
        }
      }
      // Not trivial: many pairs exchange light, some through the straddling branch.
      EXPECT_GT(positive, static_cast<int>(count / 5));
      EXPECT_GT(straddling, 20);
    }
  }
}

// Random links of a random hierarchy over the grid scene, a third kept and the others refined
// (splitting a receiver or a sender that has children), their slots in a random order as the
// atomic counter hands them out: replacement_form_factors gives candidate 4 slot + c the pair
// of child c, and the same F and V bits as candidate_form_factors on those pairs. Nothing past
// the candidates is written.
TEST_F(HierarchicalKernel, ReplacementFormFactorsReplaceEachRefinedLinkByFour) {
  constexpr int kRays = 16, kLinks = 3000;
  Random random(1212);
  const CandidateCase c(1212, 0);
  const Hierarchy& h = c.h;
  std::vector<cl_int> receivers, senders;
  std::vector<cl_uchar> decisions;
  std::vector<int> refined;  // the refined links, in slot order
  while (static_cast<int>(receivers.size()) < kLinks) {
    const int r = static_cast<int>(random.below(h.size()));
    const int s = static_cast<int>(random.below(h.size()));
    if (c.geometry[r].surface == c.geometry[s].surface) continue;
    std::vector<int> splits;
    if (!h.is_leaf(r)) splits.push_back(HR_SPLIT_RECEIVER);
    if (!h.is_leaf(s)) splits.push_back(HR_SPLIT_SENDER);
    const bool keep = splits.empty() || random.uniform() < 1.0 / 3.0;
    if (!keep) refined.push_back(static_cast<int>(receivers.size()));
    receivers.push_back(r);
    senders.push_back(s);
    decisions.push_back(
        static_cast<cl_uchar>(keep ? HR_KEEP : splits[random.below(splits.size())]));
  }
  for (size_t i = refined.size(); i > 1; --i) std::swap(refined[i - 1], refined[random.below(i)]);
  const size_t count = HR_CHILD_COUNT * refined.size();
  ASSERT_GT(refined.size(), 500u);

  std::vector<cl_int> expected_receivers, expected_senders;
  int to_children = 0, from_children = 0;
  for (const int k : refined) {
    const bool split_sender = decisions[k] == HR_SPLIT_SENDER;
    to_children += split_sender;
    from_children += !split_sender;
    for (int child = 0; child < HR_CHILD_COUNT; ++child) {
      expected_receivers.push_back(split_sender ? receivers[k]
                                                : h.first_child[receivers[k]] + child);
      expected_senders.push_back(split_sender ? h.first_child[senders[k]] + child : senders[k]);
    }
  }
  EXPECT_GT(to_children, 150);
  EXPECT_GT(from_children, 150);

  ClRuntime& runtime = shared_runtime();
  const cl::Program program = build_program(runtime, "hierarchy_links.cl");
  cl::Kernel replacement = make_kernel(program, "replacement_form_factors");
  cl::Kernel pairs = make_kernel(program, "candidate_form_factors");
  const NodeBuffers nodes(runtime, c.values);
  const PolygonBvh bvh(c.scene.polygons);
  const DeviceBvh device_bvh(runtime, &bvh);
  const cl::Buffer receivers_buffer = upload(runtime, receivers);
  const cl::Buffer senders_buffer = upload(runtime, senders);
  const cl::Buffer decisions_buffer = upload(runtime, decisions);
  const cl::Buffer refined_buffer =
      upload(runtime, std::vector<cl_int>(refined.begin(), refined.end()));
  const cl::Buffer candidate_receivers = poisoned(runtime, count + 1, kIntPoison);
  const cl::Buffer candidate_senders = poisoned(runtime, count + 1, kIntPoison);
  const cl::Buffer form_factors = poisoned(runtime, count + 1, kPoison);
  const cl::Buffer visibilities = poisoned(runtime, count + 1, kPoison);
  // Launched over a bound past the candidates, as behind a round's read: the refined count
  // comes from the round's counts.
  constexpr int kRefinedAt = 3;
  std::vector<cl_uint> round_counts(6, kUintPoison);
  round_counts[kRefinedAt] = static_cast<cl_uint>(refined.size());
  const cl::Buffer counts = upload(runtime, round_counts);
  const size_t bound = count + 3 * kGroupSize;
  int next = set_args(replacement, 0, cl_int(bound), counts, cl_int(kRefinedAt), receivers_buffer,
                      senders_buffer, decisions_buffer, refined_buffer, nodes.first_child,
                      candidate_receivers, candidate_senders, cl_int(FF_KIND_ANALYTIC), cl_int(1),
                      cl_int(kRays));
  set_args(replacement, device_bvh.bind(replacement, nodes.bind_mesh(replacement, next)),
           form_factors, visibilities);
  runtime.launch(replacement, "test", cl::NDRange(round_up(bound, kGroupSize)),
                 cl::NDRange(kGroupSize));
  const std::vector<cl_int> r = download<cl_int>(runtime, candidate_receivers, count + 1);
  const std::vector<cl_int> s = download<cl_int>(runtime, candidate_senders, count + 1);
  const std::vector<cl_float> f = download<cl_float>(runtime, form_factors, count + 1);
  const std::vector<cl_float> v = download<cl_float>(runtime, visibilities, count + 1);
  EXPECT_EQ(std::vector<cl_int>(r.begin(), r.end() - 1), expected_receivers);
  EXPECT_EQ(std::vector<cl_int>(s.begin(), s.end() - 1), expected_senders);
  EXPECT_EQ(r[count], kIntPoison);
  EXPECT_TRUE(same_bits(f[count], kPoison) && same_bits(v[count], kPoison));

  const cl::Buffer pair_receivers = upload(runtime, expected_receivers);
  const cl::Buffer pair_senders = upload(runtime, expected_senders);
  const cl::Buffer pair_form_factors = poisoned(runtime, count, kPoison);
  const cl::Buffer pair_visibilities = poisoned(runtime, count, kPoison);
  next = set_args(pairs, 0, cl_int(count), pair_receivers, pair_senders, cl_int(FF_KIND_ANALYTIC),
                  cl_int(1), cl_int(kRays));
  set_args(pairs, device_bvh.bind(pairs, nodes.bind_mesh(pairs, next)), pair_form_factors,
           pair_visibilities);
  runtime.launch(pairs, "test", cl::NDRange(round_up(count, kGroupSize)), cl::NDRange(kGroupSize));
  const std::vector<cl_float> pair_f = download<cl_float>(runtime, pair_form_factors, count);
  const std::vector<cl_float> pair_v = download<cl_float>(runtime, pair_visibilities, count);
  int positive = 0;
  for (size_t i = 0; i < count; ++i) {
    ASSERT_TRUE(same_bits(f[i], pair_f[i]))
        << "candidate " << i << ": F " << f[i] << " vs " << pair_f[i];
    ASSERT_TRUE(same_bits(v[i], pair_v[i]))
        << "candidate " << i << ": V " << v[i] << " vs " << pair_v[i];
    positive += f[i] > 0.0f;
  }
  EXPECT_GT(positive, static_cast<int>(count / 5));
}

// A ray whose outcome float arithmetic may flip: an end within kFragileDistance of the other
// node's plane (less HR_PLANE_TOLERANCE, hr_ray_counts' test), or the segment within
// kFragileDistance of crossing a polygon's edge. Float positions of coordinates below 2 are good
// to a few 1e-7, far inside that distance.
constexpr double kFragileDistance = 1e-5;

double distance_to_segment(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 ab = b - a;
  const double t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
  return glm::length(p - (a + t * ab));
}

bool fragile_ray(const glm::dvec3& from, const glm::dvec3& to, const NodeGeometry& low,
                 const NodeGeometry& high, double tolerance, const Scene& scene) {
  if (std::abs(glm::dot(high.normal, from - high.centroid) + tolerance) < kFragileDistance ||
      std::abs(glm::dot(low.normal, to - low.centroid) + tolerance) < kFragileDistance) {
    return true;
  }
  const glm::dvec3 direction = to - from;
  for (size_t p = 0; p < scene.polygons.size(); ++p) {
    if (static_cast<int>(p) == low.surface || static_cast<int>(p) == high.surface) continue;
    const std::vector<glm::dvec3>& v = scene.polygons[p].vertices;
    const glm::dvec3 normal = glm::normalize(glm::cross(v[1] - v[0], v[2] - v[0]));
    const double approach = glm::dot(normal, direction);
    if (approach == 0.0) continue;
    const double t = glm::dot(normal, v[0] - from) / approach;
    if (t < -kFragileDistance || t > 1.0 + kFragileDistance) continue;
    const glm::dvec3 hit = from + t * direction;
    for (size_t k = 0; k < v.size(); ++k) {
      if (distance_to_segment(hit, v[k], v[(k + 1) % v.size()]) < kFragileDistance) return true;
    }
  }
  return false;
}

// The rays between nodes a and b as node_visibility of hierarchy_links.cl (and
// LinkEvaluator::visibility of the CPU solver, without its culling) casts them, in double
// through PolygonBvh, on the same float geometry and the same sample points.
struct RayCount {
  float visibility = 0.0f;  // the unblocked fraction of the counted rays (of all when none is)
  int counted = 0;          // rays with each end in front of the other node's plane
  bool counting_matters = false;  // the fraction of all rays would differ
  bool fragile = false;           // some ray is
};

RayCount reference_visibility(const std::vector<NodeGeometry>& g, const PolygonBvh& bvh,
                              const Scene& scene, int a, int b, int rays) {
  const NodeGeometry& low = g[std::min(a, b)];
  const NodeGeometry& high = g[std::max(a, b)];
  const double tolerance = HR_PLANE_TOLERANCE * std::sqrt(std::max(low.area, high.area));
  const vs_u64 seed = vs_pair_seed(static_cast<vs_u32>(a), static_cast<vs_u32>(b));
  const vs_u32 n = static_cast<vs_u32>(rays);
  RayCount result;
  int unblocked = 0, unblocked_counted = 0;
  for (vs_u32 k = 0; k < n; ++k) {
    float u_low, v_low, u_high, v_high;
    vs_sample_uv(seed, 0, k, n, &u_low, &v_low);
    vs_sample_uv(seed, 1, k, n, &u_high, &v_high);
    const glm::dvec3 from = ff_point_on(low.corners.data(), low.count, u_low, v_low);
    const glm::dvec3 to = ff_point_on(high.corners.data(), high.count, u_high, v_high);
    const bool open = !bvh.occluded(from, to, low.surface, high.surface);
    unblocked += open;
    if (hr_ray_counts(from, low.normal, low.centroid, to, high.normal, high.centroid, tolerance)) {
      ++result.counted;
      unblocked_counted += open;
    }
    result.fragile |= fragile_ray(from, to, low, high, tolerance, scene);
  }
  const float all = static_cast<float>(unblocked) / static_cast<float>(rays);
  result.visibility = result.counted > 0 ? static_cast<float>(unblocked_counted) /
                                               static_cast<float>(result.counted)
                                         : all;
  result.counting_matters = result.visibility != all;
  return result;
}

// The pairs of CandidateCase between different nodes, and the BVH of its scene.
struct TracedCase {
  explicit TracedCase(CandidateCase pairs) : c(std::move(pairs)), bvh(c.scene.polygons) {
    for (size_t i = 0; i < c.receivers.size(); ++i) {
      if (c.receivers[i] == c.senders[i]) continue;
      receivers.push_back(c.receivers[i]);
      senders.push_back(c.senders[i]);
    }
  }
  size_t count() const { return receivers.size(); }
  CandidateCase c;
  PolygonBvh bvh;
  std::vector<cl_int> receivers, senders;
};

// With a BVH, candidate_form_factors leaves rays only where some polygon may block the pair: a
// pair it gives V 1 without rays has every ray of the double reference unblocked. Between
// nodes down to level 6 of the Cornell box (walls and two blocks) both kinds occur (random
// pairs of such nodes are rarely clear of both blocks: a few percent).
TEST_F(HierarchicalKernel, CandidateFormFactorsLeaveRaysWherePolygonsMayBlock) {
  constexpr int kRays = 16;
  const TracedCase t(CandidateCase(load_obj(std::string(RADIOSITY_SCENES_DIR) + "/cornell-box.obj"),
                                   7007, 12000, 3000, 6));
  const size_t count = t.count();
  ClRuntime& runtime = shared_runtime();
  cl::Kernel kernel =
      make_kernel(build_program(runtime, "hierarchy_links.cl"), "candidate_form_factors");
  const NodeBuffers nodes(runtime, t.c.values);
  const DeviceBvh device_bvh(runtime, &t.bvh);
  const cl::Buffer receivers_buffer = upload(runtime, t.receivers);
  const cl::Buffer senders_buffer = upload(runtime, t.senders);
  const cl::Buffer form_factors = poisoned(runtime, count, kPoison);
  const cl::Buffer visibilities = poisoned(runtime, count, kPoison);
  int next = set_args(kernel, 0, cl_int(count), receivers_buffer, senders_buffer,
                      cl_int(FF_KIND_ANALYTIC), cl_int(1), cl_int(kRays));
  set_args(kernel, device_bvh.bind(kernel, nodes.bind_mesh(kernel, next)), form_factors,
           visibilities);
  runtime.launch(kernel, "test", cl::NDRange(round_up(count, kGroupSize)), cl::NDRange(kGroupSize));
  const std::vector<cl_float> f = download<cl_float>(runtime, form_factors, count);
  const std::vector<cl_float> v = download<cl_float>(runtime, visibilities, count);
  int culled = 0, traced = 0;
  for (size_t i = 0; i < count; ++i) {
    if (!(f[i] > 0.0f)) {
      ASSERT_TRUE(same_bits(v[i], 0.0f)) << "pair " << i << ": F " << f[i] << ", V " << v[i];
      continue;
    }
    if (same_bits(v[i], kVisibilityUntraced)) {
      ++traced;
      continue;
    }
    ASSERT_TRUE(same_bits(v[i], 1.0f)) << "pair " << i << ": V " << v[i];
    ++culled;
    const RayCount expected =
        reference_visibility(t.c.geometry, t.bvh, t.c.scene, t.receivers[i], t.senders[i], kRays);
    ASSERT_TRUE(expected.fragile || expected.visibility == 1.0f)
        << "pair " << i << " (" << t.receivers[i] << ", " << t.senders[i]
        << ") left without rays, but the double rays give V " << expected.visibility;
  }
  EXPECT_GT(culled, static_cast<int>(count / 100));
  EXPECT_GT(traced, static_cast<int>(count / 20));
}

// V of the pairs left VISIBILITY_UNTRACED against the same rays in double (the grid scene's
// centre quads hide many pairs partly), for ray counts below, at and above the lanes per
// candidate (kRayLanes). Every pair is left untraced but a sixth,
// which must keep its V; pairs that cannot exchange light are traced too (their rays do not all
// count). V must be the same fraction exactly, except on pairs with a fragile ray (fragile_ray),
// which must be rare.
TEST_F(HierarchicalKernel, CandidateVisibilityMatchesTheDoubleRays) {
  const TracedCase t(CandidateCase(6006, 12000));
  const size_t count = t.count();
  Random random(6006);
  std::vector<cl_float> given(count);
  for (cl_float& v : given) v = random.uniform() < 1.0 / 6.0 ? 0.5f : kVisibilityUntraced;
  ClRuntime& runtime = shared_runtime();
  cl::Kernel kernel =
      make_kernel(build_program(runtime, "hierarchy_links.cl"), "candidate_visibility");
  const NodeBuffers nodes(runtime, t.c.values);
  const DeviceBvh device_bvh(runtime, &t.bvh);
  const cl::Buffer receivers_buffer = upload(runtime, t.receivers);
  const cl::Buffer senders_buffer = upload(runtime, t.senders);
  // The count is the launch's (no round's counts to read).
  const cl::Buffer no_counts = upload(runtime, std::vector<cl_uint>{kUintPoison});
  for (const int rays : {5, kRayLanes, 37}) {
    SCOPED_TRACE(std::to_string(rays) + " rays");
    const cl::Buffer visibilities = upload(runtime, given);
    int next = set_args(kernel, 0, cl_int(count), no_counts, cl_int(-1), receivers_buffer,
                        senders_buffer, cl_int(rays));
    set_args(kernel, device_bvh.bind(kernel, nodes.bind_mesh(kernel, next)), visibilities);
    runtime.launch(kernel, "test", cl::NDRange(round_up(count * kRayLanes, kGroupSize)),
                   cl::NDRange(kGroupSize));
    const std::vector<cl_float> device = download<cl_float>(runtime, visibilities, count);
    if (rays == kRayLanes) {
      // Over the same bound with the candidates of count / 8 refined links (from the round's
      // counts, as behind a read): those get the same V, the rest stay untraced.
      const cl::Buffer fewer = upload(runtime, given);
      const cl::Buffer counts = upload(runtime, std::vector<cl_uint>{cl_uint(count / 8)});
      next = set_args(kernel, 0, cl_int(count), counts, cl_int(0), receivers_buffer, senders_buffer,
                      cl_int(rays));
      set_args(kernel, device_bvh.bind(kernel, nodes.bind_mesh(kernel, next)), fewer);
      runtime.launch(kernel, "test", cl::NDRange(round_up(count * kRayLanes, kGroupSize)),
                     cl::NDRange(kGroupSize));
      const std::vector<cl_float> partly = download<cl_float>(runtime, fewer, count);
      const size_t candidates = HR_CHILD_COUNT * (count / 8);
      for (size_t i = 0; i < count; ++i) {
        ASSERT_TRUE(same_bits(partly[i], i < candidates ? device[i] : given[i])) << "pair " << i;
      }
    }

    int traced = 0, fragile = 0, wrong = 0, partial = 0, hidden = 0, some_counted = 0,
        none_counted = 0, counting_matters = 0;
    for (size_t i = 0; i < count && wrong < 10; ++i) {
      if (!same_bits(given[i], kVisibilityUntraced)) {
        ASSERT_TRUE(same_bits(device[i], given[i]))
            << "pair " << i << " not to trace has V " << device[i];
        continue;
      }
      ++traced;
      const RayCount expected =
          reference_visibility(t.c.geometry, t.bvh, t.c.scene, t.receivers[i], t.senders[i], rays);
      ASSERT_TRUE(device[i] >= 0.0f && device[i] <= 1.0f) << "pair " << i << ": V " << device[i];
      if (expected.fragile) {
        ++fragile;
        continue;
      }
      partial += expected.visibility > 0.0f && expected.visibility < 1.0f;
      hidden += expected.visibility == 0.0f;
      some_counted += expected.counted > 0 && expected.counted < rays;
      none_counted += expected.counted == 0;
      counting_matters += expected.counting_matters;
      if (!same_bits(device[i], expected.visibility)) {
        ++wrong;
        ADD_FAILURE() << "pair " << i << " (" << t.receivers[i] << ", " << t.senders[i]
                      << "): device " << device[i] << ", double " << expected.visibility << " ("
                      << expected.counted << " of " << rays << " rays counted)";
      }
    }
    EXPECT_LE(fragile, traced / 100);
    if (rays != kRayLanes) continue;
    // Not trivial: partly and wholly hidden pairs, pairs whose rays count in part or not at all.
    EXPECT_GT(partial, traced / 20);
    EXPECT_GT(hidden, traced / 50);
    EXPECT_GT(some_counted, traced / 20);
    EXPECT_GT(none_counted, traced / 20);
    EXPECT_GE(counting_matters, 5);
  }
}

// ---------------------------------------------------------------------------------------------
// One refine round's compaction: scan_placements (the placements and their prefix sum by
// blocks), scan_segment_sizes (the next segment sizes and theirs), scatter_links.

// A link in the next arrays with the decision of the next round; F and V by their bits, since
// they are copied, not computed.
struct PlacedLink {
  int receiver = 0, sender = 0;
  uint32_t form_factor = 0, visibility = 0;
  int decision = HR_KEEP;
  auto key() const { return std::tie(receiver, sender, form_factor, visibility, decision); }
  bool operator<(const PlacedLink& o) const { return key() < o.key(); }
  bool operator==(const PlacedLink& o) const { return key() == o.key(); }
};

std::ostream& operator<<(std::ostream& out, const PlacedLink& l) {
  float f, v;
  std::memcpy(&f, &l.form_factor, sizeof f);
  std::memcpy(&v, &l.visibility, sizeof v);
  return out << "(" << l.receiver << " <- " << l.sender << ", F " << f << ", V " << v
             << ", decision " << l.decision << ")";
}

// A forest as parents and first children, children contiguous after their parents.
struct Tree {
  explicit Tree(int roots) : parent(roots, -1), first_child(roots, -1) {}
  int size() const { return static_cast<int>(parent.size()); }
  bool is_leaf(int n) const { return first_child[n] < 0; }
  void split(int n) {
    first_child[n] = size();
    for (int c = 0; c < HR_CHILD_COUNT; ++c) {
      parent.push_back(n);
      first_child.push_back(-1);
    }
  }
  std::vector<int> parent, first_child;
};

// The state after decide_links, the scan of the refined flags and split_nodes of a round, with
// F and V of the candidates as candidate_form_factors and candidate_visibility would leave
// them: a random forest of several levels (150 roots, 120 earlier splits), up to 12 links per
// old node to random old senders, a third of the old leaves split in this round, and random
// decisions that name only nodes with children (old ones, or those split now). About a third
// of the candidates have F 0 or V 0, so they do not survive. The nodes have random B, E, areas
// and levels for the oracle on the new links (the next round's), which refines about a third
// of them; a surviving candidate whose power lies within 1e-4 of its threshold is drawn again,
// so float and double do not tie.
struct RoundCase {
  explicit RoundCase(uint32_t seed) : tree(150) {
    Random random(seed);
    tree.split(0);  // parent 0 is a parent like any other
    for (int done = 1; done < 120;) {
      const int n = static_cast<int>(random.below(tree.size()));
      if (tree.is_leaf(n)) {
        tree.split(n);
        ++done;
      }
    }
    old_nodes = tree.size();
    for (int n = 0; n < old_nodes; ++n) {
      link_begin.push_back(static_cast<int>(receivers.size()));
      const int count = static_cast<int>(random.below(13));
      link_count.push_back(count);
      for (int j = 0; j < count; ++j) {
        const int s = (n + 1 + static_cast<int>(random.below(old_nodes - 1))) % old_nodes;
        receivers.push_back(n);
        senders.push_back(s);
        form_factors.push_back(static_cast<float>(random.uniform(0.01, 0.5)));
        visibilities.push_back(
            random.uniform() < 0.6 ? 1.0f : static_cast<float>(random.uniform(0.1, 0.9)));
      }
    }
    for (int n = 0; n < old_nodes; ++n) {
      if (tree.is_leaf(n) && random.uniform() < 1.0 / 3.0) tree.split(n);
    }
    // split_nodes gives the new children empty segments at 0.
    link_begin.resize(tree.size(), 0);
    link_count.resize(tree.size(), 0);
    const size_t links = receivers.size();
    refined_slots.assign(links + 1, 0);
    for (size_t k = 0; k < links; ++k) {
      std::vector<int> splits;
      if (!tree.is_leaf(receivers[k])) splits.push_back(HR_SPLIT_RECEIVER);
      if (!tree.is_leaf(senders[k])) splits.push_back(HR_SPLIT_SENDER);
      const bool keep = splits.empty() || random.uniform() < 0.3;
      decisions.push_back(
          static_cast<cl_uchar>(keep ? HR_KEEP : splits[random.below(splits.size())]));
      refined_slots[k + 1] = refined_slots[k] + (decisions[k] != HR_KEEP);
    }
    for (int n = 0; n < tree.size(); ++n) {
      radiosity.push_back(
          float4_of({random.uniform(0.1, 5), random.uniform(0.1, 5), random.uniform(0.1, 5)}));
      emission.push_back(random.uniform() < 0.2 ? float4_of({random.uniform(0.5, 5), 0.0, 0.0})
                                                : float4_of(glm::dvec3(0.0)));
      areas.push_back(static_cast<float>(std::pow(10.0, random.uniform(-3, 0))));
      levels.push_back(static_cast<int>(random.below(kMaxDepth + 1)));
    }
    for (size_t k = 0; k < links; ++k) {
      if (decisions[k] == HR_KEEP) continue;
      const int r = receivers[k], s = senders[k];
      const bool split_sender = decisions[k] == HR_SPLIT_SENDER;
      for (int child = 0; child < HR_CHILD_COUNT; ++child) {
        const int receiver = split_sender ? r : tree.first_child[r] + child;
        const int sender = split_sender ? tree.first_child[s] + child : s;
        candidate_receivers.push_back(receiver);
        candidate_senders.push_back(sender);
        const float visibility =
            random.uniform() < 0.2
                ? 0.0f
                : (random.uniform() < 0.5 ? 1.0f : static_cast<float>(random.uniform(0.1, 0.9)));
        const double threshold = visibility < 1.0f ? kShadowEps : kEps;
        float form_factor;
        do {
          form_factor =
              random.uniform() < 0.2 ? 0.0f : static_cast<float>(random.uniform(0.001, 0.3));
        } while (form_factor > 0.0f &&
                 std::abs(power(receiver, sender, form_factor) - threshold) <= 1e-4 * threshold);
        candidate_form_factors.push_back(form_factor);
        candidate_visibilities.push_back(visibility);
      }
    }
  }
  // B_s F A_r in double, what the oracle compares with its thresholds.
  double power(int receiver, int sender, float form_factor) const {
    const cl_float4& b = radiosity[sender];
    return (double(b.s[0]) + b.s[1] + b.s[2]) * form_factor * double(areas[receiver]);
  }
  // The next round's decision of a new link, by the double oracle.
  int oracle(int receiver, int sender, float form_factor, float visibility) const {
    const auto splittable = [&](int n) {
      return !tree.is_leaf(n) || hr_may_split(levels[n], double(areas[n]), kMaxDepth, kMinArea);
    };
    const cl_float4& b = radiosity[sender];
    const cl_float4& e = emission[sender];
    return hr_refine(double(b.s[0]) + b.s[1] + b.s[2], double(e.s[0]) + e.s[1] + e.s[2] > 0.0,
                     double(form_factor), double(visibility), double(areas[receiver]),
                     double(areas[sender]), splittable(receiver), splittable(sender), double(kEps),
                     double(kShadowEps));
  }
  size_t links() const { return receivers.size(); }
  size_t candidates() const { return candidate_form_factors.size(); }

  // The oracle's thresholds for the next round.
  static constexpr float kEps = 0.05f, kShadowEps = 0.01f, kMinArea = 0.01f;
  static constexpr int kMaxDepth = 6;

  Tree tree;
  int old_nodes = 0;
  std::vector<cl_int> link_begin, link_count, receivers, senders;
  std::vector<cl_float> form_factors, visibilities;
  std::vector<cl_uchar> decisions;
  std::vector<cl_uint> refined_slots;
  std::vector<cl_float4> radiosity, emission;
  std::vector<cl_float> areas;
  std::vector<cl_int> levels;
  // The four candidates of each refined link, at 4 * its slot, as replacement_form_factors
  // pairs them (tested on its own), with the F and V of the form-factor and visibility kernels.
  std::vector<cl_int> candidate_receivers, candidate_senders;
  std::vector<cl_float> candidate_form_factors, candidate_visibilities;
};

// The CPU rule of a round (Refiner::relink): a node's next segment holds its kept links and, for
// each of its links that splits the sender, the surviving links to the sender's children (its
// own links), then the surviving links its parent's split-receiver links push down to it.
struct ExpectedRound {
  explicit ExpectedRound(const RoundCase& c)
      : own(c.tree.size()), pushed(c.tree.size()), split_wanted(c.tree.size(), 0) {
    const auto survives = [&](size_t candidate) {
      return c.candidate_form_factors[candidate] > 0.0f &&
             c.candidate_visibilities[candidate] > 0.0f;
    };
    // A new link, with the next round's decision; a leaf that decision splits is flagged.
    const auto placed = [&](size_t candidate) {
      const int r = c.candidate_receivers[candidate], s = c.candidate_senders[candidate];
      const float f = c.candidate_form_factors[candidate];
      const float v = c.candidate_visibilities[candidate];
      const int decision = c.oracle(r, s, f, v);
      refined += decision != HR_KEEP;
      if (decision == HR_SPLIT_RECEIVER && c.tree.is_leaf(r)) split_wanted[r] = 1;
      if (decision == HR_SPLIT_SENDER && c.tree.is_leaf(s)) split_wanted[s] = 1;
      return PlacedLink{r, s, bits_of(f), bits_of(v), decision};
    };
    for (size_t k = 0; k < c.links(); ++k) {
      const int r = c.receivers[k], s = c.senders[k];
      // s0 own, s1-s4 pushed to child 0-3, s5-s7 unused.
      placements.push_back(c.decisions[k] == HR_KEEP);
      placements.insert(placements.end(), 7, 0u);
      if (c.decisions[k] == HR_KEEP) {
        own[r].push_back({r, s, bits_of(c.form_factors[k]), bits_of(c.visibilities[k]), HR_KEEP});
        continue;
      }
      for (int child = 0; child < HR_CHILD_COUNT; ++child) {
        const size_t candidate = HR_CHILD_COUNT * c.refined_slots[k] + child;
        if (!survives(candidate)) continue;
        if (c.decisions[k] == HR_SPLIT_SENDER) {
          ++placements[8 * k];
          own[r].push_back(placed(candidate));
        } else {
          ++placements[8 * k + 1 + child];
          pushed[c.candidate_receivers[candidate]].push_back(placed(candidate));
        }
      }
    }
    for (auto* lists : {&own, &pushed}) {
      for (std::vector<PlacedLink>& list : *lists) std::sort(list.begin(), list.end());
    }
  }
  std::vector<cl_uint> placements;  // 8 per link, a uint8 each, as scan_placements counts them
  std::vector<std::vector<PlacedLink>> own, pushed;
  // The next round's: the new links it refines, and the leaves it splits.
  cl_uint refined = 0;
  std::vector<cl_uint> split_wanted;
};

// scan_placements' packed sums (two uints each: s0 in 12 bits, s1 and s2 in 10 each; s3 and s4
// in 10 each) as 8 counts each, s5 to s7 zero.
std::vector<cl_uint> unpacked_placements(const std::vector<cl_uint>& packed) {
  std::vector<cl_uint> counts;
  for (size_t i = 0; i + 1 < packed.size(); i += 2) {
    const cl_uint x = packed[i], y = packed[i + 1];
    counts.insert(counts.end(),
                  {x & 0xfffu, (x >> 12) & 0x3ffu, x >> 22, y & 0x3ffu, y >> 10, 0u, 0u, 0u});
  }
  return counts;
}

// The arrays scatter_links writes.
struct NextLinks {
  cl::Buffer receivers, senders, form_factors, visibilities, decisions, refined_slots,
      refined_links;
};

// The chain on the device, checked at each step against ExpectedRound: the candidates, the
// placement counts, the segment sizes, and the next link arrays, whose segments
// [next_begin[n], + next_count[n]) are contiguous, hold only links received by n, and hold the
// multiset of n's own links followed by the multiset of those pushed down to it; kept links
// keep F and V and stay kept, new ones carry their candidate's F and V and the next round's
// decision, with their refined slots, the leaves to split and the next round's counters.
TEST_F(HierarchicalKernel, RefineRoundCompactionPlacesEverySurvivingLink) {
  const RoundCase c(7007);
  const ExpectedRound expected(c);
  const size_t links = c.links(), nodes = c.tree.size();
  // Several scan blocks, every decision, and children that have links of their own and also
  // get links pushed down from their parent.
  ASSERT_GT(links, 2 * 512u);
  int keeps = 0, sender_splits = 0, receiver_splits = 0, mixed = 0;
  for (cl_uchar d : c.decisions) {
    keeps += d == HR_KEEP;
    sender_splits += d == HR_SPLIT_SENDER;
    receiver_splits += d == HR_SPLIT_RECEIVER;
  }
  for (size_t n = 0; n < nodes; ++n) {
    mixed += !expected.own[n].empty() && !expected.pushed[n].empty();
  }
  ASSERT_GT(keeps, 100);
  ASSERT_GT(sender_splits, 100);
  ASSERT_GT(receiver_splits, 100);
  ASSERT_GT(mixed, 20);

  ClRuntime& runtime = shared_runtime();
  const cl::Program program = build_program(runtime, "hierarchy_refine.cl");
  cl::Kernel scan_placements = make_kernel(program, "scan_placements");
  cl::Kernel scan_segment_sizes = make_kernel(program, "scan_segment_sizes");
  cl::Kernel scatter_links = make_kernel(program, "scatter_links");
  const cl::Buffer receivers = upload(runtime, c.receivers);
  const cl::Buffer senders = upload(runtime, c.senders);
  const cl::Buffer form_factors = upload(runtime, c.form_factors);
  const cl::Buffer visibilities = upload(runtime, c.visibilities);
  const cl::Buffer decisions = upload(runtime, c.decisions);
  const cl::Buffer refined_slots = upload(runtime, c.refined_slots);
  const cl::Buffer parents = upload(runtime, c.tree.parent);
  const cl::Buffer first_child = upload(runtime, c.tree.first_child);
  const cl::Buffer link_begin = upload(runtime, c.link_begin);
  const cl::Buffer link_count = upload(runtime, c.link_count);

  const cl::Buffer candidate_receivers = upload(runtime, c.candidate_receivers);
  const cl::Buffer candidate_senders = upload(runtime, c.candidate_senders);

  const cl::Buffer candidate_form_factors = upload(runtime, c.candidate_form_factors);
  const cl::Buffer candidate_visibilities = upload(runtime, c.candidate_visibilities);
  // The placements' prefix sum within each block of 512 links (at `links` too), and each
  // block's total.
  const size_t blocks = DeviceScan::blocks(links);
  const cl::Buffer placement_slots = poisoned(runtime, 2 * (links + 1), kUintPoison);
  const cl::Buffer placement_totals = poisoned(runtime, 2 * blocks, kUintPoison);
  set_args(scan_placements, 0, cl_uint(links), decisions, refined_slots, candidate_form_factors,
           candidate_visibilities, placement_slots, placement_totals);
  runtime.launch(scan_placements, "test", cl::NDRange(blocks * kGroupSize),
                 cl::NDRange(kGroupSize));
  constexpr size_t kBlock = 2 * kGroupSize;
  std::vector<cl_uint> expected_slots(8 * (links + 1), 0), expected_totals(8 * blocks, 0);
  std::array<cl_uint, 8> in_block{};
  for (size_t k = 0; k <= links; ++k) {
    if (k % kBlock == 0) in_block.fill(0);
    for (int lane = 0; lane < 8; ++lane) {
      expected_slots[8 * k + lane] = in_block[lane];
      if (k == links) continue;
      in_block[lane] += expected.placements[8 * k + lane];
      expected_totals[8 * (k / kBlock) + lane] += expected.placements[8 * k + lane];
    }
  }
  EXPECT_EQ(unpacked_placements(download<cl_uint>(runtime, placement_slots, 2 * (links + 1))),
            expected_slots);
  EXPECT_EQ(unpacked_placements(download<cl_uint>(runtime, placement_totals, 2 * blocks)),
            expected_totals);
  // Segments that cross blocks, whose placements add the totals between.
  int crossing = 0;
  for (size_t n = 0; n < nodes; ++n) {
    crossing += c.link_begin[n] / kBlock != (c.link_begin[n] + c.link_count[n]) / kBlock;
  }
  ASSERT_GE(crossing, 2);

  // The segment sizes, and their scan by blocks with the blocks' totals.
  const cl::Buffer next_count = poisoned(runtime, nodes, kIntPoison);
  const cl::Buffer segment_scan = poisoned(runtime, nodes + 1, kUintPoison);
  const size_t segment_blocks = DeviceScan::blocks(nodes);
  ASSERT_GT(segment_blocks, 2u) << "scatter_links adds the blocks before";
  const cl::Buffer segment_totals = poisoned(runtime, segment_blocks, kUintPoison);
  set_args(scan_segment_sizes, 0, cl_uint(nodes), parents, first_child, placement_slots,
           placement_totals, link_begin, link_count, next_count, segment_scan, segment_totals);
  runtime.launch(scan_segment_sizes, "test", cl::NDRange(segment_blocks * kGroupSize),
                 cl::NDRange(kGroupSize));
  const std::vector<cl_int> sizes = download<cl_int>(runtime, next_count, nodes);
  for (size_t n = 0; n < nodes; ++n) {
    ASSERT_EQ(sizes[n], static_cast<int>(expected.own[n].size() + expected.pushed[n].size()))
        << "next segment size of node " << n;
  }
  std::vector<cl_int> expected_begins(nodes + 1, 0);
  std::partial_sum(sizes.begin(), sizes.end(), expected_begins.begin() + 1);
  const std::vector<cl_uint> scanned = download<cl_uint>(runtime, segment_scan, nodes + 1);
  const std::vector<cl_uint> totals = download<cl_uint>(runtime, segment_totals, segment_blocks);
  for (size_t n = 0; n < nodes; ++n) {
    const int block_start = expected_begins[n / kBlock * kBlock];
    ASSERT_EQ(scanned[n], cl_uint(expected_begins[n] - block_start)) << "node " << n;
  }
  EXPECT_EQ(scanned[nodes], kUintPoison) << "no total after the blocks";
  for (size_t b = 0; b < segment_blocks; ++b) {
    ASSERT_EQ(totals[b], cl_uint(expected_begins[std::min(nodes, (b + 1) * kBlock)] -
                                 expected_begins[b * kBlock]))
        << "block " << b;
  }
  const size_t total = expected_begins[nodes];

  const cl::Buffer next_receivers = poisoned(runtime, total, kIntPoison);
  const cl::Buffer next_senders = poisoned(runtime, total, kIntPoison);
  const cl::Buffer next_form_factors = poisoned(runtime, total, kPoison);
  const cl::Buffer next_visibilities = poisoned(runtime, total, kPoison);
  const cl::Buffer next_decisions = poisoned(runtime, total, kBytePoison);
  const cl::Buffer next_refined_slots = poisoned(runtime, total, kUintPoison);
  const cl::Buffer refined_links = poisoned(runtime, total, kIntPoison);
  const cl::Buffer radiosity = upload(runtime, c.radiosity);
  const cl::Buffer emission = upload(runtime, c.emission);
  const cl::Buffer areas = upload(runtime, c.areas);
  const cl::Buffer levels = upload(runtime, c.levels);
  // The flags are set only; split_nodes leaves them cleared for the round.
  const cl::Buffer split_wanted = poisoned(runtime, nodes, cl_uint(0));
  // This round's counters at 0 and 1 (reset), the next round's after the level sizes.
  constexpr int kNextCounters = kRoundLevelsAt + kLevelCount;
  std::vector<cl_uint> counts(kNextCounters + 2, 9);
  counts[0] = 17;
  counts[1] = 5;
  counts[2] = kUintPoison;
  counts[kNextCounters] = counts[kNextCounters + 1] = 0;
  const cl::Buffer round_counts = upload(runtime, counts);
  const cl::Buffer next_begin = poisoned(runtime, nodes + 1, kIntPoison);
  // Over the links and the next segment starts, as hierarchical_opencl.cpp launches it.
  const auto scatter = [&](cl::Kernel& kernel, const cl::Buffer& starts, int blocks,
                           const cl::Buffer& begins_out, const cl::Buffer& counts_buffer,
                           const NextLinks& out) {
    launch(kernel, std::max(links, nodes + 1), cl_int(links), receivers, senders, form_factors,
           visibilities, decisions, refined_slots, candidate_receivers, candidate_senders,
           candidate_form_factors, candidate_visibilities, placement_slots, placement_totals,
           link_begin, link_count, starts, segment_totals, cl_int(blocks), begins_out,
           out.receivers, out.senders, out.form_factors, out.visibilities, cl_int(nodes), cl_int(0),
           radiosity, emission, areas, levels, first_child, RoundCase::kEps, RoundCase::kShadowEps,
           RoundCase::kMinArea, cl_int(RoundCase::kMaxDepth), split_wanted, counts_buffer,
           cl_int(kNextCounters), out.decisions, out.refined_slots, out.refined_links);
  };
  const NextLinks next{next_receivers, next_senders,       next_form_factors, next_visibilities,
                       next_decisions, next_refined_slots, refined_links};
  scatter(scatter_links, segment_scan, static_cast<int>(segment_blocks), next_begin, round_counts,
          next);
  const std::vector<cl_int> begins = download<cl_int>(runtime, next_begin, nodes + 1);
  ASSERT_EQ(begins, expected_begins) << "the next segment starts, their sum last";
  // This round's counters reset, the next link count, the next round's counts; the change of B
  // and the level sizes untouched.
  std::vector<cl_uint> expected_counts = counts;
  expected_counts[0] = expected_counts[1] = 0;
  expected_counts[2] = static_cast<cl_uint>(total);
  expected_counts[kNextCounters] = expected.refined;
  expected_counts[kNextCounters + 1] =
      std::accumulate(expected.split_wanted.begin(), expected.split_wanted.end(), 0u);
  EXPECT_EQ(download<cl_uint>(runtime, round_counts, counts.size()), expected_counts);
  // Every branch of the next round's oracle is taken.
  EXPECT_GT(expected.refined, 200u);
  EXPECT_GT(expected_counts[kNextCounters + 1], 50u);
  EXPECT_EQ(download<cl_uint>(runtime, split_wanted, nodes), expected.split_wanted);

  const std::vector<cl_int> r = download<cl_int>(runtime, next_receivers, total);
  const std::vector<cl_int> s = download<cl_int>(runtime, next_senders, total);
  const std::vector<cl_float> f = download<cl_float>(runtime, next_form_factors, total);
  const std::vector<cl_float> v = download<cl_float>(runtime, next_visibilities, total);
  const std::vector<cl_uchar> d = download<cl_uchar>(runtime, next_decisions, total);
  // Each refined new link has one of the slots 0 .. refined - 1, and refined_links names it.
  const std::vector<cl_uint> slots = download<cl_uint>(runtime, next_refined_slots, total);
  const std::vector<cl_int> by_slot = download<cl_int>(runtime, refined_links, total);
  std::vector<int> slot_users(expected.refined, 0);
  for (size_t k = 0; k < total; ++k) {
    if (d[k] == HR_KEEP) {
      ASSERT_EQ(slots[k], kUintPoison) << "kept link " << k;
      continue;
    }
    ASSERT_LT(slots[k], expected.refined) << "refined link " << k;
    ++slot_users[slots[k]];
    ASSERT_EQ(by_slot[slots[k]], static_cast<int>(k)) << "the link of slot " << slots[k];
  }
  for (cl_uint slot = 0; slot < expected.refined; ++slot) ASSERT_EQ(slot_users[slot], 1);
  for (size_t n = 0; n < nodes; ++n) {
    SCOPED_TRACE("node " + std::to_string(n));
    ASSERT_EQ(begins[n + 1] - begins[n], sizes[n]);
    std::vector<PlacedLink> segment;
    for (int k = begins[n]; k < begins[n + 1]; ++k) {
      segment.push_back({r[k], s[k], bits_of(f[k]), bits_of(v[k]), d[k]});
    }
    const auto middle = segment.begin() + expected.own[n].size();
    std::vector<PlacedLink> own(segment.begin(), middle), pushed(middle, segment.end());
    std::sort(own.begin(), own.end());
    std::sort(pushed.begin(), pushed.end());
    ASSERT_EQ(own, expected.own[n]) << "the node's own links, first";
    ASSERT_EQ(pushed, expected.pushed[n]) << "the links pushed down from its parent, after them";
  }

  // The same next arrays, bit for bit: with the scan complete already (as DeviceScan::finish
  // leaves it when there are too many blocks for scatter_links to add), and with the blocks'
  // totals scanned one per run (SCATTER_SCANNED_BLOCKS of one block's size) rather than all in
  // the first run.
  cl::Kernel scatter_by_runs = make_kernel(
      runtime.build("hierarchy_refine_runs", program_source("hierarchy_refine.cl"),
                    kGroupOptions + " -DSCATTER_SCANNED_BLOCKS=" + std::to_string(kBlock)),
      "scatter_links");
  const cl::Buffer complete_scan = upload(runtime, expected_begins);
  for (const bool complete : {true, false}) {
    SCOPED_TRACE(complete ? "complete scan" : "one block total per run");
    const cl::Buffer begins_again = poisoned(runtime, nodes + 1, kIntPoison);
    const NextLinks again{
        poisoned(runtime, total, kIntPoison),  poisoned(runtime, total, kIntPoison),
        poisoned(runtime, total, kPoison),     poisoned(runtime, total, kPoison),
        poisoned(runtime, total, kBytePoison), poisoned(runtime, total, kUintPoison),
        poisoned(runtime, total, kIntPoison)};
    if (complete) {
      scatter(scatter_links, complete_scan, 0, begins_again, upload(runtime, counts), again);
    } else {
      scatter(scatter_by_runs, segment_scan, static_cast<int>(segment_blocks), begins_again,
              upload(runtime, counts), again);
    }
    EXPECT_EQ(download<cl_int>(runtime, begins_again, nodes + 1), expected_begins);
    EXPECT_EQ(download<cl_int>(runtime, again.receivers, total), r);
    EXPECT_EQ(download<cl_int>(runtime, again.senders, total), s);
    EXPECT_EQ(download<cl_uchar>(runtime, again.decisions, total), d);
    const std::vector<cl_float> f_again = download<cl_float>(runtime, again.form_factors, total);
    const std::vector<cl_float> v_again = download<cl_float>(runtime, again.visibilities, total);
    for (size_t k = 0; k < total; ++k) {
      ASSERT_TRUE(same_bits(f_again[k], f[k]) && same_bits(v_again[k], v[k])) << "link " << k;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// gather_links

// Random segments (laid out in a random order of the nodes, some empty, most up to 40 links, a
// few up to 200: longer than the lanes of a node many times over), F, V, B and rho, against
// gather() of the CPU solver on the same float values. Sums of positive float terms, each lane
// adding at most 25 and the lanes' sums a tree of depth 3: within some 30 ulps, 1e-5 relative.
// A second run gives the same bits.
TEST_F(HierarchicalKernel, GatherLinksMatchesTheCpuGatherAndRepeats) {
  constexpr double kRelative = 1e-5;
  Random random(8008);
  Hierarchy h(grid_scene(8008));
  split_randomly(h, random, 150, 4);
  const size_t nodes = h.size();
  std::vector<cl_float4> radiosity(nodes), reflectance(nodes);
  for (size_t n = 0; n < nodes; ++n) {
    radiosity[n] = float4_of({random.uniform(0, 5), random.uniform(0, 5), random.uniform(0, 5)});
    reflectance[n] =
        float4_of({random.uniform(0.05, 1), random.uniform(0.05, 1), random.uniform(0.05, 1)});
    h.radiosity[n] = dvec3_of(radiosity[n]);
    h.reflectance[n] = dvec3_of(reflectance[n]);
  }
  std::vector<size_t> order(nodes);
  std::iota(order.begin(), order.end(), size_t{0});
  for (size_t i = nodes; i > 1; --i) std::swap(order[i - 1], order[random.below(i)]);
  std::vector<cl_int> link_begin(nodes), link_count(nodes), senders;
  std::vector<cl_float> form_factors, visibilities;
  for (const size_t n : order) {
    link_begin[n] = static_cast<int>(senders.size());
    const double kind = random.uniform();
    link_count[n] = kind < 0.1 ? 0 : static_cast<int>(1 + random.below(kind < 0.97 ? 40 : 200));
    for (int j = 0; j < link_count[n]; ++j) {
      const int s = static_cast<int>(random.below(nodes));
      const float f = static_cast<float>(random.uniform(1e-4, 0.3));
      const float v = random.uniform() < 0.6 ? 1.0f : static_cast<float>(random.uniform(0.05, 1));
      senders.push_back(s);
      form_factors.push_back(f);
      visibilities.push_back(v);
      h.links[n].push_back({s, v, double(f)});
    }
  }
  gather(h, 1);

  ClRuntime& runtime = shared_runtime();
  cl::Kernel kernel = make_kernel(build_program(runtime, "hierarchy_solve.cl"), "gather_links");
  const cl::Buffer begin_buffer = upload(runtime, link_begin);
  const cl::Buffer count_buffer = upload(runtime, link_count);
  const cl::Buffer senders_buffer = upload(runtime, senders);
  const cl::Buffer form_factors_buffer = upload(runtime, form_factors);
  const cl::Buffer visibilities_buffer = upload(runtime, visibilities);
  const cl::Buffer radiosity_buffer = upload(runtime, radiosity);
  const cl::Buffer reflectance_buffer = upload(runtime, reflectance);
  std::vector<cl_float4> runs[2];
  for (std::vector<cl_float4>& run : runs) {
    const cl::Buffer gathered = poisoned(runtime, nodes, cl_float4(poison4()));
    launch(kernel, nodes * kGatherLanes, cl_int(nodes), begin_buffer, count_buffer, senders_buffer,
           form_factors_buffer, visibilities_buffer, radiosity_buffer, reflectance_buffer,
           gathered);
    run = download<cl_float4>(runtime, gathered, nodes);
  }
  for (size_t n = 0; n < nodes; ++n) {
    for (int c = 0; c < 3; ++c) {
      const double cpu = h.gathered[n][c];
      ASSERT_NEAR(runs[0][n].s[c], cpu, kRelative * cpu) << "node " << n << ", channel " << c;
      if (link_count[n] == 0) {
        ASSERT_TRUE(same_bits(runs[0][n].s[c], 0.0f)) << "node " << n << " has no links";
      }
    }
    ASSERT_TRUE(same_bits4(runs[1][n], runs[0][n])) << "node " << n << " differs on the second run";
  }
}

// ---------------------------------------------------------------------------------------------
// bucket_levels, pull_leaves, pull_level

// Where the change of B lies in a refine round's counts (ROUND_CHANGE_AT of the kernels).
constexpr int kRoundChangeAt = 3;

// group_sum of hierarchy_solve.cl on the host: each of kGroupSize lanes adds its stride of the
// values in order, then a fixed tree. Float additions in the kernel's order, so the same bits.
float group_sum_on_host(const std::vector<float>& values) {
  std::vector<float> partial(kGroupSize, 0.0f);
  for (size_t lane = 0; lane < kGroupSize; ++lane) {
    for (size_t i = lane; i < values.size(); i += kGroupSize) partial[lane] += values[i];
  }
  for (size_t span = kGroupSize / 2; span > 0; span >>= 1) {
    for (size_t lane = 0; lane < span; ++lane) partial[lane] += partial[lane + span];
  }
  return partial[0];
}

// A random hierarchy of 7 levels with random Bg and old B, emitters among its surfaces: the
// level lists made from its level sizes (which split_nodes keeps) hold each level's nodes from
// the level's start, and pull_leaves (the push folded in) then pull_level over the interior
// levels (one and two per launch) give B and the change of push_pull() on the CPU (on the same
// float values). Leaf B is E plus at most 7 Bg, interior B area-weighted means through at most
// 6 levels, all of positive terms: 1e-5 relative (some 30 float roundings). The change A sum
// |B_new - B_old|, summed over the leaves of each group of kGroupSize nodes, may cancel, so its
// tolerance is 1e-5 of A sum (B_new + B_old) over the group; the last pull_level sums the
// groups' changes into the round's counts in its fixed order (the same bits as on the host),
// and a launch over no nodes only sums.
TEST_F(HierarchicalKernel, LevelListsAndPushPullMatchTheCpu) {
  constexpr double kRelative = 1e-5;
  constexpr int kLevelCount = 16;  // as hierarchical_opencl.cpp lists them
  Random random(9009);
  Hierarchy h(grid_scene(9009));
  split_randomly(h, random, 300, 6);
  const size_t nodes = h.size();
  for (size_t n = 0; n < nodes; ++n) {
    h.gathered[n] = glm::dvec3{random.uniform(0, 1), random.uniform(0, 1), random.uniform(0, 1)};
    h.radiosity[n] = glm::dvec3{random.uniform(0, 3), random.uniform(0, 3), random.uniform(0, 3)};
  }
  // The CPU reference on the values the device gets.
  const NodeValues values = node_values(h);
  for (size_t n = 0; n < nodes; ++n) {
    h.area[n] = values.areas[n];
    h.emission[n] = dvec3_of(values.emission[n]);
    h.gathered[n] = dvec3_of(values.gathered[n]);
    h.radiosity[n] = dvec3_of(values.radiosity[n]);
  }
  const std::vector<glm::dvec3> old_radiosity = h.radiosity;
  const double cpu_change = push_pull(h);
  const int depth = *std::max_element(h.level.begin(), h.level.end());
  ASSERT_GE(depth, 5);
  const size_t dark = std::count(h.emission.begin(), h.emission.end(), glm::dvec3(0.0));
  ASSERT_TRUE(dark > 0 && dark < nodes) << "emitters and non-emitters";

  ClRuntime& runtime = shared_runtime();
  const cl::Program program = build_program(runtime, "hierarchy_solve.cl");
  cl::Kernel bucket_levels = make_kernel(program, "bucket_levels");
  cl::Kernel pull_leaves = make_kernel(program, "pull_leaves");
  cl::Kernel pull_level = make_kernel(program, "pull_level");
  const NodeBuffers buffers(runtime, values);
  std::vector<cl_uint> sizes(kLevelCount, 0);
  for (size_t n = 0; n < nodes; ++n) ++sizes[h.level[n]];
  std::vector<cl_uint> round_counts(kRoundLevelsAt, 7);
  round_counts.insert(round_counts.end(), sizes.begin(), sizes.end());
  const cl::Buffer counts = upload(runtime, round_counts);
  const cl::Buffer level_fill = upload(runtime, std::vector<cl_uint>(kLevelCount, 0));
  const cl::Buffer level_nodes = poisoned(runtime, nodes, kIntPoison);
  const cl::Buffer change = poisoned(runtime, nodes, kPoison);
  launch(bucket_levels, nodes, cl_int(nodes), buffers.levels, counts, level_fill, level_nodes);
  const std::vector<cl_int> listed = download<cl_int>(runtime, level_nodes, nodes);
  EXPECT_EQ(download<cl_uint>(runtime, level_fill, kLevelCount), sizes) << "counters used up";

  std::vector<cl_uint> starts(kLevelCount, 0);
  for (int l = 0, start = 0; l < kLevelCount; start += sizes[l], ++l) {
    starts[l] = start;
    std::vector<cl_int> expected;
    for (size_t n = 0; n < nodes; ++n) {
      if (h.level[n] == l) expected.push_back(static_cast<int>(n));
    }
    ASSERT_EQ(sizes[l], expected.size()) << "level " << l;
    std::vector<cl_int> got(listed.begin() + start, listed.begin() + start + sizes[l]);
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got, expected) << "the nodes of level " << l;
  }

  launch(pull_leaves, nodes, cl_int(nodes), buffers.parents, buffers.first_child, buffers.areas,
         buffers.emission, buffers.gathered, buffers.radiosity, change, level_fill);
  EXPECT_EQ(download<cl_uint>(runtime, level_fill, kLevelCount),
            std::vector<cl_uint>(kLevelCount, 0))
      << "pull_leaves leaves the counters zero for the next listing";
  const size_t groups = round_up(nodes, kGroupSize) / kGroupSize;
  ASSERT_GE(groups, 3u);
  // The deepest interior level alone, then two levels per launch, the last one alone if left;
  // the roots' launch sums the change.
  const auto pull = [&](int level, bool two_levels) {
    launch(pull_level, sizes[level], cl_int(starts[level]), cl_int(sizes[level]),
           cl_int(two_levels), level_nodes, buffers.first_child, buffers.areas, buffers.radiosity,
           cl_int(level == 0 ? groups : 0), change, counts);
  };
  pull(depth - 1, false);
  int interior = depth - 1;
  for (; interior >= 2; interior -= 2) pull(interior - 2, true);
  if (interior == 1) pull(0, false);
  const std::vector<cl_float4> radiosity = download<cl_float4>(runtime, buffers.radiosity, nodes);
  const std::vector<cl_float> group_changes = download<cl_float>(runtime, change, groups);
  std::vector<double> expected_changes(groups, 0.0), group_tolerances(groups, 0.0);
  for (size_t n = 0; n < nodes; ++n) {
    SCOPED_TRACE("node " + std::to_string(n));
    for (int c = 0; c < 3; ++c) {
      ASSERT_NEAR(radiosity[n].s[c], h.radiosity[n][c], kRelative * h.radiosity[n][c]) << c;
    }
    if (!h.is_leaf(static_cast<int>(n))) continue;
    double expected = 0.0, scale = 0.0;
    for (int c = 0; c < 3; ++c) {
      expected += std::abs(h.radiosity[n][c] - old_radiosity[n][c]);
      scale += h.radiosity[n][c] + old_radiosity[n][c];
    }
    expected_changes[n / kGroupSize] += expected * h.area[n];
    group_tolerances[n / kGroupSize] += scale * kRelative * h.area[n];
  }
  double change_tolerance = 0.0;
  for (size_t g = 0; g < groups; ++g) {
    ASSERT_NEAR(group_changes[g], expected_changes[g], group_tolerances[g]) << "group " << g;
    change_tolerance += group_tolerances[g];
  }
  const float summed = group_sum_on_host(group_changes);
  EXPECT_NEAR(summed, cpu_change, change_tolerance);
  const auto change_in_counts = [&] {
    const std::vector<cl_uint> after = download<cl_uint>(runtime, counts, round_counts.size());
    for (int i = 0; i < static_cast<int>(after.size()); ++i) {
      if (i != kRoundChangeAt) {
        EXPECT_EQ(after[i], round_counts[i]) << "count " << i;
      }
    }
    float value = 0.0f;
    std::memcpy(&value, &after[kRoundChangeAt], sizeof value);
    return value;
  };
  EXPECT_TRUE(same_bits(change_in_counts(), summed));

  // Without interior levels: a launch over no nodes sums a fresh change and pulls nothing.
  std::vector<cl_float> fresh(groups);
  for (cl_float& v : fresh) v = static_cast<float>(random.uniform(0, 2));
  const cl::Buffer fresh_change = upload(runtime, fresh);
  launch(pull_level, 0, cl_int(0), cl_int(0), cl_int(0), level_nodes, buffers.first_child,
         buffers.areas, buffers.radiosity, cl_int(groups), fresh_change, counts);
  EXPECT_TRUE(same_bits(change_in_counts(), group_sum_on_host(fresh)));
  const std::vector<cl_float4> unchanged = download<cl_float4>(runtime, buffers.radiosity, nodes);
  for (size_t n = 0; n < nodes; ++n) {
    ASSERT_TRUE(same_bits4(unchanged[n], radiosity[n])) << "node " << n;
  }
}

}  // namespace
}  // namespace radiosity
