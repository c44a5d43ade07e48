// Tests of the device hierarchical-radiosity kernels one at a time (prefix sums, the oracle,
// splits, candidate links and their settling, the merge of an iteration's added links, gather,
// the column sums, push/pull), each against a double CPU reference on random inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <glm/geometric.hpp>
#include <map>
#include <numeric>
#include <ostream>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "cl/kernel_source.h"
#include "mesh/hierarchy.h"
#include "opencl_test_support.h"
#include "scene/scene.h"
#include "scene/scene_file.h"
#include "shared/ambient_correction.h"
#include "shared/hierarchical_link.h"
#include "shared/hierarchy_geometry.h"
#include "shared/sampling.h"
#include "solve/cpu/hierarchical.h"
#include "solve/cpu/hierarchy_steps.h"
#include "solve/opencl/device_bvh.h"
#include "solve/opencl/device_hierarchy.h"
#include "solve/opencl/device_scan.h"
#include "solve/opencl/hierarchy_kernels.h"
#include "solve/opencl/kernel_setup.h"
#include "solve/opencl/kernel_signatures.h"
#include "solve/scene_form_factors.h"
#include "util/numbers.h"
#include "visibility/bvh.h"

namespace radiosity {
namespace {

using namespace test_support;

constexpr cl_uint kUintPoison = 0xDEADBEEFu;
constexpr cl_uchar kBytePoison = 0xAB;
// Where the level sizes start in a refine round's counts (ROUND_LEVELS_AT of the kernels).
constexpr int kRoundLevelsAt = 4;
// Where the links the iteration's rounds added are counted (ROUND_ADDED_AT).
constexpr int kRoundAddedAt = 2;
// The levels they count (LEVEL_COUNT of the kernels, by default), after which the second pair
// of a round's counters lies.
constexpr int kLevelCount = 16;
// The fixed point of the column sums (COLUMN_FIXED_POINT of hierarchy_solve.cl; the sum_columns
// test checks that the kernels define it so): a column sum of c is held as round(c * it).
constexpr double kColumnFixedPoint = 4194304.0;

cl_uint column_fixed_point_of(double column_sum) {
  return static_cast<cl_uint>(std::llround(column_sum * kColumnFixedPoint));
}

// The work-items of a launch over `count` items in groups of kGroupSize (BoundKernel::launch's
// local size), as HierarchyDevice::launch takes them.
size_t launch_size(size_t count) { return round_up(std::max<size_t>(count, 1), kGroupSize); }

glm::dvec3 dvec3_of(const cl_float4& v) { return glm::dvec3(v.s[0], v.s[1], v.s[2]); }

cl_float4 poison4() { return {{kPoison, kPoison, kPoison, kPoison}}; }

uint32_t bits_of(float f) {
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  return bits;
}

// ---------------------------------------------------------------------------------------------
// Inputs: random planar polygons (random_polygon of opencl_test_support.h) and random
// quadtrees over them.

// Triangles and quads, one per cell of a 3 x 3 x 3 grid of unit cells around the origin (so
// none intersect and every coordinate is below 1.5 in magnitude), the cells of the centre cross
// holding seven large quads that hide many pairs partly.
Scene grid_scene(uint32_t seed) {
  Random random(seed);
  Scene scene;
  scene.source = "grid scene " + std::to_string(seed);
  scene.materials = random_scene_materials();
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
// every node): float values, 4 corners per node with a triangle's last corner repeated; the
// ambient gains with the row scale in w, what the node sends with its column scale t in w, t
// times the ambient gain (w 0), the column sums in fixed point.
struct NodeValues {
  std::vector<cl_float4> corners, normals, centroids, reflectance, emission, radiosity, gathered;
  std::vector<cl_int> corner_counts, surfaces, parents, first_child, levels;
  std::vector<cl_float> areas, scene_form_factors;
  std::vector<cl_float4> ambient_gains, sent, sent_gains;
  std::vector<cl_uint> column_sums;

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
    scene_form_factors.resize(count, kPoison);
    for (auto* v : {&ambient_gains, &sent, &sent_gains}) v->resize(count, poison4());
    column_sums.resize(count, kUintPoison);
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
    v.scene_form_factors.push_back(static_cast<float>(h.scene_form_factor[n]));
    v.ambient_gains.push_back(float4_of(h.ambient_gain[n], h.row_scale[n]));
    v.sent.push_back(float4_of(h.sent[n], h.sent_scale[n]));
    v.sent_gains.push_back(float4_of(h.sent_gain[n], h.own_scale[n]));
    v.column_sums.push_back(column_fixed_point_of(h.column_sum[n]));
  }
  return v;
}

// Candidate pairs on the device, under the names the candidate kernels give them.
struct CandidatePairs {
  CandidatePairs(ClRuntime& runtime, const std::vector<cl_int>& receivers,
                 const std::vector<cl_int>& senders)
      : candidate_receivers(upload(runtime, receivers)),
        candidate_senders(upload(runtime, senders)) {}
  DeviceBuffer<cl_int> candidate_receivers, candidate_senders;
};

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
        levels(upload(runtime, v.levels)),
        scene_form_factors(upload(runtime, v.scene_form_factors)),
        ambient_gains(upload(runtime, v.ambient_gains)),
        sent(upload(runtime, v.sent)),
        sent_gains(upload(runtime, v.sent_gains)),
        column_sums(upload(runtime, v.column_sums)) {}

  // The mesh's arrays alone, under MESH_ARGS' names (shared/kernel_args.h), for
  // BoundKernel::set_from where the other node arrays must not be bound by their names.
  struct Mesh {
    DeviceBuffer<cl_float4> corners;
    DeviceBuffer<cl_int> corner_counts;
    DeviceBuffer<cl_float4> normals, centroids;
    DeviceBuffer<cl_float> areas;
    DeviceBuffer<cl_int> surfaces;
  };
  Mesh mesh() const { return {corners, corner_counts, normals, centroids, areas, surfaces}; }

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
    v.scene_form_factors = download<cl_float>(runtime, scene_form_factors, count);
    v.ambient_gains = download<cl_float4>(runtime, ambient_gains, count);
    v.sent = download<cl_float4>(runtime, sent, count);
    v.sent_gains = download<cl_float4>(runtime, sent_gains, count);
    v.column_sums = download<cl_uint>(runtime, column_sums, count);
    return v;
  }

  // Under NODE_ARGS' names, so that BoundKernel::set_from binds them.
  DeviceBuffer<cl_float4> corners;
  DeviceBuffer<cl_int> corner_counts;
  DeviceBuffer<cl_float4> normals, centroids;
  DeviceBuffer<cl_float> areas;
  DeviceBuffer<cl_int> surfaces;
  DeviceBuffer<cl_float4> reflectance, emission, radiosity, gathered;
  DeviceBuffer<cl_int> parents, first_child, levels;
  DeviceBuffer<cl_float> scene_form_factors;
  DeviceBuffer<cl_float4> ambient_gains, sent, sent_gains;
  DeviceBuffer<cl_uint> column_sums;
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

// The leaves flagged to split counted per block of split_counts (SPLIT_BLOCK nodes), over
// `blocks` blocks: what the oracle leaves beside its flags.
std::vector<cl_uint> split_counts_of(const std::vector<cl_uint>& flags, size_t blocks) {
  std::vector<cl_uint> counts(blocks, 0);
  for (size_t n = 0; n < flags.size(); ++n) {
    counts.at(n / DeviceHierarchy::kSplitBlock) += flags[n];
  }
  return counts;
}

// The kept flags of links [0, count) scanned by blocks of 2 * kGroupSize as decide_links
// leaves them for the merge: each block's own exclusive prefix sum (`scan`, count + 1 values:
// at count where the last block ends, 0 when that is a block's end) and each block's total.
struct KeptBlocks {
  std::vector<cl_uint> scan, totals;
};

KeptBlocks kept_blocks_of(const std::vector<cl_uchar>& decisions, size_t count) {
  const size_t block = 2 * kGroupSize;
  KeptBlocks kept{std::vector<cl_uint>(count + 1, 0),
                  std::vector<cl_uint>(DeviceScan::blocks(count), 0)};
  cl_uint sum = 0;
  for (size_t k = 0; k < count; ++k) {
    if (k % block == 0) sum = 0;
    kept.scan[k] = sum;
    sum += decisions[k] == HR_KEEP;
    kept.totals[k / block] = sum;
  }
  kept.scan[count] = count % block == 0 ? 0 : sum;
  return kept;
}

// A program of the hierarchy kernels (hierarchy_kernels.cpp).
cl::Program hierarchy_program(ClRuntime& runtime, const std::string& file) {
  return runtime.build(file.substr(0, file.find('.')), program_source(file), kGroupOptions);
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
      scan(DeviceBuffer<cl_uint>(in_buffer), DeviceBuffer<cl_uint>(out), count);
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
// third of the nodes with children already. Decisions, the refined links by slot and
// split_wanted against hr_refine in double on the same (float) values. Links whose power lies
// within 1e-4 of their threshold are drawn again: the kernel's float power differs from the
// double one by a few 1e-7 relative, and must not tie. The launch covers more link slots than
// links; the links past the count are left as they were, with no slot, naming no leaf. The
// counters are the pair the kernel is told, the leaves to split counted once each; the other
// pair is left alone. The kept flags come scanned by blocks as the merge reads them, nothing
// written past the links' count.
TEST_F(HierarchicalKernel, DecideLinksMatchesTheDoubleOracle) {
  constexpr int kNodes = 400, kLinks = 6000, kCounted = 5500, kMaxDepth = 6;
  // The thresholds as the solver passes them: fractions of a radiated power (which
  // hr_threshold_power rounds to 8 bits: 37.3 to 37.25), here 3e-3 and 5e-4 in power.
  constexpr double kRadiatedPower = 37.3;
  const float eps_fraction = static_cast<float>(3e-3 / 37.25);
  const float shadow_fraction = static_cast<float>(5e-4 / 37.25);
  const double kEps = double(eps_fraction) * hr_threshold_power(kRadiatedPower);
  const double kShadowEps = double(shadow_fraction) * hr_threshold_power(kRadiatedPower);
  constexpr float kMinArea = 0.01f;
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
  BoundKernel<DecideLinks> decide(hierarchy_program(runtime, "hierarchy_refine.cl"));
  const DeviceBuffer<cl_int> receivers_buffer(upload(runtime, receivers));
  const DeviceBuffer<cl_int> senders_buffer(upload(runtime, senders));
  const DeviceBuffer<cl_float> form_factors_buffer(upload(runtime, form_factors));
  const DeviceBuffer<cl_float> visibilities_buffer(upload(runtime, visibilities));
  const DeviceBuffer<cl_float4> radiosity_buffer(upload(runtime, radiosity));
  const DeviceBuffer<cl_float4> emission_buffer(upload(runtime, emission));
  const DeviceBuffer<cl_float> areas_buffer(upload(runtime, areas));
  const DeviceBuffer<cl_int> levels_buffer(upload(runtime, levels));
  const DeviceBuffer<cl_int> first_child_buffer(upload(runtime, first_child));
  const DeviceBuffer<cl_float> radiated_power(
      upload(runtime, std::vector<cl_float>{static_cast<float>(kRadiatedPower)}));

  std::vector<cl_uchar> expected_decisions(kLinks);
  std::vector<cl_uint> expected_split(kNodes, 0);
  int counts[3] = {}, shadow_refined = 0;
  for (int k = 0; k < kLinks; ++k) {
    const int r = receivers[k], s = senders[k];
    const int d = hr_refine(channel_sum(radiosity[s]), channel_sum(emission[s]) > 0.0,
                            double(form_factors[k]), double(visibilities[k]), double(areas[r]),
                            double(areas[s]), splittable(r), splittable(s), kEps, kShadowEps);
    if (k >= kCounted) {
      expected_decisions[k] = kBytePoison;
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

  const DeviceBuffer<cl_uchar> decisions(poisoned(runtime, kLinks, kBytePoison));
  const DeviceBuffer<cl_int> links_by_slot(poisoned(runtime, kLinks, kIntPoison));
  // The pair at 2 and 3; 0 and 1 hold the other round's counts.
  const DeviceBuffer<cl_uint> counters(upload(runtime, std::vector<cl_uint>{31, 7, 0, 0}));
  // The kernel only sets flags; split_nodes leaves them cleared for it, so must the test.
  const DeviceBuffer<cl_uint> split_wanted(poisoned(runtime, kNodes, cl_uint(0)));
  // As are the split counts (replace_links clears them).
  const size_t blocks = DeviceHierarchy::split_blocks(kNodes);
  const DeviceBuffer<cl_uint> split_counts(poisoned(runtime, blocks, cl_uint(0)));
  const size_t scan_blocks = DeviceScan::blocks(kCounted);
  ASSERT_GT(scan_blocks, 3u);
  const DeviceBuffer<cl_uint> kept_scan(poisoned(runtime, kLinks + 1, kUintPoison));
  const DeviceBuffer<cl_uint> kept_totals(poisoned(runtime, scan_blocks + 1, kUintPoison));
  decide.set<DecideLinks::link_count>(cl_int(kCounted))
      .set<DecideLinks::receivers>(receivers_buffer)
      .set<DecideLinks::senders>(senders_buffer)
      .set<DecideLinks::form_factors>(form_factors_buffer)
      .set<DecideLinks::visibilities>(visibilities_buffer)
      .set<DecideLinks::areas>(areas_buffer)
      .set<DecideLinks::radiosity>(radiosity_buffer)
      .set<DecideLinks::emission>(emission_buffer)
      .set<DecideLinks::levels>(levels_buffer)
      .set<DecideLinks::first_child>(first_child_buffer)
      .set<DecideLinks::eps>(eps_fraction)
      .set<DecideLinks::shadow_eps>(shadow_fraction)
      .set<DecideLinks::radiated_power>(radiated_power)
      .set<DecideLinks::min_area>(kMinArea)
      .set<DecideLinks::max_depth>(cl_int(kMaxDepth))
      .set<DecideLinks::split_wanted>(split_wanted)
      .set<DecideLinks::split_counts>(split_counts)
      .set<DecideLinks::round_counts>(counters)
      .set<DecideLinks::counters>(cl_int(2))
      .set<DecideLinks::decisions>(decisions)
      .set<DecideLinks::refined_links>(links_by_slot)
      .set<DecideLinks::kept_scan>(kept_scan)
      .set<DecideLinks::kept_totals>(kept_totals)
      .launch(runtime, scan_blocks * kGroupSize);
  const std::vector<cl_uchar> device_decisions = download<cl_uchar>(runtime, decisions, kLinks);
  const std::vector<cl_int> device_links = download<cl_int>(runtime, links_by_slot, kLinks);
  const std::vector<cl_uint> all_counters = download<cl_uint>(runtime, counters, 4);
  EXPECT_EQ(all_counters[0], 31u);
  EXPECT_EQ(all_counters[1], 7u);
  const std::vector<cl_uint> device_counters(all_counters.begin() + 2, all_counters.end());
  const std::vector<cl_uint> device_split = download<cl_uint>(runtime, split_wanted, kNodes);

  int wrong = 0;
  cl_uint refined_links = 0;
  for (int k = 0; k < kLinks && wrong < 10; ++k) {
    refined_links += k < kCounted && expected_decisions[k] != HR_KEEP;
    if (device_decisions[k] != expected_decisions[k]) {
      ++wrong;
      ADD_FAILURE() << "link " << k << " (" << receivers[k] << " <- " << senders[k]
                    << "): decision " << int(device_decisions[k]) << ", expected "
                    << int(expected_decisions[k]);
    }
  }
  // The refined links fill the slots 0 .. count - 1, one each, in any order.
  EXPECT_EQ(device_counters[0], refined_links);
  std::vector<int> named(kLinks, 0);
  for (cl_uint slot = 0; slot < refined_links; ++slot) {
    const int k = device_links[slot];
    ASSERT_TRUE(k >= 0 && k < kCounted) << "slot " << slot << " names link " << k;
    ASSERT_NE(expected_decisions[k], HR_KEEP) << "slot " << slot << " names kept link " << k;
    ASSERT_EQ(++named[k], 1) << "link " << k << " in two slots";
  }
  EXPECT_EQ(device_links[refined_links], kIntPoison) << "a slot past the refined links";
  const long split_wrong = first_difference(device_split, expected_split);
  EXPECT_EQ(split_wrong, -1) << "split_wanted of node " << split_wrong << ": "
                             << device_split[split_wrong] << ", expected "
                             << expected_split[split_wrong];
  // Each flagged leaf counted once, however many links flag it, and in its block.
  const cl_uint leaves = std::accumulate(expected_split.begin(), expected_split.end(), 0u);
  EXPECT_EQ(device_counters[1], leaves);
  EXPECT_GT(leaves, 20u);
  EXPECT_EQ(download<cl_uint>(runtime, split_counts, blocks),
            split_counts_of(expected_split, blocks));
  // The kept flags scanned by blocks, and nothing past them.
  const KeptBlocks kept = kept_blocks_of(expected_decisions, kCounted);
  const std::vector<cl_uint> scan = download<cl_uint>(runtime, kept_scan, kLinks + 1);
  EXPECT_EQ(std::vector<cl_uint>(scan.begin(), scan.begin() + kCounted + 1), kept.scan);
  for (size_t k = kCounted + 1; k <= kLinks; ++k) ASSERT_EQ(scan[k], kUintPoison) << "entry " << k;
  std::vector<cl_uint> totals = download<cl_uint>(runtime, kept_totals, scan_blocks + 1);
  EXPECT_EQ(totals.back(), kUintPoison) << "a total past the blocks";
  totals.pop_back();
  EXPECT_EQ(totals, kept.totals);
}

// Links that fill two scan blocks exactly, every one kept (no power to refine): the kept scan
// counts 0 .. 511 in each block, the link count's entry (a block's end) is 0, each total 512.
TEST_F(HierarchicalKernel, DecideLinksScansKeptFlagsOfWholeBlocks) {
  const size_t links = 4 * kGroupSize, nodes = 8;
  ClRuntime& runtime = shared_runtime();
  BoundKernel<DecideLinks> decide(hierarchy_program(runtime, "hierarchy_refine.cl"));
  std::vector<cl_int> receivers(links), senders(links);
  for (size_t k = 0; k < links; ++k) {
    receivers[k] = static_cast<int>(k % nodes);
    senders[k] = static_cast<int>((k + 1) % nodes);
  }
  const DeviceBuffer<cl_int> r(upload(runtime, receivers)), s(upload(runtime, senders));
  const DeviceBuffer<cl_float> f(upload(runtime, std::vector<cl_float>(links, 1e-3f)));
  const DeviceBuffer<cl_float> v(upload(runtime, std::vector<cl_float>(links, 1.0f)));
  const DeviceBuffer<cl_float> areas(upload(runtime, std::vector<cl_float>(nodes, 0.5f)));
  const DeviceBuffer<cl_float4> radiosity(
      upload(runtime, std::vector<cl_float4>(nodes, float4_of({1, 1, 1}))));
  const DeviceBuffer<cl_float4> emission(
      upload(runtime, std::vector<cl_float4>(nodes, float4_of({0, 0, 0}))));
  const DeviceBuffer<cl_int> levels(upload(runtime, std::vector<cl_int>(nodes, 0)));
  const DeviceBuffer<cl_int> first_child(upload(runtime, std::vector<cl_int>(nodes, -1)));
  const DeviceBuffer<cl_uint> split_wanted(poisoned(runtime, nodes, cl_uint(0)));
  const DeviceBuffer<cl_uint> split_counts(poisoned(runtime, 1, cl_uint(0)));
  const DeviceBuffer<cl_uint> counters(upload(runtime, std::vector<cl_uint>{0, 0}));
  const DeviceBuffer<cl_uchar> decisions(poisoned(runtime, links, kBytePoison));
  const DeviceBuffer<cl_int> refined(poisoned(runtime, links, kIntPoison));
  const DeviceBuffer<cl_uint> kept_scan(poisoned(runtime, links + 2, kUintPoison));
  const DeviceBuffer<cl_uint> kept_totals(poisoned(runtime, 3, kUintPoison));
  const DeviceBuffer<cl_float> radiated_power(upload(runtime, std::vector<cl_float>{8.0f}));
  decide.set<DecideLinks::link_count>(cl_int(links))
      .set<DecideLinks::receivers>(r)
      .set<DecideLinks::senders>(s)
      .set<DecideLinks::form_factors>(f)
      .set<DecideLinks::visibilities>(v)
      .set<DecideLinks::areas>(areas)
      .set<DecideLinks::radiosity>(radiosity)
      .set<DecideLinks::emission>(emission)
      .set<DecideLinks::levels>(levels)
      .set<DecideLinks::first_child>(first_child)
      .set<DecideLinks::eps>(0.125f)
      .set<DecideLinks::shadow_eps>(0.03125f)
      .set<DecideLinks::radiated_power>(radiated_power)
      .set<DecideLinks::min_area>(1e-3f)
      .set<DecideLinks::max_depth>(cl_int(4))
      .set<DecideLinks::split_wanted>(split_wanted)
      .set<DecideLinks::split_counts>(split_counts)
      .set<DecideLinks::round_counts>(counters)
      .set<DecideLinks::counters>(cl_int(0))
      .set<DecideLinks::decisions>(decisions)
      .set<DecideLinks::refined_links>(refined)
      .set<DecideLinks::kept_scan>(kept_scan)
      .set<DecideLinks::kept_totals>(kept_totals)
      .launch(runtime, DeviceScan::blocks(links) * kGroupSize);
  EXPECT_EQ(download<cl_uchar>(runtime, decisions, links), std::vector<cl_uchar>(links, HR_KEEP));
  std::vector<cl_uint> expected_scan(links + 2, kUintPoison);
  for (size_t k = 0; k < links; ++k) expected_scan[k] = cl_uint(k % (2 * kGroupSize));
  expected_scan[links] = 0;
  EXPECT_EQ(download<cl_uint>(runtime, kept_scan, links + 2), expected_scan);
  EXPECT_EQ(download<cl_uint>(runtime, kept_totals, 3),
            (std::vector<cl_uint>{cl_uint(2 * kGroupSize), cl_uint(2 * kGroupSize), kUintPoison}));
}

// ---------------------------------------------------------------------------------------------
// split_nodes

// A random hierarchy (27 roots, 350 splits up to level 3: some 1,400 nodes, 22 blocks of split
// counts) with random B and Bg; a random 40% of its leaves split on the device, from the flags
// and their counts per block (the blocks before summed by the kernel, or their prefix sum
// given), and the same leaves by Hierarchy::split in id order. The device children come from
// float parents, the CPU's from double ones: coordinates (below 2 in magnitude) agree within 1e-6,
// about 8 float ulps after a few midpoints; areas within that times the perimeter (how far an area
// moves when its corners move that far). Each child's scene form factor is set_scene_form_factors'
// on the CPU children (F to the 27 roots, from the centroid or from 2 x 2 samples): 1e-4 relative,
// as candidate_form_factors' F, with a floor of 1e-2 (1e-6 absolute: the corners' 1e-6 moves F by
// about that). Everything copied from the parent is copied bit for bit, the column balance's
// state too (the ambient gains with the row scale in w, what it sends with t in w, t times the
// gains: as Hierarchy::split copies the row scale, sent, t and sent gains), and the children's
// column sums start at 0; other nodes keep their values (their scene form factors and column
// sums too), and the counts stay as they are.
class SplitNodes : public OpenClTest, public ::testing::WithParamInterface<bool> {};

TEST_P(SplitNodes, MatchHierarchySplit) {
  const bool offsets_given = GetParam();
  // The centroid alone with the counts summed, 2 x 2 samples with the offsets given: both ways
  // of ff_element_to_element.
  const int receiver_samples = offsets_given ? 2 : 1;
  constexpr double kCoordinateTolerance = 1e-6;
  Random random(3003);
  Hierarchy h(grid_scene(3003));
  split_randomly(h, random, 350, 3);
  for (size_t n = 0; n < h.size(); ++n) {
    h.radiosity[n] =
        glm::dvec3{random.uniform(0.1, 3), random.uniform(0.1, 3), random.uniform(0.1, 3)};
    h.gathered[n] =
        glm::dvec3{random.uniform(0.1, 1), random.uniform(0.1, 1), random.uniform(0.1, 1)};
    // Any value: the old nodes' scene form factors must stay as they are.
    h.scene_form_factor[n] = random.uniform(0.1, 1);
    // The balance's state, each value its own, which the children take from their parent.
    h.ambient_gain[n] =
        glm::dvec3{random.uniform(0.1, 1), random.uniform(0.1, 1), random.uniform(0.1, 1)};
    h.row_scale[n] = random.uniform(0.5, 2);
    h.own_scale[n] = random.uniform(0.5, 2);
    h.sent_scale[n] = random.uniform(0.5, 2);
    h.sent[n] = h.sent_scale[n] * h.radiosity[n] + glm::dvec3(random.uniform(0.1, 1));
    h.sent_gain[n] = h.sent_scale[n] * h.ambient_gain[n] + glm::dvec3(random.uniform(0.1, 1));
    h.column_sum[n] = random.uniform(0.1, 3);
  }
  const size_t node_count = h.size();
  std::vector<cl_uint> split_wanted(node_count);
  for (size_t n = 0; n < node_count; ++n) {
    split_wanted[n] = h.is_leaf(static_cast<int>(n)) && random.uniform() < 0.4;
  }
  const size_t splits = std::accumulate(split_wanted.begin(), split_wanted.end(), size_t(0));
  ASSERT_GT(splits, 10u);
  const size_t blocks = DeviceHierarchy::split_blocks(node_count);
  ASSERT_GE(blocks, 3u);
  const std::vector<cl_uint> split_counts = split_counts_of(split_wanted, blocks);
  std::vector<cl_uint> split_offsets(blocks + 1, 0);
  std::partial_sum(split_counts.begin(), split_counts.end(), split_offsets.begin() + 1);
  const size_t capacity = node_count + HR_CHILD_COUNT * splits;
  // Room for one more split past the children, which must stay poisoned.
  const size_t allocated = capacity + HR_CHILD_COUNT;

  NodeValues before = node_values(h);
  before.pad_to(allocated);
  std::vector<cl_int> link_begin(allocated, kIntPoison), link_count(allocated, kIntPoison);
  std::vector<cl_uint> arrivals(allocated, kUintPoison);
  for (size_t n = 0; n < node_count; ++n) {
    link_begin[n] = static_cast<int>(1000 + n);
    link_count[n] = static_cast<int>(n % 7);
    arrivals[n] = static_cast<cl_uint>(n % 5);
  }

  ClRuntime& runtime = shared_runtime();
  // (The signature, which this test's fixture hides.)
  using Args = radiosity::SplitNodes;
  BoundKernel<Args> split(hierarchy_program(runtime, "hierarchy_refine.cl"));
  const NodeBuffers nodes(runtime, before);
  // Given the offsets, the counts are poison (the kernel must take the offsets); not given, the
  // offsets are (it must not read them).
  const std::vector<cl_uint> counts_given =
      offsets_given ? std::vector<cl_uint>(blocks, kUintPoison) : split_counts;
  const DeviceBuffer<cl_uint> counts_buffer(upload(runtime, counts_given));
  const DeviceBuffer<cl_uint> offsets_buffer(
      offsets_given ? upload(runtime, split_offsets) : poisoned(runtime, blocks + 1, kUintPoison));
  const DeviceBuffer<cl_int> link_begin_buffer(upload(runtime, link_begin));
  const DeviceBuffer<cl_int> link_count_buffer(upload(runtime, link_count));
  const DeviceBuffer<cl_uint> arrivals_buffer(upload(runtime, arrivals));
  // The round's counts: three the kernel leaves alone, then the nodes per level before the
  // round, to which the kernel adds the children it makes.
  constexpr int kLevels = 8;
  std::vector<cl_uint> round_counts(kRoundLevelsAt + kLevels, 0);
  for (int i = 0; i < kRoundLevelsAt; ++i) round_counts[i] = 1000 + i;
  for (size_t n = 0; n < node_count; ++n) ++round_counts[kRoundLevelsAt + h.level[n]];
  // split_wanted is read and cleared, with room for the children's flags after it.
  std::vector<cl_uint> wanted_and_room = split_wanted;
  wanted_and_room.resize(allocated, kUintPoison);
  const DeviceBuffer<cl_uint> wanted_buffer(upload(runtime, wanted_and_room));
  // The round's counters at 0: 1000 links refined, then the leaves to split. With none to
  // split, or with room for one child less than they make, nothing changes.
  round_counts[1] = static_cast<cl_uint>(splits);
  const DeviceBuffer<cl_uint> round_counts_buffer(upload(runtime, round_counts));
  const auto split_launch = [&](const DeviceBuffer<cl_uint>& counts, size_t node_room) {
    split.set<Args::node_count>(cl_int(node_count))
        .set<Args::node_room>(cl_int(node_room))
        .set<Args::counters>(cl_int(0))
        .set<Args::root_count>(cl_int(h.root_count))
        .set<Args::receiver_samples>(cl_int(receiver_samples))
        .set<Args::split_wanted>(wanted_buffer)
        .set<Args::split_counts>(counts_buffer)
        .set<Args::offsets_given>(cl_int(offsets_given))
        .set<Args::split_offsets>(offsets_buffer)
        .set<Args::link_begin>(link_begin_buffer)
        .set<Args::link_count_of>(link_count_buffer)
        .set<Args::arrivals>(arrivals_buffer)
        .set<Args::round_counts>(counts)
        .set_from(nodes)
        .launch(runtime, launch_size(HR_CHILD_COUNT * node_count));
  };
  std::vector<cl_uint> no_splits = round_counts;
  no_splits[1] = 0;
  const DeviceBuffer<cl_uint> no_splits_buffer(upload(runtime, no_splits));
  split_launch(no_splits_buffer, allocated);
  split_launch(round_counts_buffer, capacity - 1);
  EXPECT_EQ(download<cl_uint>(runtime, wanted_buffer, allocated), wanted_and_room);
  EXPECT_EQ(download<cl_uint>(runtime, no_splits_buffer, no_splits.size()), no_splits);
  EXPECT_EQ(download<cl_uint>(runtime, round_counts_buffer, round_counts.size()), round_counts);
  EXPECT_EQ(download<cl_int>(runtime, nodes.first_child, node_count),
            std::vector<cl_int>(h.first_child.begin(), h.first_child.end()));
  split_launch(round_counts_buffer, capacity);
  EXPECT_EQ(download<cl_uint>(runtime, counts_buffer, blocks), counts_given);
  const std::vector<cl_uint> wanted_after = download<cl_uint>(runtime, wanted_buffer, allocated);
  const std::vector<cl_uint> counts_after =
      download<cl_uint>(runtime, round_counts_buffer, kRoundLevelsAt + kLevels);
  const std::vector<cl_uint> sizes_after(counts_after.begin() + kRoundLevelsAt, counts_after.end());
  for (int i = 0; i < kRoundLevelsAt; ++i) EXPECT_EQ(counts_after[i], round_counts[i]);
  const NodeValues after = nodes.download_all(runtime, allocated);
  const std::vector<cl_int> begin_after = download<cl_int>(runtime, link_begin_buffer, allocated);
  const std::vector<cl_int> count_after = download<cl_int>(runtime, link_count_buffer, allocated);
  const std::vector<cl_uint> arrivals_after =
      download<cl_uint>(runtime, arrivals_buffer, allocated);
  for (size_t n = capacity; n < allocated; ++n) {
    EXPECT_EQ(after.parents[n], kIntPoison) << "node " << n << " past the children was written";
    EXPECT_EQ(begin_after[n], kIntPoison) << "node " << n << " past the children was written";
    EXPECT_EQ(arrivals_after[n], kUintPoison) << "node " << n << " past the children was written";
    EXPECT_TRUE(same_bits(after.scene_form_factors[n], kPoison))
        << "node " << n << " past the children was written";
    EXPECT_TRUE(same_bits4(after.ambient_gains[n], poison4())) << "node " << n << " past";
    EXPECT_TRUE(same_bits4(after.sent[n], poison4())) << "node " << n << " past";
    EXPECT_TRUE(same_bits4(after.sent_gains[n], poison4())) << "node " << n << " past";
    EXPECT_EQ(after.column_sums[n], kUintPoison) << "node " << n << " past";
  }

  Hierarchy reference = h;
  for (size_t n = 0; n < node_count; ++n) {
    if (split_wanted[n]) reference.split(static_cast<int>(n));
  }
  ASSERT_EQ(reference.size(), capacity);
  set_scene_form_factors(reference, node_count, receiver_samples, 1);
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
    EXPECT_EQ(arrivals_after[n], arrivals[n]);
    EXPECT_TRUE(same_bits(after.scene_form_factors[n], before.scene_form_factors[n]));
    EXPECT_TRUE(same_bits4(after.ambient_gains[n], before.ambient_gains[n]));
    EXPECT_TRUE(same_bits4(after.sent[n], before.sent[n]));
    EXPECT_TRUE(same_bits4(after.sent_gains[n], before.sent_gains[n]));
    EXPECT_EQ(after.column_sums[n], before.column_sums[n]);
    if (HasFailure()) return;
  }
  // The children.
  constexpr double kSceneRelative = 1e-4, kSceneFloor = 1e-2;
  int seeing = 0;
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
    EXPECT_EQ(arrivals_after[n], 0u);
    // The balance's state: the parent's, as the CPU's split copies it.
    EXPECT_TRUE(same_bits4(after.ambient_gains[n], before.ambient_gains[p]));
    EXPECT_TRUE(same_bits4(after.sent[n], before.sent[p]));
    EXPECT_TRUE(same_bits4(after.sent_gains[n], before.sent_gains[p]));
    EXPECT_TRUE(same_bits(after.ambient_gains[n].s[3], static_cast<float>(reference.row_scale[n])))
        << "the row scale";
    EXPECT_TRUE(same_bits4(after.sent[n], float4_of(reference.sent[n], reference.sent_scale[n])));
    EXPECT_TRUE(
        same_bits4(after.sent_gains[n], float4_of(reference.sent_gain[n], reference.own_scale[n])));
    EXPECT_EQ(reference.column_sum[n], 0.0);
    EXPECT_EQ(after.column_sums[n], 0u) << "a child's column sum";
    const double scene = reference.scene_form_factor[n];
    EXPECT_NEAR(after.scene_form_factors[n], scene, kSceneRelative * std::max(scene, kSceneFloor));
    seeing += scene > kSceneFloor;
    if (HasFailure()) return;
  }
  EXPECT_GT(seeing, static_cast<int>(capacity - node_count) / 2) << "children that see the scene";
}

// undo_splits: the parents of children past the node count are leaves again; other nodes, and
// entries past the count, stay as they are.
TEST_F(HierarchicalKernel, UndoSplitsMakesLeavesOfTheParentsOfChildrenPastTheCount) {
  constexpr int kNodes = 10;
  const std::vector<cl_int> before = {-1, 5, 12, 3, 20, -1, 9, 10, 1, 11, kIntPoison, 40};
  std::vector<cl_int> expected = before;
  for (int n = 0; n < kNodes; ++n) {
    if (expected[n] >= kNodes) expected[n] = -1;
  }
  ClRuntime& runtime = shared_runtime();
  BoundKernel<UndoSplits> undo(hierarchy_program(runtime, "hierarchy_refine.cl"));
  const DeviceBuffer<cl_int> first_child(upload(runtime, before));
  undo.set<UndoSplits::node_count>(cl_int(kNodes))
      .set<UndoSplits::first_child>(first_child)
      .launch(runtime, launch_size(before.size()));
  EXPECT_EQ(download<cl_int>(runtime, first_child, before.size()), expected);
  EXPECT_EQ(expected[2] + expected[4] + expected[7] + expected[9], -4) << "not trivial";
}

INSTANTIATE_TEST_SUITE_P(HierarchicalKernel, SplitNodes, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? "FromTheCountsPrefixSum" : "SummingTheCounts";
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
  using Args = CandidateFormFactors;
  BoundKernel<Args> kernel(hierarchy_program(runtime, "hierarchy_links.cl"));
  const NodeBuffers nodes(runtime, c.values);
  const DeviceBvh no_bvh(runtime, nullptr);
  const CandidatePairs pairs(runtime, receivers, senders);
  for (const int kind : {FF_KIND_POINT, FF_KIND_DISK, FF_KIND_ANALYTIC}) {
    for (const int samples : {1, 2, 3}) {
      SCOPED_TRACE("kind " + std::to_string(kind) + ", samples " + std::to_string(samples));
      const DeviceBuffer<cl_float> form_factors(poisoned(runtime, count, kPoison));
      const DeviceBuffer<cl_float> visibilities(poisoned(runtime, count, kPoison));
      kernel.set<Args::count>(cl_int(count))
          .set<Args::form_factor_kind>(cl_int(kind))
          .set<Args::receiver_samples>(cl_int(samples))
          .set<Args::rays>(cl_int(0))
          .set<Args::form_factors>(form_factors)
          .set<Args::visibilities>(visibilities)
          .set_from(pairs)
          .set_from(nodes.mesh())
          .set_from(no_bvh)
          .launch(runtime, round_up(count, kGroupSize));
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
  const NodeBuffers nodes(runtime, t.c.values);
  const DeviceBvh device_bvh(runtime, &t.bvh);
  const DeviceBuffer<cl_float> form_factors(poisoned(runtime, count, kPoison));
  const DeviceBuffer<cl_float> visibilities(poisoned(runtime, count, kPoison));
  using Args = CandidateFormFactors;
  BoundKernel<Args> kernel(hierarchy_program(runtime, "hierarchy_links.cl"));
  kernel.set<Args::count>(cl_int(count))
      .set<Args::form_factor_kind>(cl_int(FF_KIND_ANALYTIC))
      .set<Args::receiver_samples>(cl_int(1))
      .set<Args::rays>(cl_int(kRays))
      .set<Args::form_factors>(form_factors)
      .set<Args::visibilities>(visibilities)
      .set_from(CandidatePairs(runtime, t.receivers, t.senders))
      .set_from(nodes.mesh())
      .set_from(device_bvh)
      .launch(runtime, round_up(count, kGroupSize));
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
  BoundKernel<CandidateVisibility> kernel(hierarchy_program(runtime, "hierarchy_links.cl"));
  const NodeBuffers nodes(runtime, t.c.values);
  const DeviceBvh device_bvh(runtime, &t.bvh);
  const CandidatePairs pairs(runtime, t.receivers, t.senders);
  for (const int rays : {5, kRayLanes, 37}) {
    SCOPED_TRACE(std::to_string(rays) + " rays");
    const DeviceBuffer<cl_float> visibilities(upload(runtime, given));
    kernel.set<CandidateVisibility::count>(cl_int(count))
        .set<CandidateVisibility::rays>(cl_int(rays))
        .set<CandidateVisibility::visibilities>(visibilities)
        .set_from(pairs)
        .set_from(nodes.mesh())
        .set_from(device_bvh)
        .launch(runtime, round_up(count * kRayLanes, kGroupSize));
    const std::vector<cl_float> device = download<cl_float>(runtime, visibilities, count);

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
// replace_links: a round's replacements made, evaluated, traced and decided in one launch

// Random links of a random hierarchy over the grid scene (random B and E), a third kept and the
// others refined (splitting a receiver or a sender that has children), their slots in a random
// order as the atomic counter hands them out, over a bound past the candidates that the round's
// counts name, as behind a read. Candidate 4 slot + c must be the pair of child c; its F and V
// the bits candidate_form_factors and candidate_visibility give that pair (so the double
// formula's and the double rays', which their tests check); each survivor (F > 0, fully occluded
// ones too: they are kept for their F, which hr_link_normalization counts) gets hr_refine's
// decision in double on those float values (HR_KEEP where V = 0, whatever the power): kept ones
// are added, once each (in any order), each numbered among its receiver's after the arrivals it
// had, refined ones named in the next slots, once each, with the leaves they split flagged and
// counted on the next pair of counters and split counts. The pair of counters the kernel is told is
// spent is cleared, and the round's own split counts over the node room once it goes ahead; nothing
// else is written: not past the candidates, not for the dropped ones, and nothing but the spent
// pair when the bound is one candidate short or the round's children did not fit. So with 16
// candidates per work-group (each traced by 16 work-items), 64 and 256 (one per work-item, the
// rays listed and cast 16 candidates at a time), and 256 over a bound four times the count, which
// the groups cover with 64 each. (A missing barrier, which a CPU device may not show, is not
// tested here.)
struct Packing {
  int per_group;
  size_t bound_factor;  // the bound: this times the candidates, or them and 3 groups past with 0
};

void PrintTo(const Packing& packing, std::ostream* out) {
  *out << packing.per_group << " per group, bound factor " << packing.bound_factor;
}

class ReplaceLinks : public OpenClTest, public ::testing::WithParamInterface<Packing> {};

TEST_P(ReplaceLinks, EvaluateAndDecideTheFourReplacementsOfEachRefinedLink) {
  const int per_group = GetParam().per_group;
  constexpr int kRays = kRayLanes, kLinks = 3000, kMaxDepth = 4;
  constexpr float kShadowFraction = 0.25f, kMinArea = 1e-3f;
  Random random(1212);
  CandidateCase c(1212, 0);
  const Hierarchy& h = c.h;
  NodeValues& values = c.values;
  const size_t nodes_count = h.size();
  for (size_t n = 0; n < nodes_count; ++n) {
    values.radiosity[n] =
        float4_of({random.uniform(0.1, 3), random.uniform(0.1, 3), random.uniform(0.1, 3)});
    values.emission[n] = random.uniform() < 0.15 ? float4_of({random.uniform(1, 4), 0.5, 0.0})
                                                 : float4_of(glm::dvec3(0.0));
  }
  std::vector<cl_int> receivers, senders;
  std::vector<cl_uchar> refined_decisions;
  std::vector<int> refined;  // the refined links, in slot order
  while (static_cast<int>(receivers.size()) < kLinks) {
    const int r = static_cast<int>(random.below(nodes_count));
    const int s = static_cast<int>(random.below(nodes_count));
    if (c.geometry[r].surface == c.geometry[s].surface) continue;
    std::vector<int> splits;
    if (!h.is_leaf(r)) splits.push_back(HR_SPLIT_RECEIVER);
    if (!h.is_leaf(s)) splits.push_back(HR_SPLIT_SENDER);
    const bool keep = splits.empty() || random.uniform() < 1.0 / 3.0;
    if (!keep) refined.push_back(static_cast<int>(receivers.size()));
    receivers.push_back(r);
    senders.push_back(s);
    refined_decisions.push_back(
        static_cast<cl_uchar>(keep ? HR_KEEP : splits[random.below(splits.size())]));
  }
  for (size_t i = refined.size(); i > 1; --i) std::swap(refined[i - 1], refined[random.below(i)]);
  const size_t count = HR_CHILD_COUNT * refined.size();
  ASSERT_GT(refined.size(), 500u);
  std::vector<cl_int> pair_r, pair_s;
  int to_children = 0, from_children = 0;
  for (const int k : refined) {
    const bool split_sender = refined_decisions[k] == HR_SPLIT_SENDER;
    to_children += split_sender;
    from_children += !split_sender;
    for (int child = 0; child < HR_CHILD_COUNT; ++child) {
      pair_r.push_back(split_sender ? receivers[k] : h.first_child[receivers[k]] + child);
      pair_s.push_back(split_sender ? h.first_child[senders[k]] + child : senders[k]);
    }
  }
  EXPECT_GT(to_children, 150);
  EXPECT_GT(from_children, 150);

  ClRuntime& runtime = shared_runtime();
  const cl::Program program = hierarchy_program(runtime, "hierarchy_links.cl");
  // (The signature, which this test's fixture hides.)
  using Args = radiosity::ReplaceLinks;
  BoundKernel<Args> replace(program);
  BoundKernel<CandidateFormFactors> pairs(program);
  BoundKernel<CandidateVisibility> rays(program);
  const NodeBuffers nodes(runtime, values);
  const PolygonBvh bvh(c.scene.polygons);
  const DeviceBvh device_bvh(runtime, &bvh);

  // The expected F and V: candidate_form_factors, then candidate_visibility, on the pairs.
  const CandidatePairs pair_buffers(runtime, pair_r, pair_s);
  const DeviceBuffer<cl_float> pair_f(poisoned(runtime, count, kPoison));
  const DeviceBuffer<cl_float> pair_v(poisoned(runtime, count, kPoison));
  pairs.set<CandidateFormFactors::count>(cl_int(count))
      .set<CandidateFormFactors::form_factor_kind>(cl_int(FF_KIND_ANALYTIC))
      .set<CandidateFormFactors::receiver_samples>(cl_int(1))
      .set<CandidateFormFactors::rays>(cl_int(kRays))
      .set<CandidateFormFactors::form_factors>(pair_f)
      .set<CandidateFormFactors::visibilities>(pair_v)
      .set_from(pair_buffers)
      .set_from(nodes.mesh())
      .set_from(device_bvh)
      .launch(runtime, round_up(count, kGroupSize));
  const std::vector<cl_float> untraced_v = download<cl_float>(runtime, pair_v, count);
  rays.set<CandidateVisibility::count>(cl_int(count))
      .set<CandidateVisibility::rays>(cl_int(kRays))
      .set<CandidateVisibility::visibilities>(pair_v)
      .set_from(pair_buffers)
      .set_from(nodes.mesh())
      .set_from(device_bvh)
      .launch(runtime, round_up(count * kRayLanes, kGroupSize));
  const std::vector<cl_float> expected_f = download<cl_float>(runtime, pair_f, count);
  const std::vector<cl_float> expected_v = download<cl_float>(runtime, pair_v, count);
  const auto channel_sum = [](const cl_float4& v) { return double(v.s[0]) + v.s[1] + v.s[2]; };
  // eps the median power of the survivors that see their senders, so both decisions are common.
  std::vector<double> power(count, 0.0), seen;
  for (size_t i = 0; i < count; ++i) {
    power[i] = channel_sum(values.radiosity[pair_s[i]]) * double(expected_f[i]) *
               double(values.areas[pair_r[i]]);
    if (expected_f[i] > 0.0f && expected_v[i] > 0.0f) seen.push_back(power[i]);
  }
  ASSERT_GT(seen.size(), count / 5);
  std::nth_element(seen.begin(), seen.begin() + seen.size() / 2, seen.end());
  // As fractions of a radiated power of 2 (exact in hr_threshold_power's 8 bits).
  const float eps = static_cast<float>(seen[seen.size() / 2]);
  const float shadow_eps = eps * kShadowFraction;
  const DeviceBuffer<cl_float> radiated_power(upload(runtime, std::vector<cl_float>{2.0f}));

  const DeviceBuffer<cl_int> receivers_buffer(upload(runtime, receivers));
  const DeviceBuffer<cl_int> senders_buffer(upload(runtime, senders));
  const DeviceBuffer<cl_uchar> refined_decisions_buffer(upload(runtime, refined_decisions));
  const DeviceBuffer<cl_int> refined_slots(
      upload(runtime, std::vector<cl_int>(refined.begin(), refined.end())));
  const size_t bound =
      GetParam().bound_factor > 0 ? GetParam().bound_factor * count : count + 3 * kGroupSize;
  const DeviceBuffer<cl_int> candidate_r(poisoned(runtime, bound, kIntPoison));
  const DeviceBuffer<cl_int> candidate_s(poisoned(runtime, bound, kIntPoison));
  const DeviceBuffer<cl_uchar> decisions(poisoned(runtime, bound, kBytePoison));
  const DeviceBuffer<cl_int> next_slots(poisoned(runtime, bound + 1, kIntPoison));
  // The kernel only sets flags; split_nodes leaves them cleared for it, so must the test.
  const DeviceBuffer<cl_uint> split_wanted(poisoned(runtime, nodes_count, cl_uint(0)));
  // The round made 99 children: its node room must hold them beside the nodes.
  constexpr cl_uint kSplits = 99;
  const cl_int node_room = cl_int(nodes_count + HR_CHILD_COUNT * kSplits);
  // The split counts of the round's flags (any values): cleared, the blocks that cover the node
  // room, once the round goes ahead; one more past them stays. The next round's start at zero.
  const size_t blocks = DeviceHierarchy::split_blocks(size_t(node_room));
  std::vector<cl_uint> spent_split_counts(blocks + 1);
  for (cl_uint& value : spent_split_counts) value = static_cast<cl_uint>(1 + random.below(50));
  const DeviceBuffer<cl_uint> spent_split_counts_buffer(upload(runtime, spent_split_counts));
  const DeviceBuffer<cl_uint> next_split_counts(poisoned(runtime, blocks, cl_uint(0)));
  const DeviceBuffer<cl_int> added_r(poisoned(runtime, bound + 1, kIntPoison));
  const DeviceBuffer<cl_int> added_s(poisoned(runtime, bound + 1, kIntPoison));
  const DeviceBuffer<cl_float> added_f(poisoned(runtime, bound + 1, kPoison));
  const DeviceBuffer<cl_float> added_v(poisoned(runtime, bound + 1, kPoison));
  // Links that rounds before added to a node: up to 3.
  std::vector<cl_uint> arrivals_before(nodes_count);
  for (size_t n = 0; n < nodes_count; ++n) arrivals_before[n] = cl_uint(random.below(4));
  const DeviceBuffer<cl_uint> arrivals(upload(runtime, arrivals_before));
  const DeviceBuffer<cl_uint> arrival_numbers(poisoned(runtime, bound + 1, kUintPoison));
  // The round's counts: 17 links added before, its pair at 6 (refined, leaves split), the next
  // round's at 0 (zero), the spent pair at 4 (anything).
  constexpr int kRefinedAt = 6, kNextAt = 0, kSpentAt = 4;
  constexpr cl_uint kAddedBefore = 17;
  std::vector<cl_uint> round_counts = {0, 0, kAddedBefore, 1234, 55, 66, 0, kSplits, 77};
  round_counts[kRefinedAt] = static_cast<cl_uint>(refined.size());
  const DeviceBuffer<cl_uint> counts(upload(runtime, round_counts));
  const auto replace_with = [&](size_t launch_bound, cl_int room) {
    const size_t groups = (launch_bound + per_group - 1) / per_group;
    replace.set<Args::bound>(cl_int(launch_bound))
        .set<Args::per_group>(cl_int(per_group))
        .set<Args::refined_at>(cl_int(kRefinedAt))
        .set<Args::node_count>(cl_int(nodes_count))
        .set<Args::node_room>(room)
        .set<Args::spent_counters>(cl_int(kSpentAt))
        .set<Args::spent_split_counts>(spent_split_counts_buffer)
        .set<Args::receivers>(receivers_buffer)
        .set<Args::senders>(senders_buffer)
        .set<Args::refined_decisions>(refined_decisions_buffer)
        .set<Args::refined_slots>(refined_slots)
        .set<Args::candidate_receivers>(candidate_r)
        .set<Args::candidate_senders>(candidate_s)
        .set<Args::form_factor_kind>(cl_int(FF_KIND_ANALYTIC))
        .set<Args::receiver_samples>(cl_int(1))
        .set<Args::rays>(cl_int(kRays))
        .set<Args::radiosity>(nodes.radiosity)
        .set<Args::emission>(nodes.emission)
        .set<Args::levels>(nodes.levels)
        .set<Args::first_child>(nodes.first_child)
        .set<Args::eps>(eps / 2.0f)
        .set<Args::shadow_eps>(shadow_eps / 2.0f)
        .set<Args::radiated_power>(radiated_power)
        .set<Args::min_area>(kMinArea)
        .set<Args::max_depth>(cl_int(kMaxDepth))
        .set<Args::split_wanted>(split_wanted)
        .set<Args::split_counts>(next_split_counts)
        .set<Args::round_counts>(counts)
        .set<Args::counters>(cl_int(kNextAt))
        .set<Args::decisions>(decisions)
        .set<Args::refined_links>(next_slots)
        .set<Args::added_receivers>(added_r)
        .set<Args::added_senders>(added_s)
        .set<Args::added_form_factors>(added_f)
        .set<Args::added_visibilities>(added_v)
        .set<Args::arrivals>(arrivals)
        .set<Args::arrival_numbers>(arrival_numbers)
        .set_from(nodes.mesh())
        .set_from(device_bvh)
        .launch(runtime, groups * kGroupSize);
  };
  std::vector<cl_uint> spent_cleared = round_counts;
  spent_cleared[kSpentAt] = spent_cleared[kSpentAt + 1] = 0;
  for (const auto& [launch_bound, room, what] :
       {std::make_tuple(count - 1, node_room, "a bound short of the candidates"),
        std::make_tuple(bound, node_room - 1, "children not made")}) {
    replace_with(launch_bound, room);
    EXPECT_EQ(download<cl_uint>(runtime, counts, round_counts.size()), spent_cleared) << what;
    EXPECT_EQ(download<cl_int>(runtime, candidate_r, bound), std::vector<cl_int>(bound, kIntPoison))
        << what;
    EXPECT_EQ(download<cl_uint>(runtime, spent_split_counts_buffer, blocks + 1), spent_split_counts)
        << what;
    EXPECT_EQ(download<cl_uint>(runtime, arrivals, nodes_count), arrivals_before) << what;
    EXPECT_EQ(download<cl_int>(runtime, added_r, bound + 1),
              std::vector<cl_int>(bound + 1, kIntPoison))
        << what;
  }
  // The spent pair as it was, so that the launch that goes ahead must clear it too.
  CL_CHECK(runtime.queue().enqueueWriteBuffer(
      counts, CL_TRUE, 0, round_counts.size() * sizeof(cl_uint), round_counts.data()));
  replace_with(bound, node_room);

  const std::vector<cl_int> r = download<cl_int>(runtime, candidate_r, bound);
  const std::vector<cl_int> s = download<cl_int>(runtime, candidate_s, bound);
  const std::vector<cl_uchar> d = download<cl_uchar>(runtime, decisions, bound);
  const std::vector<cl_int> by_slot = download<cl_int>(runtime, next_slots, bound + 1);
  const std::vector<cl_uint> split = download<cl_uint>(runtime, split_wanted, nodes_count);
  const std::vector<cl_uint> counts_after = download<cl_uint>(runtime, counts, round_counts.size());
  const std::vector<cl_int> ar = download<cl_int>(runtime, added_r, bound + 1);
  const std::vector<cl_int> as = download<cl_int>(runtime, added_s, bound + 1);
  const std::vector<cl_float> af = download<cl_float>(runtime, added_f, bound + 1);
  const std::vector<cl_float> av = download<cl_float>(runtime, added_v, bound + 1);
  const std::vector<cl_uint> arrivals_after = download<cl_uint>(runtime, arrivals, nodes_count);
  const std::vector<cl_uint> numbers = download<cl_uint>(runtime, arrival_numbers, bound + 1);
  EXPECT_EQ(std::vector<cl_int>(r.begin(), r.begin() + count), pair_r);
  EXPECT_EQ(std::vector<cl_int>(s.begin(), s.begin() + count), pair_s);
  EXPECT_EQ(std::vector<cl_int>(r.begin() + count, r.end()),
            std::vector<cl_int>(bound - count, kIntPoison));
  std::vector<cl_uint> cleared(blocks + 1, 0);
  cleared[blocks] = spent_split_counts[blocks];
  EXPECT_EQ(download<cl_uint>(runtime, spent_split_counts_buffer, blocks + 1), cleared);

  const auto splittable = [&](int n) {
    return values.first_child[n] >= 0 ||
           hr_may_split(values.levels[n], double(values.areas[n]), kMaxDepth, kMinArea);
  };
  // Candidates whose power lies within 1e-4 of a threshold may go either way in float (a fully
  // occluded one only at eps, its threshold).
  const auto tied = [&](size_t i) {
    return std::abs(power[i] - eps) <= 1e-4 * eps ||
           (expected_v[i] > 0.0f && std::abs(power[i] - shadow_eps) <= 1e-4 * shadow_eps);
  };
  std::vector<cl_uint> expected_split(nodes_count, 0);
  // (receiver, sender, F bits, V bits) of each kept survivor, and the refined ones.
  std::vector<std::tuple<int, int, uint32_t, uint32_t>> kept;
  std::vector<int> refined_next;
  int traced = 0, hidden = 0, occluded_kept = 0, shadow_refined = 0, ties = 0;
  for (size_t i = 0; i < bound; ++i) {
    SCOPED_TRACE("candidate " + std::to_string(i));
    if (i >= count) {
      ASSERT_EQ(d[i], kBytePoison);
      continue;
    }
    const bool rays_cast = same_bits(untraced_v[i], kVisibilityUntraced);
    traced += rays_cast;
    hidden += rays_cast && expected_v[i] == 0.0f;
    if (!(expected_f[i] > 0.0f)) {
      ASSERT_EQ(d[i], kBytePoison) << "a dropped candidate decided";
      continue;
    }
    const int rr = pair_r[i], ss = pair_s[i];
    int expected = hr_refine(
        channel_sum(values.radiosity[ss]), channel_sum(values.emission[ss]) > 0.0,
        double(expected_f[i]), double(expected_v[i]), double(values.areas[rr]),
        double(values.areas[ss]), splittable(rr), splittable(ss), double(eps), double(shadow_eps));
    if (tied(i)) {  // the device's decision, whose consequences must follow
      ++ties;
      expected = d[i];
    }
    ASSERT_EQ(int(d[i]), expected);
    if (expected == HR_KEEP) {
      kept.emplace_back(rr, ss, bits_of(expected_f[i]), bits_of(expected_v[i]));
      occluded_kept += expected_v[i] == 0.0f;
      continue;
    }
    if (expected_v[i] == 0.0f) {
      ASSERT_GT(power[i], eps) << "a fully occluded candidate refined below eps";
    }
    refined_next.push_back(static_cast<int>(i));
    shadow_refined += expected_v[i] < 1.0f && power[i] <= eps;
    if (expected == HR_SPLIT_RECEIVER && values.first_child[rr] < 0) expected_split[rr] = 1;
    if (expected == HR_SPLIT_SENDER && values.first_child[ss] < 0) expected_split[ss] = 1;
  }
  // Not trivial: rays traced, some hiding wholly (kept, with F > 0); both decisions, shadows
  // refining below eps.
  EXPECT_GT(traced, static_cast<int>(count / 10));
  EXPECT_GT(hidden, 10);
  EXPECT_GT(occluded_kept, 10);
  EXPECT_GT(kept.size(), count / 10);
  EXPECT_GT(refined_next.size(), count / 10);
  EXPECT_GT(shadow_refined, 5);
  EXPECT_LE(ties, 5);

  // The counts: the next round's refined links and leaves to split on its pair, the added after
  // the 17 before, the spent pair cleared, the round's own pair and the rest as they were.
  const cl_uint leaves = std::accumulate(expected_split.begin(), expected_split.end(), 0u);
  EXPECT_GT(leaves, 20u);
  std::vector<cl_uint> expected_counts = spent_cleared;
  expected_counts[kNextAt] = static_cast<cl_uint>(refined_next.size());
  expected_counts[kNextAt + 1] = leaves;
  expected_counts[kRoundAddedAt] = kAddedBefore + static_cast<cl_uint>(kept.size());
  EXPECT_EQ(counts_after, expected_counts);
  EXPECT_EQ(first_difference(split, expected_split), -1);
  EXPECT_EQ(download<cl_uint>(runtime, next_split_counts, blocks),
            split_counts_of(expected_split, blocks));
  // Each refined candidate in one slot; each kept one added once, after those before.
  std::vector<int> named(by_slot.begin(), by_slot.begin() + refined_next.size());
  std::sort(named.begin(), named.end());
  EXPECT_EQ(named, refined_next);
  EXPECT_EQ(by_slot[refined_next.size()], kIntPoison);
  std::vector<std::tuple<int, int, uint32_t, uint32_t>> added;
  for (size_t j = 0; j < kAddedBefore; ++j) {
    ASSERT_EQ(ar[j], kIntPoison) << "added link " << j << " was there before";
  }
  for (size_t j = kAddedBefore; j < kAddedBefore + kept.size(); ++j) {
    added.emplace_back(ar[j], as[j], bits_of(af[j]), bits_of(av[j]));
  }
  EXPECT_EQ(ar[kAddedBefore + kept.size()], kIntPoison);
  std::sort(added.begin(), added.end());
  std::sort(kept.begin(), kept.end());
  EXPECT_EQ(added, kept);
  // Each receiver's added links numbered after its arrivals before, each number once.
  std::vector<cl_uint> expected_arrivals = arrivals_before;
  for (const auto& link : kept) ++expected_arrivals[std::get<0>(link)];
  EXPECT_EQ(arrivals_after, expected_arrivals);
  std::map<int, std::vector<cl_uint>> numbers_of;
  for (size_t j = 0; j < kAddedBefore; ++j) EXPECT_EQ(numbers[j], kUintPoison);
  for (size_t j = kAddedBefore; j < kAddedBefore + kept.size(); ++j) {
    ASSERT_TRUE(ar[j] >= 0 && ar[j] < static_cast<int>(nodes_count)) << "added link " << j;
    numbers_of[ar[j]].push_back(numbers[j]);
  }
  EXPECT_EQ(numbers[kAddedBefore + kept.size()], kUintPoison);
  EXPECT_LT(numbers_of.size(), kept.size()) << "no receiver got two links to number";
  for (auto& [receiver, got] : numbers_of) {
    std::sort(got.begin(), got.end());
    std::vector<cl_uint> expected(got.size());
    std::iota(expected.begin(), expected.end(), arrivals_before[receiver]);
    EXPECT_EQ(got, expected) << "receiver " << receiver;
  }
}

INSTANTIATE_TEST_SUITE_P(HierarchicalKernel, ReplaceLinks,
                         ::testing::Values(Packing{16, 0}, Packing{64, 0}, Packing{256, 0},
                                           Packing{256, 4}),
                         [](const ::testing::TestParamInfo<Packing>& info) {
                           return std::to_string(info.param.per_group) + "PerGroup" +
                                  (info.param.bound_factor > 0 ? "OverAFourTimesBound" : "");
                         });

// ---------------------------------------------------------------------------------------------
// The merge of an iteration's added links (hierarchy_merge.cl): scan_merged_sizes,
// scatter_merged, order_arrivals, from the kept flags scanned by blocks as decide_links leaves
// them

// A link by its bits (F and V are copied, not computed).
struct MergedLink {
  int receiver = 0, sender = 0;
  uint32_t form_factor = 0, visibility = 0;
  auto key() const { return std::tie(receiver, sender, form_factor, visibility); }
  bool operator==(const MergedLink& o) const { return key() == o.key(); }
};

std::ostream& operator<<(std::ostream& out, const MergedLink& l) {
  return out << "(" << l.receiver << " <- " << l.sender << ", F bits " << l.form_factor
             << ", V bits " << l.visibility << ")";
}

// A random iteration's end: links grouped by receiver over the nodes of a random hierarchy
// (long and empty segments among them), some refined (not kept), and added links to random
// receivers, old and new nodes, with distinct senders per receiver, in a random order, numbered
// among their receiver's in a random order (as the rounds' atomics number them). The
// merged arrays must hold, per node in node order, its kept links in their old order, then its
// added links by sender, every one once; the segment starts as a prefix sum with the link count
// last; the arrivals zeroed; the count of added links cleared and nothing else of the round's
// counts touched; nothing past the links written. The links fill whole scan blocks. Enough nodes
// that the segment sizes' scan has several blocks for scatter_merged to add, and again with the
// scan completed first and no blocks to add, the same bits.
TEST_F(HierarchicalKernel, MergePlacesKeptAndAddedLinksGroupedByReceiver) {
  constexpr size_t kNodes = 2600, kOld = 2200;
  Random random(9009);
  std::vector<cl_int> link_begin(kNodes + 1, 0), link_count(kNodes, 0);
  std::vector<cl_int> receivers, senders;
  std::vector<cl_float> form_factors, visibilities;
  std::vector<cl_uchar> decisions;
  for (size_t n = 0; n < kOld; ++n) {
    link_begin[n] = static_cast<int>(receivers.size());
    const int count = n % 97 == 0 ? 700 : (random.uniform() < 0.3 ? 0 : 1 + random.below(6));
    for (int k = 0; k < count; ++k) {
      receivers.push_back(static_cast<int>(n));
      senders.push_back(static_cast<int>(random.below(kNodes)));
      form_factors.push_back(static_cast<float>(random.uniform(0.001, 0.5)));
      visibilities.push_back(static_cast<float>(random.uniform(0.1, 1.0)));
      decisions.push_back(random.uniform() < 0.7 ? HR_KEEP : HR_SPLIT_RECEIVER + random.below(2));
    }
    link_count[n] = count;
  }
  // A whole number of scan blocks (the last old node's segment made longer): the link count's
  // entry of the kept scan is then a block's end, 0.
  while (receivers.size() % (2 * kGroupSize) != 0) {
    receivers.push_back(static_cast<int>(kOld - 1));
    senders.push_back(static_cast<int>(random.below(kNodes)));
    form_factors.push_back(static_cast<float>(random.uniform(0.001, 0.5)));
    visibilities.push_back(static_cast<float>(random.uniform(0.1, 1.0)));
    decisions.push_back(random.uniform() < 0.7 ? HR_KEEP : HR_SPLIT_SENDER);
    ++link_count[kOld - 1];
  }
  // The new nodes have no links yet.
  for (size_t n = kOld; n <= kNodes; ++n) link_begin[n] = static_cast<int>(receivers.size());
  const size_t links = receivers.size();
  const size_t kept = std::count(decisions.begin(), decisions.end(), cl_uchar(HR_KEEP));
  ASSERT_GT(DeviceScan::blocks(links), 3u);

  std::vector<cl_int> added_receivers, added_senders;
  std::vector<cl_float> added_f, added_v;
  for (size_t n = 0; n < kNodes; ++n) {
    const int count = n % 89 == 0 ? 300 : (random.uniform() < 0.4 ? 0 : 1 + random.below(5));
    std::vector<int> picked;
    while (static_cast<int>(picked.size()) < count) {
      const int s = static_cast<int>(random.below(kNodes));
      if (std::find(picked.begin(), picked.end(), s) == picked.end()) picked.push_back(s);
    }
    for (const int s : picked) {
      added_receivers.push_back(static_cast<int>(n));
      added_senders.push_back(s);
      added_f.push_back(static_cast<float>(random.uniform(0.001, 0.5)));
      added_v.push_back(static_cast<float>(random.uniform(0.1, 1.0)));
    }
  }
  const size_t added = added_receivers.size();
  for (size_t i = added; i > 1; --i) {
    const size_t j = random.below(i);
    std::swap(added_receivers[i - 1], added_receivers[j]);
    std::swap(added_senders[i - 1], added_senders[j]);
    std::swap(added_f[i - 1], added_f[j]);
    std::swap(added_v[i - 1], added_v[j]);
  }
  const size_t merged = kept + added;
  // Each receiver's arrivals numbered in a random order.
  std::vector<cl_uint> arrival_counts(kNodes, 0), arrival_numbers(added);
  std::vector<std::vector<size_t>> arrivals_of(kNodes);
  for (size_t j = 0; j < added; ++j) arrivals_of[added_receivers[j]].push_back(j);
  for (std::vector<size_t>& of : arrivals_of) {
    for (size_t i = of.size(); i > 1; --i) std::swap(of[i - 1], of[random.below(i)]);
    for (size_t number = 0; number < of.size(); ++number) {
      arrival_numbers[of[number]] = cl_uint(number);
    }
  }
  for (size_t n = 0; n < kNodes; ++n) arrival_counts[n] = cl_uint(arrivals_of[n].size());

  std::vector<MergedLink> expected;
  std::vector<cl_int> expected_begin;
  for (size_t n = 0; n < kNodes; ++n) {
    expected_begin.push_back(static_cast<int>(expected.size()));
    if (n < kOld) {
      for (int k = link_begin[n]; k < link_begin[n] + link_count[n]; ++k) {
        if (decisions[k] != HR_KEEP) continue;
        expected.push_back(
            {receivers[k], senders[k], bits_of(form_factors[k]), bits_of(visibilities[k])});
      }
    }
    std::vector<MergedLink> arrivals;
    for (size_t j = 0; j < added; ++j) {
      if (added_receivers[j] != static_cast<int>(n)) continue;
      arrivals.push_back(
          {added_receivers[j], added_senders[j], bits_of(added_f[j]), bits_of(added_v[j])});
    }
    std::sort(arrivals.begin(), arrivals.end(),
              [](const MergedLink& a, const MergedLink& b) { return a.sender < b.sender; });
    expected.insert(expected.end(), arrivals.begin(), arrivals.end());
  }
  expected_begin.push_back(static_cast<int>(expected.size()));
  ASSERT_EQ(expected.size(), merged);

  ClRuntime& runtime = shared_runtime();
  const cl::Program program = hierarchy_program(runtime, "hierarchy_merge.cl");
  BoundKernel<ScanMergedSizes> sizes(program);
  BoundKernel<ScatterMerged> scatter(program);
  BoundKernel<OrderArrivals> order(program);
  const DeviceBuffer<cl_int> begin_buffer(upload(runtime, link_begin));
  const DeviceBuffer<cl_int> count_buffer(upload(runtime, link_count));
  const DeviceBuffer<cl_int> r_buffer(upload(runtime, receivers));
  const DeviceBuffer<cl_int> s_buffer(upload(runtime, senders));
  const DeviceBuffer<cl_float> f_buffer(upload(runtime, form_factors));
  const DeviceBuffer<cl_float> v_buffer(upload(runtime, visibilities));
  const DeviceBuffer<cl_uchar> d_buffer(upload(runtime, decisions));
  const DeviceBuffer<cl_int> ar_buffer(upload(runtime, added_receivers));
  const DeviceBuffer<cl_int> as_buffer(upload(runtime, added_senders));
  const DeviceBuffer<cl_float> af_buffer(upload(runtime, added_f));
  const DeviceBuffer<cl_float> av_buffer(upload(runtime, added_v));
  const KeptBlocks kept_blocks = kept_blocks_of(decisions, links);
  const DeviceBuffer<cl_uint> kept_scan(upload(runtime, kept_blocks.scan));
  const DeviceBuffer<cl_uint> kept_totals(upload(runtime, kept_blocks.totals));
  const DeviceBuffer<cl_uint> arrivals(upload(runtime, arrival_counts));
  const DeviceBuffer<cl_uint> numbers(upload(runtime, arrival_numbers));
  const DeviceBuffer<cl_int> next_count(poisoned(runtime, kNodes, kIntPoison));
  const DeviceBuffer<cl_uint> segment_scan(poisoned(runtime, kNodes + 1, kUintPoison));
  DeviceScan scan(runtime);
  const size_t segment_blocks = DeviceScan::blocks(kNodes);
  ASSERT_GE(segment_blocks, 3u);
  const DeviceBuffer<cl_uint> segment_totals = scan.block_totals(kNodes);

  sizes.set<ScanMergedSizes::node_count>(cl_uint(kNodes))
      .set<ScanMergedSizes::link_begin>(begin_buffer)
      .set<ScanMergedSizes::link_count_of>(count_buffer)
      .set<ScanMergedSizes::kept_scan>(kept_scan)
      .set<ScanMergedSizes::kept_totals>(kept_totals)
      .set<ScanMergedSizes::arrivals>(arrivals)
      .set<ScanMergedSizes::next_count>(next_count)
      .set<ScanMergedSizes::segment_scan>(segment_scan)
      .set<ScanMergedSizes::block_totals>(segment_totals)
      .launch(runtime, segment_blocks * kGroupSize);
  EXPECT_EQ(download<cl_uint>(runtime, arrivals, kNodes), std::vector<cl_uint>(kNodes, 0))
      << "arrivals left for the next merge";

  // The merge's last two kernels into fresh arrays, from a partly or wholly scanned segment scan.
  struct Output {
    std::vector<MergedLink> links;
    std::vector<cl_int> begin;
    std::vector<cl_uint> counts;
  };
  const auto place = [&](BoundKernel<ScatterMerged>& scatter_kernel,
                         const DeviceBuffer<cl_uint>& scanned, int blocks_to_add) {
    const DeviceBuffer<cl_int> next_begin(poisoned(runtime, kNodes + 2, kIntPoison));
    const DeviceBuffer<cl_int> nr(poisoned(runtime, merged + 1, kIntPoison));
    const DeviceBuffer<cl_int> ns(poisoned(runtime, merged + 1, kIntPoison));
    const DeviceBuffer<cl_float> nf(poisoned(runtime, merged + 1, kPoison));
    const DeviceBuffer<cl_float> nv(poisoned(runtime, merged + 1, kPoison));
    const DeviceBuffer<cl_int> merge_order(poisoned(runtime, merged + 1, kIntPoison));
    const DeviceBuffer<cl_uint> counts(
        upload(runtime, std::vector<cl_uint>{5, 6, cl_uint(added), 8, 9}));
    scatter_kernel.set<ScatterMerged::link_count>(cl_int(links))
        .set<ScatterMerged::link_receivers>(r_buffer)
        .set<ScatterMerged::link_senders>(s_buffer)
        .set<ScatterMerged::link_form_factors>(f_buffer)
        .set<ScatterMerged::link_visibilities>(v_buffer)
        .set<ScatterMerged::link_decisions>(d_buffer)
        .set<ScatterMerged::kept_scan>(kept_scan)
        .set<ScatterMerged::kept_totals>(kept_totals)
        .set<ScatterMerged::link_begin>(begin_buffer)
        .set<ScatterMerged::link_count_of>(count_buffer)
        .set<ScatterMerged::segment_scan>(scanned)
        .set<ScatterMerged::segment_totals>(segment_totals)
        .set<ScatterMerged::segment_blocks>(cl_int(blocks_to_add))
        .set<ScatterMerged::node_count>(cl_int(kNodes))
        .set<ScatterMerged::next_begin>(next_begin)
        .set<ScatterMerged::next_receivers>(nr)
        .set<ScatterMerged::next_senders>(ns)
        .set<ScatterMerged::next_form_factors>(nf)
        .set<ScatterMerged::next_visibilities>(nv)
        .set<ScatterMerged::added_count>(cl_int(added))
        .set<ScatterMerged::added_receivers>(ar_buffer)
        .set<ScatterMerged::arrival_numbers>(numbers)
        .set<ScatterMerged::merge_order>(merge_order)
        .set<ScatterMerged::round_counts>(counts)
        .launch(runtime, launch_size(std::max({links, added, kNodes + 1})));
    order.set<OrderArrivals::added_count>(cl_int(added))
        .set<OrderArrivals::added_receivers>(ar_buffer)
        .set<OrderArrivals::added_senders>(as_buffer)
        .set<OrderArrivals::added_form_factors>(af_buffer)
        .set<OrderArrivals::added_visibilities>(av_buffer)
        .set<OrderArrivals::link_begin>(begin_buffer)
        .set<OrderArrivals::link_count_of>(count_buffer)
        .set<OrderArrivals::kept_scan>(kept_scan)
        .set<OrderArrivals::kept_totals>(kept_totals)
        .set<OrderArrivals::next_begin>(next_begin)
        .set<OrderArrivals::next_count>(next_count)
        .set<OrderArrivals::merge_order>(merge_order)
        .set<OrderArrivals::next_receivers>(nr)
        .set<OrderArrivals::next_senders>(ns)
        .set<OrderArrivals::next_form_factors>(nf)
        .set<OrderArrivals::next_visibilities>(nv)
        .launch(runtime, launch_size(added));
    Output out;
    const std::vector<cl_int> r = download<cl_int>(runtime, nr, merged + 1);
    const std::vector<cl_int> s = download<cl_int>(runtime, ns, merged + 1);
    const std::vector<cl_float> f = download<cl_float>(runtime, nf, merged + 1);
    const std::vector<cl_float> v = download<cl_float>(runtime, nv, merged + 1);
    EXPECT_EQ(r[merged], kIntPoison) << "a link past the merged ones";
    for (size_t k = 0; k < merged; ++k) {
      out.links.push_back({r[k], s[k], bits_of(f[k]), bits_of(v[k])});
    }
    out.begin = download<cl_int>(runtime, next_begin, kNodes + 2);
    out.counts = download<cl_uint>(runtime, counts, 5);
    return out;
  };
  const Output partly = place(scatter, segment_scan, static_cast<int>(segment_blocks));
  // scan_totals with one total per run of its local scan.
  BoundKernel<ScatterMerged> scatter_by_runs(
      runtime.build("hierarchy_merge_runs",
                    program_source("hierarchy_merge.cl"),
                    kGroupOptions + " -DSCATTER_SCANNED_BLOCKS=" + std::to_string(2 * kGroupSize)));
  const Output by_runs = place(scatter_by_runs, segment_scan, static_cast<int>(segment_blocks));
  scan.finish(DeviceBuffer<cl_uint>(segment_scan), kNodes);
  const Output whole = place(scatter, segment_scan, 0);
  for (const Output* out : {&partly, &by_runs, &whole}) {
    SCOPED_TRACE(out == &partly    ? "totals added by scatter_merged"
                 : out == &by_runs ? "one total per run"
                                   : "scan completed first");
    EXPECT_EQ(std::vector<cl_int>(out->begin.begin(), out->begin.end() - 1), expected_begin);
    EXPECT_EQ(out->begin[kNodes + 1], kIntPoison) << "a start past the nodes";
    EXPECT_EQ(out->counts, (std::vector<cl_uint>{5, 6, 0, 8, 9}));
    const long wrong = first_difference(out->links, expected);
    EXPECT_EQ(wrong, -1) << "link " << wrong << ": " << out->links[wrong] << ", expected "
                         << expected[wrong];
  }
}

// ---------------------------------------------------------------------------------------------
// gather_links

// Random segments (laid out in a random order of the nodes, some empty, most up to 40 links, a
// few up to 200: longer than the lanes of a node many times over), F, V (some links fully
// occluded, as kept ones may be), what the senders send (t B in xyz, their column scale t in w:
// 1 at a fifth of them, else 0.5 to 2) and rho, against gather() of the CPU solver on the same
// float values (its B other values than what is sent, so a gather of B would not match): Bg of
// the sent light, and the links' F t summed without and with V (linked_form_factors, the CPU's
// linked_form_factor and linked_visible_form_factor). Sums of positive float terms, each lane
// adding at most 25 and the lanes' sums a tree of depth 3: within some 30 ulps, 1e-5 relative.
// A node without links gets exact zeros; Bg's w is 0 (t is no radiosity; rho's w is 0 too, as
// upload_roots leaves it). A second run gives the same bits.
TEST_F(HierarchicalKernel, GatherLinksMatchesTheCpuGatherAndRepeats) {
  constexpr double kRelative = 1e-5;
  Random random(8008);
  Hierarchy h(grid_scene(8008));
  split_randomly(h, random, 150, 4);
  const size_t nodes = h.size();
  std::vector<cl_float4> sent(nodes), reflectance(nodes);
  int scaled_senders = 0;
  for (size_t n = 0; n < nodes; ++n) {
    const double t = random.uniform() < 0.2 ? 1.0 : random.uniform(0.5, 2);
    scaled_senders += t != 1.0;
    sent[n] = float4_of({random.uniform(0, 5), random.uniform(0, 5), random.uniform(0, 5)}, t);
    reflectance[n] =
        float4_of({random.uniform(0.05, 1), random.uniform(0.05, 1), random.uniform(0.05, 1)});
    h.sent[n] = dvec3_of(sent[n]);
    h.sent_scale[n] = sent[n].s[3];
    // B is not what is sent: gather must not read it.
    h.radiosity[n] = glm::dvec3(100.0 + n);
    h.reflectance[n] = dvec3_of(reflectance[n]);
  }
  ASSERT_GT(scaled_senders, static_cast<int>(nodes / 2));
  ASSERT_LT(scaled_senders, static_cast<int>(nodes));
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
      const double kind_of_v = random.uniform();
      const float v = kind_of_v < 0.1   ? 0.0f
                      : kind_of_v < 0.6 ? 1.0f
                                        : static_cast<float>(random.uniform(0.05, 1));
      senders.push_back(s);
      form_factors.push_back(f);
      visibilities.push_back(v);
      h.links[n].push_back({s, v, double(f)});
    }
  }
  gather(h, 1);
  // The F sums without the senders' scales, which the kernel's must not be.
  std::vector<double> unscaled(nodes, 0.0);
  for (size_t n = 0; n < nodes; ++n) {
    for (const HierarchyLink& link : h.links[n]) unscaled[n] += link.form_factor;
  }

  ClRuntime& runtime = shared_runtime();
  BoundKernel<GatherLinks> kernel(build_program(runtime, "hierarchy_solve.cl"));
  const DeviceBuffer<cl_int> begin_buffer(upload(runtime, link_begin));
  const DeviceBuffer<cl_int> count_buffer(upload(runtime, link_count));
  const DeviceBuffer<cl_int> senders_buffer(upload(runtime, senders));
  const DeviceBuffer<cl_float> form_factors_buffer(upload(runtime, form_factors));
  const DeviceBuffer<cl_float> visibilities_buffer(upload(runtime, visibilities));
  const DeviceBuffer<cl_float4> sent_buffer(upload(runtime, sent));
  const DeviceBuffer<cl_float4> reflectance_buffer(upload(runtime, reflectance));
  std::vector<cl_float4> runs[2];
  std::vector<cl_float2> linked_runs[2];
  for (int run = 0; run < 2; ++run) {
    const DeviceBuffer<cl_float4> gathered(poisoned(runtime, nodes, cl_float4(poison4())));
    const DeviceBuffer<cl_float2> linked(poisoned(runtime, nodes, cl_float2{{kPoison, kPoison}}));
    kernel.set<GatherLinks::node_count>(cl_int(nodes))
        .set<GatherLinks::link_begin>(begin_buffer)
        .set<GatherLinks::link_count_of>(count_buffer)
        .set<GatherLinks::senders>(senders_buffer)
        .set<GatherLinks::form_factors>(form_factors_buffer)
        .set<GatherLinks::visibilities>(visibilities_buffer)
        .set<GatherLinks::sent>(sent_buffer)
        .set<GatherLinks::reflectance>(reflectance_buffer)
        .set<GatherLinks::gathered>(gathered)
        .set<GatherLinks::linked_form_factors>(linked)
        .launch(runtime, launch_size(nodes * kGatherLanes));
    runs[run] = download<cl_float4>(runtime, gathered, nodes);
    linked_runs[run] = download<cl_float2>(runtime, linked, nodes);
  }
  int partly_hidden = 0, rescaled = 0;
  for (size_t n = 0; n < nodes; ++n) {
    for (int c = 0; c < 3; ++c) {
      const double cpu = h.gathered[n][c];
      ASSERT_NEAR(runs[0][n].s[c], cpu, kRelative * cpu) << "node " << n << ", channel " << c;
      if (link_count[n] == 0) {
        ASSERT_TRUE(same_bits(runs[0][n].s[c], 0.0f)) << "node " << n << " has no links";
      }
    }
    ASSERT_TRUE(same_bits(runs[0][n].s[3], 0.0f)) << "node " << n << "'s Bg has a w";
    rescaled += std::abs(h.linked_form_factor[n] - unscaled[n]) > 0.01 * unscaled[n];
    const double cpu_linked[2] = {h.linked_form_factor[n], h.linked_visible_form_factor[n]};
    for (int k = 0; k < 2; ++k) {
      ASSERT_NEAR(linked_runs[0][n].s[k], cpu_linked[k], kRelative * cpu_linked[k])
          << "node " << n << (k == 0 ? ", linked F" : ", linked F V");
      if (link_count[n] == 0) {
        ASSERT_TRUE(same_bits(linked_runs[0][n].s[k], 0.0f)) << "node " << n << " has no links";
      }
    }
    partly_hidden += cpu_linked[1] < (1.0 - 1e-3) * cpu_linked[0];
    ASSERT_TRUE(same_bits4(runs[1][n], runs[0][n])) << "node " << n << " differs on the second run";
    ASSERT_TRUE(same_bits(linked_runs[1][n].s[0], linked_runs[0][n].s[0]) &&
                same_bits(linked_runs[1][n].s[1], linked_runs[0][n].s[1]))
        << "node " << n << "'s linked F differs on the second run";
  }
  // Not trivial: V takes from the sum of F V at most nodes, the senders' t changes their F sums.
  EXPECT_GT(partly_hidden, static_cast<int>(nodes / 2));
  EXPECT_GT(rescaled, static_cast<int>(nodes / 2));
}

// ---------------------------------------------------------------------------------------------
// sum_columns

// Random links (receivers leaves and interior nodes alike, about 30 of them to each of a fifth
// of the nodes, the others sending none; F from 1e-3 to 0.3 of the sender's view of the
// receiver, F A_r / A_s, so the shares are as the scene's, below 1; V any, fully occluded ones
// among them, which count as unoccluded) and row scales from 0.5 to 2 in the ambient gains' w
// (their xyz other values), against sum_columns() of the CPU on the same float values: each
// sender's column sum, sum over its links of A_r (times the receiver's row scale where it is
// not a leaf) F / A_s, in fixed point (round(c * COLUMN_FIXED_POINT)) from zero, within half a
// unit per link (each share rounded to an integer) plus the shares' float rounding (3 operations,
// 1e-6 of the share), and rounded to nearest, not down: the errors of all the links add up to
// less than a tenth of a unit per link (truncating would take half a unit). Links past the count,
// where the launch runs on, add nothing; nothing past the nodes is written. A second launch on the
// sums adds the same integers again: twice them, bit for bit (integer atomics, in any order).
TEST_F(HierarchicalKernel, SumColumnsMatchesTheCpuColumnSumsInFixedPoint) {
  {
    const std::string source = program_source("hierarchy_solve.cl");
    const std::string name = "#define COLUMN_FIXED_POINT ";
    const size_t at = source.find(name);
    ASSERT_NE(at, std::string::npos);
    EXPECT_EQ(std::stod(source.substr(at + name.size())), kColumnFixedPoint);
  }
  constexpr size_t kLinks = 6000;
  constexpr double kShareRelative = 1e-6;
  Random random(1313);
  Hierarchy h(grid_scene(1313));
  split_randomly(h, random, 250, 4);
  const size_t nodes = h.size();
  for (size_t n = 0; n < nodes; ++n) {
    h.row_scale[n] = random.uniform(0.5, 2);
    h.own_scale[n] = random.uniform(0.5, 2);
    h.ambient_gain[n] = glm::dvec3(random.uniform(0.1, 0.9));
  }
  const NodeValues values = node_values(h);
  for (size_t n = 0; n < nodes; ++n) {
    h.area[n] = values.areas[n];
    h.row_scale[n] = values.ambient_gains[n].s[3];
    h.own_scale[n] = values.sent_gains[n].s[3];
  }
  std::vector<int> pool;
  for (size_t n = 0; n < nodes; ++n) {
    if (random.uniform() < 0.2) pool.push_back(static_cast<int>(n));
  }
  // A node that sends through no link of the count, only through those past it.
  int unsent = -1;
  for (size_t n = 0; n < nodes && unsent < 0; ++n) {
    if (std::find(pool.begin(), pool.end(), static_cast<int>(n)) == pool.end()) {
      unsent = static_cast<int>(n);
    }
  }
  ASSERT_GE(unsent, 0);
  const size_t launched = round_up(kLinks, kGroupSize);
  ASSERT_GT(launched, kLinks) << "work-items past the count";
  std::vector<cl_int> receivers, senders;
  std::vector<cl_float> form_factors;
  std::vector<int> links_of(nodes, 0);
  std::vector<double> tolerance(nodes, 0.0);
  int to_interior = 0;
  for (size_t k = 0; k < launched; ++k) {
    const int r = static_cast<int>(random.below(nodes));
    const int s = k < kLinks ? pool[random.below(pool.size())] : unsent;
    const double reverse = random.uniform(1e-3, 0.3);
    const float f = static_cast<float>(std::min(1.0, reverse * h.area[s] / h.area[r]));
    receivers.push_back(r);
    senders.push_back(s);
    form_factors.push_back(f);
    if (k >= kLinks) continue;
    const float v = random.uniform() < 0.2 ? 0.0f : static_cast<float>(random.uniform(0, 1));
    h.links[r].push_back({s, v, double(f)});
    const bool leaf = h.is_leaf(r);
    to_interior += !leaf;
    const double share = h.area[r] * (leaf ? h.own_scale[r] : h.row_scale[r]) * f / h.area[s];
    ++links_of[s];
    tolerance[s] += 0.5 + kShareRelative * share * kColumnFixedPoint;
  }
  h.column_sum.assign(nodes, 5.0);  // replaced
  sum_columns(h, 2);
  EXPECT_GT(to_interior, static_cast<int>(kLinks / 5)) << "links to interior nodes";
  EXPECT_LT(to_interior, static_cast<int>(kLinks * 4 / 5)) << "links to leaves";

  ClRuntime& runtime = shared_runtime();
  BoundKernel<SumColumns> kernel(build_program(runtime, "hierarchy_solve.cl"));
  const DeviceBuffer<cl_int> receivers_buffer(upload(runtime, receivers));
  const DeviceBuffer<cl_int> senders_buffer(upload(runtime, senders));
  const DeviceBuffer<cl_float> form_factors_buffer(upload(runtime, form_factors));
  const DeviceBuffer<cl_float> areas(upload(runtime, values.areas));
  const DeviceBuffer<cl_int> first_child(upload(runtime, values.first_child));
  const DeviceBuffer<cl_float4> gains(upload(runtime, values.ambient_gains));
  const DeviceBuffer<cl_float4> sent_gains(upload(runtime, values.sent_gains));
  // Zero for the nodes (as add_ambient and split_nodes leave them), poison past them.
  std::vector<cl_uint> start(nodes, 0u);
  start.push_back(kUintPoison);
  const DeviceBuffer<cl_uint> sums(upload(runtime, start));
  const auto sum_launch = [&] {
    kernel.set<SumColumns::link_count>(cl_int(kLinks))
        .set<SumColumns::receivers>(receivers_buffer)
        .set<SumColumns::senders>(senders_buffer)
        .set<SumColumns::form_factors>(form_factors_buffer)
        .set<SumColumns::areas>(areas)
        .set<SumColumns::first_child>(first_child)
        .set<SumColumns::ambient_gains>(gains)
        .set<SumColumns::sent_gains>(sent_gains)
        .set<SumColumns::column_sums>(sums)
        .launch(runtime, launch_size(kLinks));
  };
  sum_launch();
  const std::vector<cl_uint> once = download<cl_uint>(runtime, sums, nodes + 1);
  EXPECT_EQ(once[nodes], kUintPoison) << "past the nodes";
  int many = 0;
  double largest = 0.0, error = 0.0;
  for (size_t n = 0; n < nodes; ++n) {
    SCOPED_TRACE("node " + std::to_string(n) + ", " + std::to_string(links_of[n]) + " links");
    if (links_of[n] == 0) {
      ASSERT_EQ(once[n], 0u) << (static_cast<int>(n) == unsent ? "links past the count" : "");
      continue;
    }
    const double expected = h.column_sum[n] * kColumnFixedPoint;
    ASSERT_NEAR(double(once[n]), expected, tolerance[n]);
    error += double(once[n]) - expected;
    many += links_of[n] >= 10;
    largest = std::max(largest, h.column_sum[n]);
  }
  EXPECT_GT(many, static_cast<int>(pool.size() * 3 / 4)) << "senders of many links";
  EXPECT_GT(largest, 1.0) << "column sums of more than one link's share";
  EXPECT_LT(std::abs(error), 0.1 * kLinks) << "the shares rounded to nearest";
  sum_launch();
  const std::vector<cl_uint> twice = download<cl_uint>(runtime, sums, nodes + 1);
  for (size_t n = 0; n < nodes; ++n) ASSERT_EQ(twice[n], 2 * once[n]) << "node " << n;
  EXPECT_EQ(twice[nodes], kUintPoison) << "past the nodes";
  const std::vector<cl_float4> gains_after = download<cl_float4>(runtime, gains, nodes);
  for (size_t n = 0; n < nodes; ++n) {
    ASSERT_TRUE(same_bits4(gains_after[n], values.ambient_gains[n])) << "gains of node " << n;
  }
}

// ---------------------------------------------------------------------------------------------
// pull_leaves (with the level lists), pull_level, pull_top_levels

// Where the change of B lies in a refine round's counts (ROUND_CHANGE_AT of the kernels).
constexpr int kRoundChangeAt = 3;
// The sums pull_leaves leaves per group (SUM_* of hierarchy_solve.cl): the change, A step and
// A (1 - ambient gain) from these lanes on (one per channel), and the area.
constexpr int kSumChange = 0, kSumStep = 1, kSumEscape = 4, kSumArea = 7, kSumLanes = 8;

// group_sum of hierarchy_solve.cl on the host, each of the eight sums on its own: each of
// kGroupSize lanes adds its stride of the groups' values in order, then a fixed tree. Float
// additions in the kernel's order, so the same bits.
std::array<float, kSumLanes> group_sum_on_host(const std::vector<cl_float8>& values) {
  std::vector<std::array<float, kSumLanes>> partial(kGroupSize);
  for (auto& p : partial) p.fill(0.0f);
  for (size_t lane = 0; lane < kGroupSize; ++lane) {
    for (size_t i = lane; i < values.size(); i += kGroupSize) {
      for (int k = 0; k < kSumLanes; ++k) partial[lane][k] += values[i].s[k];
    }
  }
  for (size_t span = kGroupSize / 2; span > 0; span >>= 1) {
    for (size_t lane = 0; lane < span; ++lane) {
      for (int k = 0; k < kSumLanes; ++k) partial[lane][k] += partial[lane + span][k];
    }
  }
  return partial[0];
}

// The ambient scale pull_top_levels writes for group sums `sums`: ambient_scale of each channel,
// in double on the float sums (the kernel divides in float: within a few ulps).
glm::dvec3 ambient_scale_of(const std::array<float, kSumLanes>& sums) {
  glm::dvec3 scale;
  for (int c = 0; c < 3; ++c) {
    scale[c] = ambient_scale(double(sums[kSumStep + c]), double(sums[kSumEscape + c]),
                             double(sums[kSumArea]));
  }
  return scale;
}

// A random hierarchy of 7 levels with random Bg, old B, rho, F sums of each node's links (F, and
// F V up to F, none at some nodes) and scene form factors, emitters among its surfaces: the
// level lists pull_leaves files from its level sizes (which split_nodes keeps) hold each level's
// nodes from the level's start, and pull_leaves (the push folded in), pull_level over the
// interior levels below the top three (one and two per launch) and pull_top_levels over those
// give B, the ambient gains (the row scale in w) and what each node sends (t B, t in w) and t
// times its gains of push_pull() on the CPU (on the same float values). A leaf's
// scene form factor is its own links' F plus 0.6 to 1.7 times the F it inherits (its
// ancestors'), so hr_link_normalization scales its inherited Bg and F V; at one leaf 3 times
// (the scale clamped at HR_MAX_NORMALIZATION), at one 0.25 times (scaled down, not clamped),
// at one half its own F (clamped at 0), and one leaf's ancestors have no linked F (the scale 1). The
// columns: every node has a column sum (in fixed point on the device, the same values in double
// on the CPU), its last t (0.5 to 2) in sent's w; a leaf's column, its own sum and its
// ancestors', is its scene form factor over 0.6 to 1.7, so t steps towards that, at one leaf
// over 3 and at one over 0.25 (its wanted scale clamped at HR_MAX_NORMALIZATION and the
// inverse), and at the leaf that inherits nothing it and its ancestors have no column sum (the
// wanted scale 1). Leaf
// B is E plus at most 7 Bg, interior B and gains area-weighted means through at most 6 levels,
// all of positive terms: 1e-5 relative (some 30 float roundings); t within 1e-5 too, what is
// sent (t B, t gain) within 2e-5. The sums over the leaves of
// each group of kGroupSize nodes may cancel (the change A sum |B_new - B_old|, the step
// A (B_new - B_old)), so their tolerances are 1e-5 of the sums of the terms' sizes over the
// group (A (B_new + B_old), A (1 + gain)); nothing is written past the groups, nor to Bg.
// pull_top_levels sums the groups' change into the round's counts in its fixed order (the same bits
// as on the host), writes the ambient scale (ambient_scale of the summed steps, escapes and area:
// within a few ulps of it in double on the float sums, and of the CPU's within the sums'
// tolerances) and zeroes the lists' counters. pull_top_levels over every interior level gives the
// same bits, over none it only sums (a channel with no escape gets scale 0), and pull_leaves not
// listing files nothing (nor, not balancing, changes any t: the same bits again). Without
// balance_columns, from the inputs again, every leaf keeps its last t bit for bit and sends it
// times its B, as push_pull(h, false). add_ambient then adds scale times gain to every node's B
// and scale times its sent gain to what it sends, as add_ambient_step on the CPU, zeroes the
// column sums, and writes nothing past the node count.
TEST_F(HierarchicalKernel, LevelListsAndPushPullMatchTheCpu) {
  constexpr double kRelative = 1e-5;
  constexpr int kLevelCount = 16;  // as RoundCountsReader::kMaxLevels lists them
  Random random(9009);
  Hierarchy h(grid_scene(9009));
  split_randomly(h, random, 300, 6);
  const size_t nodes = h.size();
  for (size_t n = 0; n < nodes; ++n) {
    h.gathered[n] = glm::dvec3{random.uniform(0, 1), random.uniform(0, 1), random.uniform(0, 1)};
    h.radiosity[n] = glm::dvec3{random.uniform(0, 3), random.uniform(0, 3), random.uniform(0, 3)};
    h.reflectance[n] = glm::dvec3{random.uniform(0.05, 0.95), random.uniform(0.05, 0.95),
                                  random.uniform(0.05, 0.95)};
    h.linked_form_factor[n] = random.uniform(0.01, 0.12);
    h.linked_visible_form_factor[n] =
        random.uniform() < 0.2 ? 0.0 : h.linked_form_factor[n] * random.uniform(0.3, 1);
    // Read at leaves only: at interior nodes any value.
    h.scene_form_factor[n] = random.uniform(0, 1);
  }
  // The linked F a node inherits: its ancestors' (the F of the links whose Bg it inherits).
  const auto inherited_form_factor = [&](int n) {
    double sum = 0.0;
    for (int p = h.parent[n]; p >= 0; p = h.parent[p]) sum += h.linked_form_factor[p];
    return sum;
  };
  // The special leaves (below level 1, so with ancestors above their parents): one that
  // inherits no linked F (its ancestors have none), one clamped above, two below (one of them
  // seeing less than its own links).
  std::vector<int> deep_leaves;
  for (size_t n = 0; n < nodes; ++n) {
    if (h.is_leaf(static_cast<int>(n)) && h.level[n] >= 2) deep_leaves.push_back(int(n));
  }
  ASSERT_GE(deep_leaves.size(), 4u);
  const int uninherited = deep_leaves.front(), clamped_above = deep_leaves.back(),
            scaled_down = deep_leaves[deep_leaves.size() / 2],
            below_own = deep_leaves[deep_leaves.size() / 3];
  for (int p = h.parent[uninherited]; p >= 0; p = h.parent[p]) {
    h.linked_form_factor[p] = h.linked_visible_form_factor[p] = 0.0;
  }
  for (size_t n = 0; n < nodes; ++n) {
    const int node = static_cast<int>(n);
    if (!h.is_leaf(node)) continue;
    const double own = h.linked_form_factor[n], inherited = inherited_form_factor(node);
    const double factor = node == clamped_above   ? 3.0
                          : node == scaled_down ? 0.25
                                                  : random.uniform(0.6, 1.7);
    h.scene_form_factor[n] = node == uninherited ? 0.7
                             : node == below_own ? 0.5 * own
                                                 : own + factor * inherited;
  }
  // The columns: small sums at every node (none at a fifth), a leaf's own sum making up its
  // column; the last t of every node (the interior nodes' replaced by the pull).
  const int column_above = deep_leaves[deep_leaves.size() / 4],
            column_below = deep_leaves[3 * deep_leaves.size() / 4];
  ASSERT_EQ(std::set<int>(
                {uninherited, clamped_above, scaled_down, below_own, column_above, column_below})
                .size(),
            6u);
  for (size_t n = 0; n < nodes; ++n) {
    h.column_sum[n] = random.uniform() < 0.2 ? 0.0 : random.uniform(0.001, 0.03);
    h.sent_scale[n] = random.uniform(0.5, 2);
    h.sent[n] = glm::dvec3{random.uniform(0, 3), random.uniform(0, 3), random.uniform(0, 3)};
  }
  for (int p = uninherited; p >= 0; p = h.parent[p]) h.column_sum[p] = 0.0;
  const auto ancestors_column = [&](int n) {
    double sum = 0.0;
    for (int p = h.parent[n]; p >= 0; p = h.parent[p]) sum += h.column_sum[p];
    return sum;
  };
  for (size_t n = 0; n < nodes; ++n) {
    const int node = static_cast<int>(n);
    if (!h.is_leaf(node) || node == uninherited) continue;
    const double factor = node == column_above   ? 3.0
                          : node == column_below ? 0.25
                                                 : random.uniform(0.6, 1.7);
    h.column_sum[n] = std::max(0.0, h.scene_form_factor[n] / factor - ancestors_column(node));
  }
  // The CPU reference on the values the device gets.
  const NodeValues values = node_values(h);
  std::vector<cl_float2> linked(nodes);
  for (size_t n = 0; n < nodes; ++n) {
    linked[n] = {{static_cast<float>(h.linked_form_factor[n]),
                  static_cast<float>(h.linked_visible_form_factor[n])}};
    h.area[n] = values.areas[n];
    h.emission[n] = dvec3_of(values.emission[n]);
    h.reflectance[n] = dvec3_of(values.reflectance[n]);
    h.gathered[n] = dvec3_of(values.gathered[n]);
    h.radiosity[n] = dvec3_of(values.radiosity[n]);
    h.scene_form_factor[n] = values.scene_form_factors[n];
    h.linked_form_factor[n] = linked[n].s[0];
    h.linked_visible_form_factor[n] = linked[n].s[1];
    h.sent_scale[n] = values.sent[n].s[3];
    h.column_sum[n] = values.column_sums[n] / kColumnFixedPoint;
  }
  const std::vector<glm::dvec3> old_radiosity = h.radiosity;
  // The leaves' wanted column scales, as push_pull takes them.
  int column_at_most = 0, column_at_least = 0, column_steps = 0;
  for (size_t n = 0; n < nodes; ++n) {
    const int node = static_cast<int>(n);
    if (!h.is_leaf(node)) continue;
    const double column = h.column_sum[n] + ancestors_column(node);
    const double wanted = hr_column_normalization(h.scene_form_factor[n], column);
    if (node == uninherited) {
      EXPECT_EQ(column, 0.0);
      EXPECT_EQ(wanted, 1.0) << "no column: not scaled";
    }
    if (node == column_above) {
      EXPECT_EQ(wanted, HR_MAX_NORMALIZATION);
    }
    if (node == column_below) {
      EXPECT_EQ(wanted, 1.0 / HR_MAX_NORMALIZATION);
    }
    column_at_most += wanted == HR_MAX_NORMALIZATION;
    column_at_least += wanted == 1.0 / HR_MAX_NORMALIZATION;
    column_steps += std::abs(hr_column_step(h.sent_scale[n], wanted) / h.sent_scale[n] - 1) > 0.05;
  }
  EXPECT_GE(column_at_most, 1);
  EXPECT_GE(column_at_least, 1);
  const Hierarchy unpushed = h;
  // The leaves' scales, as push_pull takes them.
  std::vector<double> normalization(nodes, 1.0);
  int scaled = 0, at_most = 0, at_zero = 0;
  for (size_t n = 0; n < nodes; ++n) {
    const int node = static_cast<int>(n);
    if (!h.is_leaf(node)) continue;
    normalization[n] = hr_link_normalization(h.scene_form_factor[n], h.linked_form_factor[n],
                                             inherited_form_factor(node));
    scaled += std::abs(normalization[n] - 1.0) > 0.05;
    at_most += normalization[n] == HR_MAX_NORMALIZATION;
    at_zero += normalization[n] == 0.0;
  }
  EXPECT_EQ(normalization[uninherited], 1.0) << "nothing inherited: not scaled";
  EXPECT_EQ(normalization[clamped_above], HR_MAX_NORMALIZATION);
  EXPECT_NEAR(normalization[scaled_down], 0.25, 1e-6);  // of float-rounded F
  EXPECT_EQ(normalization[below_own], 0.0);
  EXPECT_EQ(at_most, 1);
  EXPECT_EQ(at_zero, 1);
  const PushPullSums cpu_sums = push_pull(h);
  Hierarchy with_ambient = h;
  const glm::dvec3 cpu_scale = add_ambient_step(with_ambient, cpu_sums);
  const int depth = *std::max_element(h.level.begin(), h.level.end());
  ASSERT_GE(depth, 5);
  const size_t dark = std::count(h.emission.begin(), h.emission.end(), glm::dvec3(0.0));
  ASSERT_TRUE(dark > 0 && dark < nodes) << "emitters and non-emitters";
  EXPECT_GT(scaled, static_cast<int>(nodes / 3)) << "leaves whose inherited Bg is scaled";
  EXPECT_GT(column_steps, static_cast<int>(nodes / 3)) << "leaves whose t steps";
  int own_columns = 0, inherited_columns = 0;
  for (size_t n = 0; n < nodes; ++n) {
    if (!h.is_leaf(static_cast<int>(n))) continue;
    own_columns += unpushed.column_sum[n] > 0.0;
    inherited_columns += ancestors_column(static_cast<int>(n)) > 0.0;
  }
  EXPECT_GT(own_columns, static_cast<int>(nodes / 3)) << "leaves with a column sum of their own";
  EXPECT_GT(inherited_columns, static_cast<int>(nodes / 2)) << "leaves whose ancestors have one";

  ClRuntime& runtime = shared_runtime();
  const cl::Program program = build_program(runtime, "hierarchy_solve.cl");
  BoundKernel<PullLeaves> pull_leaves(program);
  BoundKernel<PullLevel> pull_level(program);
  BoundKernel<PullTopLevels> pull_top_levels(program);
  BoundKernel<AddAmbient> add_ambient(program);
  const NodeBuffers buffers(runtime, values);
  const DeviceBuffer<cl_float2> linked_buffer(upload(runtime, linked));
  const DeviceBuffer<cl_float4> gains(poisoned(runtime, nodes, poison4()));
  const DeviceBuffer<cl_float4> sent_gains(poisoned(runtime, nodes, poison4()));
  std::vector<cl_uint> sizes(kLevelCount, 0);
  for (size_t n = 0; n < nodes; ++n) ++sizes[h.level[n]];
  std::vector<cl_uint> round_counts(kRoundLevelsAt, 7);
  round_counts.insert(round_counts.end(), sizes.begin(), sizes.end());
  const DeviceBuffer<cl_uint> counts(upload(runtime, round_counts));
  const DeviceBuffer<cl_uint> level_fill(upload(runtime, std::vector<cl_uint>(kLevelCount, 0)));
  const DeviceBuffer<cl_int> level_nodes(poisoned(runtime, nodes, kIntPoison));
  const size_t groups = round_up(nodes, kGroupSize) / kGroupSize;
  ASSERT_GE(groups, 3u);
  cl_float8 poison8;
  for (float& v : poison8.s) v = kPoison;
  // One group's sums more than the launch covers, which must stay poisoned (8 floats a group).
  const DeviceBuffer<cl_float> change(poisoned(runtime, groups + 1, poison8));
  const DeviceBuffer<cl_float4> ambient(poisoned(runtime, 1, poison4()));
  const auto leaves = [&](bool list, const DeviceBuffer<cl_int>& lists, bool balance) {
    pull_leaves.set<PullLeaves::node_count>(cl_int(nodes))
        .set<PullLeaves::parents>(buffers.parents)
        .set<PullLeaves::first_child>(buffers.first_child)
        .set<PullLeaves::areas>(buffers.areas)
        .set<PullLeaves::emission>(buffers.emission)
        .set<PullLeaves::reflectance>(buffers.reflectance)
        .set<PullLeaves::gathered>(buffers.gathered)
        .set<PullLeaves::linked_form_factors>(linked_buffer)
        .set<PullLeaves::scene_form_factors>(buffers.scene_form_factors)
        .set<PullLeaves::balance_columns>(cl_int(balance))
        .set<PullLeaves::column_sums>(buffers.column_sums)
        .set<PullLeaves::radiosity>(buffers.radiosity)
        .set<PullLeaves::ambient_gains>(gains)
        .set<PullLeaves::sent>(buffers.sent)
        .set<PullLeaves::sent_gains>(sent_gains)
        .set<PullLeaves::change_sums>(change)
        .set<PullLeaves::list_levels>(cl_int(list))
        .set<PullLeaves::levels>(buffers.levels)
        .set<PullLeaves::round_counts>(counts)
        .set<PullLeaves::level_fill>(level_fill)
        .set<PullLeaves::level_nodes>(lists)
        .launch(runtime, launch_size(nodes));
  };
  leaves(true, level_nodes, true);
  const std::vector<cl_int> listed = download<cl_int>(runtime, level_nodes, nodes);
  EXPECT_EQ(download<cl_uint>(runtime, level_fill, kLevelCount), sizes) << "counters used up";
  const std::vector<cl_float4> gathered_after =
      download<cl_float4>(runtime, buffers.gathered, nodes);
  const std::vector<cl_uint> columns_after = download<cl_uint>(runtime, buffers.column_sums, nodes);
  for (size_t n = 0; n < nodes; ++n) {
    ASSERT_TRUE(same_bits4(gathered_after[n], values.gathered[n])) << "Bg of node " << n;
    ASSERT_EQ(columns_after[n], values.column_sums[n]) << "column sum of node " << n;
  }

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
  const std::vector<cl_float4> pushed = download<cl_float4>(runtime, buffers.radiosity, nodes);
  const std::vector<cl_float4> leaf_gains = download<cl_float4>(runtime, gains, nodes);
  std::vector<cl_float4> leaf_sent = download<cl_float4>(runtime, buffers.sent, nodes);
  const std::vector<cl_float4> leaf_sent_gains = download<cl_float4>(runtime, sent_gains, nodes);
  for (size_t n = 0; n < nodes; ++n) {
    if (!h.is_leaf(static_cast<int>(n))) leaf_sent[n] = poison4();
  }
  // pull_top_levels over the levels above `top`, summing the groups' change sums `sums`.
  const auto top_levels = [&](int top, const DeviceBuffer<cl_float>& sums) {
    pull_top_levels.set<PullTopLevels::top_levels>(cl_int(top))
        .set<PullTopLevels::level_nodes>(level_nodes)
        .set<PullTopLevels::first_child>(buffers.first_child)
        .set<PullTopLevels::areas>(buffers.areas)
        .set<PullTopLevels::radiosity>(buffers.radiosity)
        .set<PullTopLevels::ambient_gains>(gains)
        .set<PullTopLevels::sent>(buffers.sent)
        .set<PullTopLevels::sent_gains>(sent_gains)
        .set<PullTopLevels::change_groups>(cl_int(groups))
        .set<PullTopLevels::change_sums>(sums)
        .set<PullTopLevels::round_counts>(counts)
        .set<PullTopLevels::level_fill>(level_fill)
        .set<PullTopLevels::ambient>(ambient)
        .launch(runtime, launch_size(1));
  };
  // The levels below `top` by pull_level (the deepest interior level alone, then two levels per
  // launch, the last one alone if left), then those above by pull_top_levels, which sums the
  // change and the ambient scale and zeroes the counters.
  const auto pull = [&](int top) {
    for (int interior = depth; interior > top;) {
      const bool two = interior - top >= 2;
      const int level = interior - (two ? 2 : 1);
      pull_level.set<PullLevel::first>(cl_int(starts[level]))
          .set<PullLevel::count>(cl_int(sizes[level]))
          .set<PullLevel::two_levels>(cl_int(two))
          .set<PullLevel::level_nodes>(level_nodes)
          .set<PullLevel::first_child>(buffers.first_child)
          .set<PullLevel::areas>(buffers.areas)
          .set<PullLevel::radiosity>(buffers.radiosity)
          .set<PullLevel::ambient_gains>(gains)
          .set<PullLevel::sent>(buffers.sent)
          .set<PullLevel::sent_gains>(sent_gains)
          .launch(runtime, launch_size(sizes[level]));
      interior = level;
    }
    top_levels(top, change);
  };
  pull(3);
  EXPECT_EQ(download<cl_uint>(runtime, level_fill, kLevelCount),
            std::vector<cl_uint>(kLevelCount, 0))
      << "pull_top_levels leaves the counters zero for the next listing";
  const std::vector<cl_float4> radiosity = download<cl_float4>(runtime, buffers.radiosity, nodes);
  const std::vector<cl_float4> pulled_gains = download<cl_float4>(runtime, gains, nodes);
  const std::vector<cl_float4> pulled_sent = download<cl_float4>(runtime, buffers.sent, nodes);
  const std::vector<cl_float4> pulled_sent_gains = download<cl_float4>(runtime, sent_gains, nodes);
  const std::vector<cl_float8> group_sums = download<cl_float8>(runtime, change, groups + 1);
  const cl_float4 scale = download<cl_float4>(runtime, ambient, 1)[0];
  std::vector<std::array<double, kSumLanes>> expected_sums(groups, std::array<double, kSumLanes>{}),
      sum_tolerances = expected_sums;
  for (size_t n = 0; n < nodes; ++n) {
    SCOPED_TRACE("node " + std::to_string(n));
    for (int c = 0; c < 3; ++c) {
      ASSERT_NEAR(radiosity[n].s[c], h.radiosity[n][c], kRelative * h.radiosity[n][c]) << c;
      ASSERT_NEAR(pulled_gains[n].s[c], h.ambient_gain[n][c], kRelative * h.ambient_gain[n][c])
          << "the ambient gain of channel " << c;
      ASSERT_NEAR(pulled_sent[n].s[c], h.sent[n][c], 2 * kRelative * h.sent[n][c])
          << "what is sent, channel " << c;
      ASSERT_NEAR(pulled_sent_gains[n].s[c], h.sent_gain[n][c], 2 * kRelative * h.sent_gain[n][c])
          << "the sent gain of channel " << c;
    }
    ASSERT_NEAR(pulled_gains[n].s[3], h.row_scale[n], kRelative * h.row_scale[n]) << "row scale";
    ASSERT_NEAR(pulled_sent[n].s[3], h.sent_scale[n], kRelative * h.sent_scale[n]) << "t";
    ASSERT_NEAR(pulled_sent_gains[n].s[3], h.own_scale[n], kRelative * h.own_scale[n])
        << "the sent gain's w: the own links' scale";
    if (!h.is_leaf(static_cast<int>(n))) continue;
    std::array<double, kSumLanes>& sum = expected_sums[n / kGroupSize];
    std::array<double, kSumLanes>& tolerance = sum_tolerances[n / kGroupSize];
    const double a = h.area[n];
    for (int c = 0; c < 3; ++c) {
      const double step = h.radiosity[n][c] - old_radiosity[n][c];
      const double size = a * (h.radiosity[n][c] + old_radiosity[n][c]);
      sum[kSumChange] += a * std::abs(step);
      tolerance[kSumChange] += kRelative * size;
      sum[kSumStep + c] += a * step;
      tolerance[kSumStep + c] += kRelative * size;
      sum[kSumEscape + c] += a * (1.0 - h.ambient_gain[n][c]);
      tolerance[kSumEscape + c] += kRelative * a * (1.0 + h.ambient_gain[n][c]);
    }
    sum[kSumArea] += a;
    tolerance[kSumArea] += kRelative * a;
  }
  std::array<double, kSumLanes> total_tolerance{};
  std::vector<cl_float8> device_sums(group_sums.begin(), group_sums.begin() + groups);
  for (size_t g = 0; g < groups; ++g) {
    for (int k = 0; k < kSumLanes; ++k) {
      ASSERT_NEAR(group_sums[g].s[k], expected_sums[g][k], sum_tolerances[g][k])
          << "group " << g << ", sum " << k;
      total_tolerance[k] += sum_tolerances[g][k];
    }
  }
  for (int k = 0; k < kSumLanes; ++k) {
    EXPECT_TRUE(same_bits(group_sums[groups].s[k], kPoison)) << "a sum past the groups, " << k;
  }
  const std::array<float, kSumLanes> summed = group_sum_on_host(device_sums);
  EXPECT_NEAR(summed[kSumChange], cpu_sums.change, total_tolerance[kSumChange]);
  EXPECT_NEAR(summed[kSumArea], cpu_sums.area, total_tolerance[kSumArea]);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(summed[kSumStep + c], cpu_sums.step_power[c], total_tolerance[kSumStep + c]) << c;
    EXPECT_NEAR(summed[kSumEscape + c], cpu_sums.escape[c], total_tolerance[kSumEscape + c]) << c;
  }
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
  EXPECT_TRUE(same_bits(change_in_counts(), summed[kSumChange]));
  // The ambient scale: as ambient_scale on the float sums within a few ulps of the division,
  // and as the CPU's within the sums' tolerances (the step's error, and the escape's times the
  // scale, over the escape).
  const auto expect_scale = [&](const cl_float4& got, const glm::dvec3& expected,
                                const char* what) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(got.s[c], expected[c], 1e-6 * std::abs(expected[c])) << what << ", channel " << c;
    }
    EXPECT_TRUE(same_bits(got.s[3], 0.0f)) << what;
  };
  expect_scale(scale, ambient_scale_of(summed), "the scale of the sums");
  glm::dvec3 scale_tolerance(0.0);
  for (int c = 0; c < 3; ++c) {
    scale_tolerance[c] =
        (total_tolerance[kSumStep + c] + std::abs(cpu_scale[c]) * total_tolerance[kSumEscape + c]) /
        cpu_sums.escape[c];
    EXPECT_NEAR(scale.s[c], cpu_scale[c], scale_tolerance[c]) << "the CPU's scale, channel " << c;
    EXPECT_GT(std::abs(cpu_scale[c]), 100 * scale_tolerance[c]) << "a scale that matters";
  }
  const auto same_values = [&](const cl::Buffer& buffer, const std::vector<cl_float4>& expected,
                               const char* what) {
    const std::vector<cl_float4> got = download<cl_float4>(runtime, buffer, nodes);
    for (size_t n = 0; n < nodes; ++n) {
      ASSERT_TRUE(same_bits4(got[n], expected[n])) << what << ", node " << n;
    }
  };

  // Every interior level by the one work-group (levels of more nodes than its work-items):
  // the same bits, from B and gains as pull_leaves left them (the interior gains poisoned).
  ASSERT_GT(*std::max_element(sizes.begin(), sizes.end()), cl_uint(kGroupSize));
  CL_CHECK(runtime.queue().enqueueWriteBuffer(buffers.radiosity, CL_TRUE, 0,
                                              nodes * sizeof(cl_float4), pushed.data()));
  CL_CHECK(runtime.queue().enqueueWriteBuffer(gains, CL_TRUE, 0, nodes * sizeof(cl_float4),
                                              leaf_gains.data()));
  CL_CHECK(runtime.queue().enqueueWriteBuffer(buffers.sent, CL_TRUE, 0, nodes * sizeof(cl_float4),
                                              leaf_sent.data()));
  CL_CHECK(runtime.queue().enqueueWriteBuffer(sent_gains, CL_TRUE, 0, nodes * sizeof(cl_float4),
                                              leaf_sent_gains.data()));
  CL_CHECK(runtime.queue().enqueueFillBuffer(ambient, poison4(), 0, sizeof(cl_float4)));
  pull(depth);
  same_values(buffers.radiosity, radiosity, "B, all levels by pull_top_levels");
  same_values(gains, pulled_gains, "gains, all levels by pull_top_levels");
  same_values(buffers.sent, pulled_sent, "sent, all levels by pull_top_levels");
  same_values(sent_gains, pulled_sent_gains, "sent gains, all levels by pull_top_levels");
  EXPECT_TRUE(same_bits4(download<cl_float4>(runtime, ambient, 1)[0], scale));

  // Without interior levels: a launch over no levels sums fresh sums and pulls nothing. Channel
  // 2 escapes nothing: its scale is 0.
  std::vector<cl_float8> fresh(groups);
  for (cl_float8& v : fresh) {
    v.s[kSumChange] = static_cast<float>(random.uniform(0, 2));
    for (int c = 0; c < 3; ++c) {
      v.s[kSumStep + c] = static_cast<float>(random.uniform(-1, 1));
      v.s[kSumEscape + c] = c == 2 ? 0.0f : static_cast<float>(random.uniform(0.1, 2));
    }
    v.s[kSumArea] = static_cast<float>(random.uniform(0.5, 2));
  }
  const DeviceBuffer<cl_float> fresh_change(upload(runtime, fresh));
  top_levels(0, fresh_change);
  const std::array<float, kSumLanes> fresh_summed = group_sum_on_host(fresh);
  EXPECT_TRUE(same_bits(change_in_counts(), fresh_summed[kSumChange]));
  const cl_float4 fresh_scale = download<cl_float4>(runtime, ambient, 1)[0];
  expect_scale(fresh_scale, ambient_scale_of(fresh_summed), "the scale of fresh sums");
  EXPECT_TRUE(same_bits(fresh_scale.s[2], 0.0f)) << "no escape, no ambient step";
  same_values(buffers.radiosity, radiosity, "B, no levels");
  same_values(gains, pulled_gains, "gains, no levels");
  same_values(buffers.sent, pulled_sent, "sent, no levels");
  same_values(sent_gains, pulled_sent_gains, "sent gains, no levels");

  // Not listing, pull_leaves files nothing (and gives the leaves the same B and gains again; not
  // balancing, the same t and what is sent).
  const DeviceBuffer<cl_int> untouched(poisoned(runtime, nodes, kIntPoison));
  leaves(false, untouched, false);
  EXPECT_EQ(download<cl_int>(runtime, untouched, nodes), std::vector<cl_int>(nodes, kIntPoison));
  EXPECT_EQ(download<cl_uint>(runtime, level_fill, kLevelCount),
            std::vector<cl_uint>(kLevelCount, 0));
  same_values(buffers.radiosity, radiosity, "B, pull_leaves again");
  same_values(gains, pulled_gains, "gains, pull_leaves again");
  same_values(buffers.sent, pulled_sent, "sent, pull_leaves again");
  same_values(sent_gains, pulled_sent_gains, "sent gains, pull_leaves again");

  // Without balance_columns, from the inputs: each leaf keeps its t, as push_pull(h, false).
  {
    Hierarchy kept = unpushed;
    push_pull(kept, false);
    CL_CHECK(runtime.queue().enqueueWriteBuffer(
        buffers.radiosity, CL_TRUE, 0, nodes * sizeof(cl_float4), values.radiosity.data()));
    CL_CHECK(runtime.queue().enqueueWriteBuffer(buffers.sent, CL_TRUE, 0, nodes * sizeof(cl_float4),
                                                values.sent.data()));
    CL_CHECK(runtime.queue().enqueueFillBuffer(gains, poison4(), 0, nodes * sizeof(cl_float4)));
    CL_CHECK(
        runtime.queue().enqueueFillBuffer(sent_gains, poison4(), 0, nodes * sizeof(cl_float4)));
    leaves(false, untouched, false);
    pull(3);
    const std::vector<cl_float4> kept_sent = download<cl_float4>(runtime, buffers.sent, nodes);
    const std::vector<cl_float4> kept_sent_gains = download<cl_float4>(runtime, sent_gains, nodes);
    const std::vector<cl_float4> kept_gains = download<cl_float4>(runtime, gains, nodes);
    int unlike_balanced = 0;
    for (size_t n = 0; n < nodes; ++n) {
      SCOPED_TRACE("node " + std::to_string(n) + ", not balancing");
      if (kept.is_leaf(static_cast<int>(n))) {
        ASSERT_TRUE(same_bits(kept_sent[n].s[3], values.sent[n].s[3])) << "the last t";
        unlike_balanced += std::abs(kept_sent[n].s[3] / pulled_sent[n].s[3] - 1) > 0.05;
      }
      for (int c = 0; c < 3; ++c) {
        ASSERT_NEAR(kept_sent[n].s[c], kept.sent[n][c], 2 * kRelative * kept.sent[n][c]) << c;
        ASSERT_NEAR(kept_sent_gains[n].s[c], kept.sent_gain[n][c],
                    2 * kRelative * kept.sent_gain[n][c])
            << c;
      }
      ASSERT_NEAR(kept_sent[n].s[3], kept.sent_scale[n], kRelative * kept.sent_scale[n]) << "t";
      ASSERT_NEAR(kept_sent_gains[n].s[3], kept.own_scale[n], kRelative * kept.own_scale[n])
          << "the sent gain's w: the own links' scale";
      ASSERT_TRUE(same_bits4(kept_gains[n], pulled_gains[n])) << "gains, as balancing";
    }
    EXPECT_GT(unlike_balanced, static_cast<int>(nodes / 3)) << "leaves whose t balancing moves";
  }

  // add_ambient with the first pull's scale, on arrays with room for the whole launch, whose
  // values past the nodes must stay: B + scale * gain (one float product and sum), and
  // add_ambient_step's B on the CPU within B's tolerance and the scale's times the gain.
  const size_t launched = round_up(nodes, kGroupSize);
  ASSERT_GT(launched, nodes);
  const cl_float4 untouched_value = {{7.0f, 7.0f, 7.0f, 7.0f}};
  std::vector<cl_float4> before_ambient = radiosity, gains_and_past = pulled_gains;
  before_ambient.resize(launched, untouched_value);
  gains_and_past.resize(launched, cl_float4{{1.0f, 1.0f, 1.0f, 1.0f}});
  std::vector<cl_float4> sent_before = pulled_sent, sent_gains_and_past = pulled_sent_gains;
  sent_before.resize(launched, untouched_value);
  sent_gains_and_past.resize(launched, cl_float4{{1.0f, 1.0f, 1.0f, 1.0f}});
  std::vector<cl_uint> columns_before = values.column_sums;
  columns_before.resize(launched, kUintPoison);
  ASSERT_GT(std::count_if(values.column_sums.begin(), values.column_sums.end(),
                          [](cl_uint v) { return v > 0; }),
            static_cast<long>(nodes / 2));
  const DeviceBuffer<cl_float4> ambient_radiosity(upload(runtime, before_ambient));
  const DeviceBuffer<cl_float4> ambient_gains(upload(runtime, gains_and_past));
  const DeviceBuffer<cl_float4> ambient_sent(upload(runtime, sent_before));
  const DeviceBuffer<cl_float4> ambient_sent_gains(upload(runtime, sent_gains_and_past));
  const DeviceBuffer<cl_uint> ambient_columns(upload(runtime, columns_before));
  const DeviceBuffer<cl_float4> first_scale(upload(runtime, std::vector<cl_float4>{scale}));
  add_ambient.set<AddAmbient::node_count>(cl_int(nodes))
      .set<AddAmbient::ambient>(first_scale)
      .set<AddAmbient::ambient_gains>(ambient_gains)
      .set<AddAmbient::sent_gains>(ambient_sent_gains)
      .set<AddAmbient::radiosity>(ambient_radiosity)
      .set<AddAmbient::sent>(ambient_sent)
      .set<AddAmbient::column_sums>(ambient_columns)
      .launch(runtime, launch_size(nodes));
  const std::vector<cl_float4> stepped = download<cl_float4>(runtime, ambient_radiosity, launched);
  const std::vector<cl_float4> stepped_sent = download<cl_float4>(runtime, ambient_sent, launched);
  const std::vector<cl_uint> columns_zeroed = download<cl_uint>(runtime, ambient_columns, launched);
  int stepped_much = 0, sent_stepped_much = 0;
  for (size_t n = 0; n < nodes; ++n) {
    SCOPED_TRACE("node " + std::to_string(n) + " after add_ambient");
    for (int c = 0; c < 3; ++c) {
      const double step = double(scale.s[c]) * pulled_gains[n].s[c];
      ASSERT_NEAR(stepped[n].s[c], radiosity[n].s[c] + step,
                  1e-6 * (std::abs(radiosity[n].s[c]) + std::abs(step)))
          << c;
      const double cpu = with_ambient.radiosity[n][c];
      ASSERT_NEAR(stepped[n].s[c], cpu,
                  kRelative * h.radiosity[n][c] + scale_tolerance[c] * h.ambient_gain[n][c] +
                      kRelative * std::abs(cpu_scale[c] * h.ambient_gain[n][c]))
          << c;
      stepped_much += std::abs(step) > 1e-3 * radiosity[n].s[c];
    }
    ASSERT_EQ(stepped[n].s[3], radiosity[n].s[3]);
    // What is sent: t times the same step, t kept.
    for (int c = 0; c < 3; ++c) {
      const double step = double(scale.s[c]) * pulled_sent_gains[n].s[c];
      ASSERT_NEAR(stepped_sent[n].s[c], pulled_sent[n].s[c] + step,
                  1e-6 * (std::abs(pulled_sent[n].s[c]) + std::abs(step)))
          << "sent, " << c;
      const double cpu = with_ambient.sent[n][c];
      ASSERT_NEAR(stepped_sent[n].s[c], cpu,
                  2 * kRelative * h.sent[n][c] + scale_tolerance[c] * h.sent_gain[n][c] +
                      2 * kRelative * std::abs(cpu_scale[c] * h.sent_gain[n][c]))
          << "sent, " << c;
      sent_stepped_much += std::abs(step) > 1e-3 * pulled_sent[n].s[c];
    }
    ASSERT_TRUE(same_bits(stepped_sent[n].s[3], pulled_sent[n].s[3])) << "t";
    ASSERT_EQ(columns_zeroed[n], 0u) << "the column sum, for the next sum_columns";
  }
  EXPECT_GT(stepped_much, static_cast<int>(nodes)) << "steps that matter";
  EXPECT_GT(sent_stepped_much, static_cast<int>(nodes)) << "steps of what is sent that matter";
  for (size_t n = nodes; n < launched; ++n) {
    EXPECT_TRUE(same_bits4(stepped[n], untouched_value)) << "node " << n << " past the count";
    EXPECT_TRUE(same_bits4(stepped_sent[n], untouched_value)) << "node " << n << " past the count";
    EXPECT_EQ(columns_zeroed[n], kUintPoison) << "node " << n << " past the count";
  }
  const std::vector<cl_float4> gains_kept = download<cl_float4>(runtime, ambient_gains, launched);
  const std::vector<cl_float4> sent_gains_kept =
      download<cl_float4>(runtime, ambient_sent_gains, launched);
  for (size_t n = 0; n < launched; ++n) {
    ASSERT_TRUE(same_bits4(gains_kept[n], gains_and_past[n])) << "gains of node " << n;
    ASSERT_TRUE(same_bits4(sent_gains_kept[n], sent_gains_and_past[n])) << "sent gains of " << n;
  }
}

// ---------------------------------------------------------------------------------------------
// sum_radiated_power

// sum A B over the channels of the roots [0, root_count) by one work-group, against the double
// sum: 1,000 roots (four strides of the group) of areas and B over four decades, and nodes past
// them (poison), which it must not read; the bits the same on a second run.
// add_ambient with a falling scale (negative in red and green) on B of 0 to 1 with gains of 0.1
// to 0.9: a value that the step would take below 0 stays at 0, the others take the step (one
// float product and sum), w kept; what is sent the same with t times the gain; as
// add_ambient_step on the CPU, whose scale the sums give.
TEST_F(HierarchicalKernel, AddAmbientTakesNoValueBelowZero) {
  const cl_float4 scale = {{-0.8f, -0.3f, 0.2f, 0.0f}};
  Random random(4242);
  Hierarchy h(grid_scene(4242));
  split_randomly(h, random, 80, 4);
  const size_t nodes = h.size();
  std::vector<cl_float4> radiosity(nodes), gains(nodes), sent(nodes), sent_gains(nodes);
  for (size_t n = 0; n < nodes; ++n) {
    const float t = static_cast<float>(random.uniform(0.5, 2));
    for (int c = 0; c < 3; ++c) {
      radiosity[n].s[c] = static_cast<float>(random.uniform(0, 1));
      gains[n].s[c] = static_cast<float>(random.uniform(0.1, 0.9));
      sent[n].s[c] = t * radiosity[n].s[c];
      sent_gains[n].s[c] = t * gains[n].s[c];
      h.radiosity[n][c] = radiosity[n].s[c];
      h.ambient_gain[n][c] = gains[n].s[c];
      h.sent[n][c] = sent[n].s[c];
      h.sent_gain[n][c] = sent_gains[n].s[c];
    }
    radiosity[n].s[3] = static_cast<float>(random.uniform(0, 1));
    gains[n].s[3] = static_cast<float>(random.uniform(0.5, 2));
    sent[n].s[3] = t;
    sent_gains[n].s[3] = static_cast<float>(random.uniform(0.5, 2));
  }
  ClRuntime& runtime = shared_runtime();
  BoundKernel<AddAmbient> add_ambient(build_program(runtime, "hierarchy_solve.cl"));
  const DeviceBuffer<cl_float4> radiosity_buffer(upload(runtime, radiosity));
  const DeviceBuffer<cl_float4> gains_buffer(upload(runtime, gains));
  const DeviceBuffer<cl_float4> sent_buffer(upload(runtime, sent));
  const DeviceBuffer<cl_float4> sent_gains_buffer(upload(runtime, sent_gains));
  const DeviceBuffer<cl_uint> columns(upload(runtime, std::vector<cl_uint>(nodes, 9u)));
  const DeviceBuffer<cl_float4> scale_buffer(upload(runtime, std::vector<cl_float4>{scale}));
  add_ambient.set<AddAmbient::node_count>(cl_int(nodes))
      .set<AddAmbient::ambient>(scale_buffer)
      .set<AddAmbient::ambient_gains>(gains_buffer)
      .set<AddAmbient::sent_gains>(sent_gains_buffer)
      .set<AddAmbient::radiosity>(radiosity_buffer)
      .set<AddAmbient::sent>(sent_buffer)
      .set<AddAmbient::column_sums>(columns)
      .launch(runtime, launch_size(nodes));
  const std::vector<cl_float4> stepped = download<cl_float4>(runtime, radiosity_buffer, nodes);
  const std::vector<cl_float4> stepped_sent = download<cl_float4>(runtime, sent_buffer, nodes);

  PushPullSums sums;
  sums.area = 1.0;
  sums.escape = glm::dvec3(1.0);
  for (int c = 0; c < 3; ++c) sums.step_power[c] = scale.s[c];
  const glm::dvec3 cpu_scale = add_ambient_step(h, sums);
  for (int c = 0; c < 3; ++c) ASSERT_EQ(cpu_scale[c], double(scale.s[c]));

  int at_zero = 0, stepped_down = 0;
  for (size_t n = 0; n < nodes; ++n) {
    SCOPED_TRACE("node " + std::to_string(n));
    for (int c = 0; c < 3; ++c) {
      const double b = double(radiosity[n].s[c]) + double(scale.s[c]) * gains[n].s[c];
      const double t_b = double(sent[n].s[c]) + double(scale.s[c]) * sent_gains[n].s[c];
      ASSERT_NEAR(stepped[n].s[c], std::max(b, 0.0), 1e-6) << c;
      ASSERT_NEAR(stepped_sent[n].s[c], std::max(t_b, 0.0), 2e-6) << c;
      ASSERT_GE(stepped[n].s[c], 0.0f) << c;
      ASSERT_GE(stepped_sent[n].s[c], 0.0f) << c;
      ASSERT_EQ(h.radiosity[n][c], std::max(b, 0.0)) << c << ", cpu";
      ASSERT_EQ(h.sent[n][c], std::max(t_b, 0.0)) << c << ", cpu";
      at_zero += b < -1e-3;
      stepped_down += b > 1e-3 && scale.s[c] < 0.0f;
    }
    ASSERT_TRUE(same_bits(stepped[n].s[3], radiosity[n].s[3])) << "w of B";
    ASSERT_TRUE(same_bits(stepped_sent[n].s[3], sent[n].s[3])) << "t";
  }
  EXPECT_GT(at_zero, static_cast<int>(nodes / 4)) << "values the step takes to 0";
  EXPECT_GT(stepped_down, static_cast<int>(nodes / 4)) << "values it lowers";
}

TEST_F(HierarchicalKernel, SumRadiatedPowerAddsTheRootsAreaTimesRadiosity) {
  constexpr int kRoots = 1000, kNodes = 1300;
  Random random(77);
  std::vector<cl_float> areas(kNodes, kPoison);
  std::vector<cl_float4> radiosity(kNodes, float4_of(glm::dvec3(kPoison)));
  double expected = 0.0;
  for (int r = 0; r < kRoots; ++r) {
    areas[r] = static_cast<float>(std::pow(10.0, random.uniform(-2, 1)));
    const glm::dvec3 b(std::pow(10.0, random.uniform(-2, 1)), random.uniform(0, 3),
                       random.uniform(0, 1));
    radiosity[r] = float4_of(b);
    expected +=
        double(areas[r]) * (double(radiosity[r].s[0]) + radiosity[r].s[1] + radiosity[r].s[2]);
  }
  ClRuntime& runtime = shared_runtime();
  BoundKernel<SumRadiatedPower> kernel(build_program(runtime, "hierarchy_solve.cl"));
  const DeviceBuffer<cl_float> areas_buffer(upload(runtime, areas));
  const DeviceBuffer<cl_float4> radiosity_buffer(upload(runtime, radiosity));
  const DeviceBuffer<cl_float> power(poisoned(runtime, 2, kPoison));
  const auto sum_launch = [&] {
    kernel.set<SumRadiatedPower::root_count>(cl_int(kRoots))
        .set<SumRadiatedPower::areas>(areas_buffer)
        .set<SumRadiatedPower::radiosity>(radiosity_buffer)
        .set<SumRadiatedPower::radiated_power>(power)
        .launch(runtime, launch_size(1));
  };
  sum_launch();
  const std::vector<cl_float> once = download<cl_float>(runtime, power, 2);
  EXPECT_NEAR(double(once[0]), expected, 1e-5 * expected);
  EXPECT_TRUE(std::isnan(once[1])) << "past the sum";
  sum_launch();
  EXPECT_TRUE(same_bits(download<cl_float>(runtime, power, 1)[0], once[0]));
}

}  // namespace
}  // namespace radiosity
