// Whole hierarchical solves on the OpenCL device against the CPU version: the same hierarchy,
// the same radiosity, the same bits run after run and whatever the initial capacity, only
// counts moving per iteration, and a clear error when the device is too small.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cl/device.h"
#include "cl/runtime.h"
#include "lit_cube.h"
#include "opencl_test_support.h"
#include "scene/scene.h"
#include "scene/scene_file.h"
#include "solve/opencl/device_hierarchy.h"
#include "solve/opencl/device_refine.h"
#include "solve/opencl/hierarchical_opencl.h"
#include "solve/settings.h"
#include "solve/solution.h"
#include "solve/solver.h"
#include "util/input_error.h"
#include "visibility/bvh.h"

namespace radiosity {
namespace {

using namespace test_support;

Scene scene_file(const std::string& name) {
  return load_obj(std::string(RADIOSITY_SCENES_DIR) + "/" + name);
}

SolveSettings hierarchical_settings(Backend backend, double eps = kDefaultRefineEpsilon) {
  SolveSettings settings;
  settings.method = Method::hierarchical;
  settings.backend = backend;
  settings.tolerance = 1e-5;
  settings.hierarchical.eps = eps;
  return settings;
}

HierarchicalResult solve_on(Backend backend, const Scene& scene, double eps) {
  return solve_hierarchical(scene, hierarchical_settings(backend, eps),
                            backend == Backend::opencl ? &shared_runtime() : nullptr);
}

double largest_channel(const std::vector<glm::dvec3>& b) {
  double largest = 0.0;
  for (const glm::dvec3& v : b) largest = std::max({largest, v.x, v.y, v.z});
  return largest;
}

// How leaf radiosity differs between backends, over the channels above 1e-3 of the largest
// (below that, the float rounding of sums dominates a relative measure): the largest relative
// difference, and the number of values that differ by more than 1e-4.
struct Agreement {
  double worst = 0.0;
  size_t beyond = 0, values = 0;
};
Agreement agreement(const std::vector<glm::dvec3>& expected,
                    const std::vector<glm::dvec3>& actual) {
  const double floor = 1e-3 * largest_channel(expected);
  Agreement a;
  for (size_t i = 0; i < expected.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      if (expected[i][c] <= floor) continue;
      const double difference = std::abs(actual[i][c] - expected[i][c]) / expected[i][c];
      a.worst = std::max(a.worst, difference);
      a.beyond += difference > 1e-4;
      ++a.values;
    }
  }
  return a;
}

// The device's radiosity agrees with the CPU's to float rounding (1e-4), but where a ray
// grazes an occluder's edge: float and double may then disagree about it, and a link's
// visibility moves by 1/16. Such leaves are rare (at most 1 in 10^3 values) and off by at
// most 1%.
void expect_radiosity_agrees(const std::vector<glm::dvec3>& expected,
                             const std::vector<glm::dvec3>& actual) {
  const Agreement a = agreement(expected, actual);
  EXPECT_LE(a.worst, 1e-2);
  EXPECT_LE(a.beyond, a.values / 1000) << "of " << a.values << " values; worst " << a.worst;
}

// The same hierarchy: its nodes, leaves and depth, and its links at the start and the end.
void expect_same_hierarchy(const HierarchicalResult& actual, const HierarchicalResult& expected) {
  EXPECT_EQ(actual.stats.nodes, expected.stats.nodes);
  EXPECT_EQ(actual.stats.leaves, expected.stats.leaves);
  EXPECT_EQ(actual.stats.depth, expected.stats.depth);
  EXPECT_EQ(actual.stats.initial_links, expected.stats.initial_links);
  EXPECT_EQ(actual.solution.links, expected.solution.links);
}

// The same solve to the bit: the same hierarchy, iterations, last residual and every leaf's B.
void expect_same_bits(const HierarchicalResult& actual, const HierarchicalResult& expected) {
  expect_same_hierarchy(actual, expected);
  EXPECT_EQ(actual.solution.iterations, expected.solution.iterations);
  EXPECT_EQ(actual.solution.residual, expected.solution.residual);
  ASSERT_EQ(actual.solution.radiosity.size(), expected.solution.radiosity.size());
  for (size_t i = 0; i < actual.solution.radiosity.size(); ++i) {
    ASSERT_EQ(actual.solution.radiosity[i], expected.solution.radiosity[i]) << "leaf " << i;
  }
}

// The device must make exactly the CPU's hierarchy on these (with eps 1 no link refines: the
// roots alone, push/pull without interior levels). In principle a link whose power
// B_s F A_r lies within float rounding (about 1e-6) of eps could be refined on one side and kept
// on the other; none of these runs has one.
struct SceneCase {
  const char* name;
  const char* file;
  double eps;
};

class HierarchicalOpenCl : public OpenClTest, public ::testing::WithParamInterface<SceneCase> {};

TEST_P(HierarchicalOpenCl, MatchesTheCpuHierarchyAndRadiosity) {
  const SceneCase& c = GetParam();
  const Scene scene = scene_file(c.file);
  const HierarchicalResult cpu = solve_on(Backend::cpu, scene, c.eps);
  const HierarchicalResult gpu = solve_on(Backend::opencl, scene, c.eps);
  ASSERT_TRUE(cpu.solution.converged);
  ASSERT_TRUE(gpu.solution.converged);
  expect_same_hierarchy(gpu, cpu);
  ASSERT_EQ(gpu.leaves.elements.size(), cpu.leaves.elements.size());
  ASSERT_EQ(gpu.solution.radiosity.size(), cpu.solution.radiosity.size());
  for (size_t i = 0; i < cpu.leaves.elements.size(); ++i) {
    ASSERT_LT(glm::length(gpu.leaves.elements[i].centroid - cpu.leaves.elements[i].centroid), 1e-12)
        << "leaf " << i;
  }
  expect_radiosity_agrees(cpu.solution.radiosity, gpu.solution.radiosity);
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, HierarchicalOpenCl,
    ::testing::Values(SceneCase{"occluder", "occluder.obj", kDefaultRefineEpsilon},
                      SceneCase{"thesis_box", "thesis-box.obj", kDefaultRefineEpsilon},
                      SceneCase{"furnace_cube", "furnace-cube.obj", kDefaultRefineEpsilon},
                      SceneCase{"cornell_box", "cornell-box.obj", kDefaultRefineEpsilon},
                      SceneCase{"cornell_box_finer", "cornell-box.obj", 5e-5},
                      SceneCase{"cornell_box_unrefined", "cornell-box.obj", 1.0}),
    [](const ::testing::TestParamInfo<SceneCase>& info) { return std::string(info.param.name); });

class HierarchicalOpenClSolve : public OpenClTest {};

// A closed cube at rho 0.99 (first face lit): light bounces about a hundred times, so float
// sums on the device could drift from the CPU's double; its power stays within 0.1% of the
// CPU's, in about as many iterations (the last residuals lie near the tolerance, where float
// rounding may take one more). (eps 1e-3: default eps refines this room to 2.2 million links.)
TEST_F(HierarchicalOpenClSolve, BrightRoomKeepsTheCpusPowerInFloat) {
  const Scene scene = lit_cube(0.99);
  const HierarchicalResult cpu = solve_on(Backend::cpu, scene, 1e-3);
  const HierarchicalResult gpu = solve_on(Backend::opencl, scene, 1e-3);
  ASSERT_TRUE(cpu.solution.converged);
  ASSERT_TRUE(gpu.solution.converged);
  EXPECT_NEAR(gpu.solution.iterations, cpu.solution.iterations, 2);
  EXPECT_LE(cpu.solution.iterations, 20);
  EXPECT_EQ(gpu.stats.leaves, cpu.stats.leaves);
  const auto power = [](const HierarchicalResult& r) {
    double sum = 0.0;
    for (size_t i = 0; i < r.leaves.elements.size(); ++i) {
      sum += r.leaves.elements[i].area * r.solution.radiosity[i].x;
    }
    return sum;
  };
  EXPECT_NEAR(power(gpu), power(cpu), 1e-3 * power(cpu));
  EXPECT_NEAR(power(cpu), 100.0, 1.0);
}

// A loose tolerance stops the solve after an iteration whose next first round still refines
// (the oracle flags leaves behind the read that ends it): the tree stays the one the CPU has.
TEST_F(HierarchicalOpenClSolve, StopsWithRefinementPendingOnTheCpusTree) {
  const Scene scene = scene_file("cornell-box.obj");
  SolveSettings cpu_settings = hierarchical_settings(Backend::cpu, 5e-5);
  cpu_settings.tolerance = 3e-2;
  SolveSettings gpu_settings = cpu_settings;
  gpu_settings.backend = Backend::opencl;
  // With room for every split any round could make, so that the most goes behind the reads.
  gpu_settings.hierarchical.device_nodes = 1 << 20;
  gpu_settings.hierarchical.device_links = 1 << 22;
  const HierarchicalResult cpu = solve_hierarchical(scene, cpu_settings, nullptr);
  const HierarchicalResult gpu = solve_hierarchical(scene, gpu_settings, &shared_runtime());
  ASSERT_TRUE(gpu.solution.converged);
  EXPECT_EQ(gpu.solution.iterations, cpu.solution.iterations);
  // One more iteration would have refined.
  SolveSettings further = cpu_settings;
  further.tolerance = 0.0;
  further.max_iterations = cpu.solution.iterations + 1;
  const HierarchicalResult next = solve_hierarchical(scene, further, nullptr);
  ASSERT_GT(next.stats.iterations.back().links_added, 0) << "stops while refinement goes on";
  EXPECT_EQ(gpu.stats.nodes, cpu.stats.nodes);
  ASSERT_EQ(gpu.stats.leaves, cpu.stats.leaves);
  EXPECT_EQ(gpu.solution.links, cpu.solution.links);
  ASSERT_EQ(gpu.solution.radiosity.size(), cpu.solution.radiosity.size());
  expect_radiosity_agrees(cpu.solution.radiosity, gpu.solution.radiosity);
}

// Every array starts with room for one element, so nearly every round grows some: the result
// must be the same bits as with room to spare.
TEST_F(HierarchicalOpenClSolve, GrowsFromTinyCapacityToTheSameBits) {
  const Scene scene = scene_file("occluder.obj");
  const PolygonBvh bvh(scene.polygons);
  const SolveSettings settings = hierarchical_settings(Backend::opencl, 1e-3);
  const HierarchicalResult roomy =
      solve_hierarchical_opencl(shared_runtime(), scene, &bvh, settings, {1 << 20, 1 << 22});
  const HierarchicalResult tiny =
      solve_hierarchical_opencl(shared_runtime(), scene, &bvh, settings, {1, 1});
  EXPECT_GT(tiny.stats.capacity_growths, roomy.stats.capacity_growths);
  EXPECT_GE(tiny.stats.capacity_growths, 10);
  EXPECT_EQ(tiny.stats.nodes, roomy.stats.nodes);
  EXPECT_EQ(tiny.solution.links, roomy.solution.links);
  EXPECT_EQ(tiny.solution.iterations, roomy.solution.iterations);
  ASSERT_EQ(tiny.solution.radiosity.size(), roomy.solution.radiosity.size());
  for (size_t i = 0; i < tiny.solution.radiosity.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_TRUE(same_bits(static_cast<float>(tiny.solution.radiosity[i][c]),
                            static_cast<float>(roomy.solution.radiosity[i][c])))
          << "leaf " << i;
    }
  }
}

// The root pairs go through the candidate arrays in slices of whole receivers: in slices of a
// few receivers' pairs (and a last one of fewer) with room for fewer links than the roots have,
// and in slices of one receiver from arrays of one element, the links of each slice follow
// those before, and the solve is the same bits as in one slice. Each slice reads its link count
// (4 bytes), which is how the test sees the slices.
TEST_F(HierarchicalOpenClSolve, RefusesClustersAndLinksEveryPairUnderAuto) {
  // Clusters are built on the CPU only: asked for on the device, the solve is refused with the
  // flag named; under auto the device links every pair of roots, as it did.
  const Scene scene = load_obj(std::string(RADIOSITY_SCENES_DIR) + "/cornell-box.obj");
  SolveSettings settings;
  settings.method = Method::hierarchical;
  settings.backend = Backend::opencl;
  settings.hierarchical.eps = 1e-3;
  settings.hierarchical.clustering = Clustering::on;
  try {
    solve_hierarchical(scene, settings, &shared_runtime());
    ADD_FAILURE() << "clusters on the device were not refused";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("--clustering on"), std::string::npos) << error.what();
  }
  settings.hierarchical.clustering = Clustering::automatic;
  const HierarchicalResult hr = solve_hierarchical(scene, settings, &shared_runtime());
  EXPECT_TRUE(hr.solution.converged);
  EXPECT_EQ(hr.stats.clusters, 0);
}

TEST_F(HierarchicalOpenClSolve, LinksTheRootsInSlicesToTheSameBits) {
  const Scene scene = scene_file("cornell-box.obj");
  const PolygonBvh bvh(scene.polygons);
  const SolveSettings settings = hierarchical_settings(Backend::opencl, 1e-3);
  const size_t roots = scene.polygons.size();
  size_t per_slice = 2;
  while (roots % per_slice == 0) ++per_slice;
  ASSERT_GE((roots + per_slice - 1) / per_slice, 3u);
  const HierarchicalResult whole =
      solve_hierarchical_opencl(shared_runtime(), scene, &bvh, settings, {1 << 16, 1 << 20});
  struct Slicing {
    DeviceHierarchyCapacity capacity;
    size_t slices;
  };
  for (const Slicing& slicing : {Slicing{{1 << 16, per_slice * roots, per_slice * roots},
                                         (roots + per_slice - 1) / per_slice},
                                 Slicing{{1, 1, 1}, roots}}) {
    SCOPED_TRACE(std::to_string(slicing.slices) + " slices");
    const HierarchicalResult sliced =
        solve_hierarchical_opencl(shared_runtime(), scene, &bvh, settings, slicing.capacity);
    EXPECT_EQ(sliced.stats.initial_links, whole.stats.initial_links);
    EXPECT_GT(sliced.stats.initial_links, static_cast<long long>(per_slice * roots));
    EXPECT_EQ(sliced.stats.setup_bytes,
              whole.stats.setup_bytes + static_cast<long long>(4 * (slicing.slices - 1)));
    expect_same_bits(sliced, whole);
  }
}

// Rounds behind the reads that do not fit (a first round past its guess; children past the
// node arrays' room where the link arrays have room for the replacements) are done again after
// the read; with room for everything they fit, and from one element nothing goes behind: the
// same bits each way, and from the default capacity (a share of the device's memory).
TEST_F(HierarchicalOpenClSolve, GivesTheSameBitsWhateverWentBehindTheReads) {
  const Scene scene = scene_file("cornell-box.obj");
  const PolygonBvh bvh(scene.polygons);
  const SolveSettings settings = hierarchical_settings(Backend::opencl, kDefaultRefineEpsilon);
  const HierarchicalResult roomy =
      solve_hierarchical_opencl(shared_runtime(), scene, &bvh, settings, {1 << 20, 1 << 22});
  for (const DeviceHierarchyCapacity capacity :
       {DeviceHierarchyCapacity{}, DeviceHierarchyCapacity{64, 1 << 20},
        DeviceHierarchyCapacity{1, 1}}) {
    SCOPED_TRACE("capacity " + std::to_string(capacity.nodes) + ", " +
                 std::to_string(capacity.links));
    const HierarchicalResult other =
        solve_hierarchical_opencl(shared_runtime(), scene, &bvh, settings, capacity);
    expect_same_bits(other, roomy);
  }
}

TEST_F(HierarchicalOpenClSolve, GivesTheSameBitsTwice) {
  const Scene scene = scene_file("cornell-box.obj");
  const HierarchicalResult first = solve_on(Backend::opencl, scene, 1e-3);
  const HierarchicalResult second = solve_on(Backend::opencl, scene, 1e-3);
  expect_same_bits(second, first);
}

// Without profiling the runtime uses a second queue (no events): the same solve, the same bits.
TEST_F(HierarchicalOpenClSolve, GivesTheSameBitsWithoutProfiling) {
  const Scene scene = scene_file("cornell-box.obj");
  const HierarchicalResult profiled = solve_on(Backend::opencl, scene, 1e-3);
  shared_runtime().set_profiling(false);
  const HierarchicalResult plain = solve_on(Backend::opencl, scene, 1e-3);
  shared_runtime().set_profiling(true);
  expect_same_bits(plain, profiled);
  EXPECT_EQ(plain.solution.timings_s.at("device"), 0.0) << "no events, no device time";
}

// Replacements per work-group: 16 (each traced by 16 of the 256 work-items) until a launch's
// groups would still number groups_per_unit per compute unit at twice as many, then doubled up
// to 256; never packed with 0.
TEST(ReplacementsPerGroup, DoubleWhileTheGroupsStillFillTheUnits) {
  EXPECT_EQ(replacements_per_group(0, 8, 100), 16u);
  EXPECT_EQ(replacements_per_group(2 * 16 * 800 - 1, 8, 100), 16u);
  EXPECT_EQ(replacements_per_group(2 * 16 * 800, 8, 100), 32u);
  EXPECT_EQ(replacements_per_group(2 * 64 * 800, 8, 100), 128u);
  EXPECT_EQ(replacements_per_group(size_t(1) << 40, 8, 100), 256u);
  EXPECT_EQ(replacements_per_group(size_t(1) << 40, 0, 100), 16u);
  EXPECT_EQ(replacements_per_group(32, 1, 0), 32u) << "a device that names no units has one";
}

// Replacements packed up to 256 per work-group (one per unit's worth of groups), at the default
// and 16 always: the same solve, the same bits. Packed groups list their candidates' rays and
// cast them 16 candidates at a time; a candidate whose rays were skipped or cast twice, or whose
// V landed on another's, would change the hierarchy.
TEST_F(HierarchicalOpenClSolve, GivesTheSameBitsWithReplacementsPackedPerGroup) {
  const Scene scene = scene_file("cornell-box.obj");
  SolveSettings unpacked = hierarchical_settings(Backend::opencl, 5e-4);
  unpacked.hierarchical.device_replacement_groups_per_unit = 0;
  ClRuntime& runtime = shared_runtime();
  const HierarchicalResult expected = solve_hierarchical(scene, unpacked, &runtime);
  ASSERT_GT(expected.stats.leaves, 1000) << "a solve of several refine rounds";
  for (const int groups_per_unit : {1, kDefaultReplacementGroupsPerUnit}) {
    SCOPED_TRACE("groups per unit " + std::to_string(groups_per_unit));
    SolveSettings packed = unpacked;
    packed.hierarchical.device_replacement_groups_per_unit = groups_per_unit;
    expect_same_bits(solve_hierarchical(scene, packed, &runtime), expected);
  }
  SolveSettings negative = unpacked;
  negative.hierarchical.device_replacement_groups_per_unit = -1;
  EXPECT_THROW(solve_hierarchical(scene, negative, &runtime), InputError);
}

// The rounds' reads of a copy on the read queue, with events and without: the same solve and
// bits as reads on the work queue, one copy launched per read, and the same bytes moved. A
// read that did not wait for its copy would see the counts of a round before (or the poison
// of a fresh buffer) and take another hierarchy.
TEST_F(HierarchicalOpenClSolve, GivesTheSameBitsWithTheReadQueue) {
  const Scene scene = scene_file("cornell-box.obj");
  const SolveSettings on_work_queue = hierarchical_settings(Backend::opencl, 5e-4);
  SolveSettings on_read_queue = on_work_queue;
  on_read_queue.hierarchical.device_read_queue = true;
  ClRuntime& runtime = shared_runtime();
  const HierarchicalResult expected = solve_hierarchical(scene, on_work_queue, &runtime);
  ASSERT_GT(expected.stats.leaves, 1000) << "a solve of several refine rounds";
  for (const bool profiled : {true, false}) {
    SCOPED_TRACE(profiled ? "profiled" : "not profiled");
    runtime.set_profiling(profiled);
    runtime.profiler().reset();
    runtime.reset_host_totals();
    const HierarchicalResult result = solve_hierarchical(scene, on_read_queue, &runtime);
    runtime.set_profiling(true);
    // The read of the first iteration's first round (in setup), then each round's and the one
    // that ends each iteration.
    long long reads = 1;
    for (const IterationStats& it : result.stats.iterations) reads += it.refine_rounds + 1;
    const auto& kernels = runtime.profiler().totals();
    const auto& host = runtime.host_totals();
    ASSERT_EQ((profiled ? kernels.count("copy_round_counts") : host.count("copy_round_counts")),
              1u);
    EXPECT_EQ(
        profiled ? kernels.at("copy_round_counts").launches : host.at("copy_round_counts").calls,
        reads)
        << "one copy per read";
    expect_same_bits(result, expected);
    ASSERT_EQ(result.stats.iterations.size(), expected.stats.iterations.size());
    for (size_t i = 0; i < result.stats.iterations.size(); ++i) {
      EXPECT_EQ(result.stats.iterations[i].transfer_bytes,
                expected.stats.iterations[i].transfer_bytes)
          << "iteration " << i;
    }
  }
}

// Per iteration only counts cross: per refine round (and the one that finds nothing to refine)
// one read of 24 counts (links added, the change of B, 16 level sizes and three pairs of
// counters: links refined, leaves to split). The tree and B cross once at the end.
// An iteration's first round names the links it refines in whichever array of slots is
// current, and a round that refined nothing leaves the two swapped: room for the links is room
// in both. Growing the nodes keeps the counts of the round's leaves to split and starts every
// block beyond them at zero, in both arrays of split counts.
TEST_F(HierarchicalOpenClSolve, RoomForLinksAndNodesCoversBothArraysOfEachRoundPair) {
  ClRuntime& runtime = shared_runtime();
  DeviceHierarchy h(runtime);
  for (const size_t links : {1000, 5000}) {
    h.reserve_links(runtime, links);
    EXPECT_GE(h.refined_links.capacity(), links);
    EXPECT_GE(h.next_refined_links.capacity(), links);
    std::swap(h.refined_links, h.next_refined_links);
  }

  h.reserve_nodes(runtime, 640);
  const size_t counted = DeviceHierarchy::split_blocks(640);
  ASSERT_GE(h.split_counts.capacity(), counted);
  const std::vector<cl_uint> counts(counted, 7);
  CL_CHECK(runtime.queue().enqueueWriteBuffer(h.split_counts.buffer(), CL_TRUE, 0,
                                              counted * sizeof(cl_uint), counts.data()));
  // The arrays unlike in capacity, as growth near the memory budget may leave them (the blocks
  // past the counted ones zero, as reserve_nodes leaves them).
  h.split_counts.reserve(runtime, 2 * h.next_split_counts.capacity() + 5, counted);
  CL_CHECK(runtime.queue().enqueueFillBuffer(
      h.split_counts.buffer(), cl_uint(0), counted * sizeof(cl_uint),
      (h.split_counts.capacity() - counted) * sizeof(cl_uint)));
  h.reserve_nodes(runtime, 64 * 1024);
  const size_t blocks = DeviceHierarchy::split_blocks(64 * 1024);
  for (const DeviceArray<cl_uint>* array : {&h.split_counts, &h.next_split_counts}) {
    ASSERT_GE(array->capacity(), blocks);
    std::vector<cl_uint> got(blocks);
    CL_CHECK(runtime.queue().enqueueReadBuffer(array->buffer(), CL_TRUE, 0,
                                               blocks * sizeof(cl_uint), got.data()));
    std::vector<cl_uint> expected(blocks, 0);
    if (array == &h.split_counts) std::fill(expected.begin(), expected.begin() + counted, 7u);
    EXPECT_EQ(got, expected);
  }
}

TEST_F(HierarchicalOpenClSolve, MovesOnlyCountsPerIteration) {
  const Scene scene = scene_file("cornell-box.obj");
  const HierarchicalResult result = solve_on(Backend::opencl, scene, kDefaultRefineEpsilon);
  ASSERT_FALSE(result.stats.iterations.empty());
  for (const IterationStats& it : result.stats.iterations) {
    // One read of 24 counts after each round, and the one that ends the iteration (the change
    // of B, with the next iteration's first round).
    EXPECT_EQ(it.transfer_bytes, 24 * 4 * (it.refine_rounds + 1)) << it.refine_rounds << " rounds";
  }
  // first_child (4 bytes) and B (16 bytes) per node.
  EXPECT_EQ(result.stats.result_bytes, 20 * result.stats.nodes);
  EXPECT_GT(result.stats.setup_bytes, 0);
}

// The round's counts and the level lists hold kMaxDepthLimit levels below the roots: a deeper
// limit from a caller that skipped the command line's check is refused before any work.
TEST_F(HierarchicalOpenClSolve, RefusesADepthLimitPastTheLevelLists) {
  const Scene scene = scene_file("occluder.obj");
  SolveSettings settings = hierarchical_settings(Backend::opencl);
  settings.hierarchical.max_depth = kMaxDepthLimit + 1;
  try {
    solve_hierarchical(scene, settings, &shared_runtime());
    FAIL() << "no error for --max-depth " << settings.hierarchical.max_depth;
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("--max-depth"), std::string::npos) << error.what();
  }
  settings.hierarchical.max_depth = kMaxDepthLimit;
  EXPECT_GT(solve_hierarchical(scene, settings, &shared_runtime()).solution.iterations, 0);
}

TEST_F(HierarchicalOpenClSolve, ReportsADeviceTooSmallForTheHierarchy) {
  const ScopedEnvironment limit(kMemoryLimitVariable, "6000000");
  ClRuntime small(choose_device(""));
  const Scene scene = scene_file("occluder.obj");
  try {
    solve_hierarchical(scene, hierarchical_settings(Backend::opencl), &small);
    FAIL() << "no error for a device of 6 MB";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("device memory"), std::string::npos) << message;
    EXPECT_NE(message.find("nodes"), std::string::npos) << message;
    EXPECT_NE(message.find("--eps"), std::string::npos) << message;
    // Refused while the hierarchy grows (the start takes a share of the device's memory).
    EXPECT_EQ(message.find(" of 0 nodes"), std::string::npos) << message;
  }
}

TEST_F(HierarchicalOpenClSolve, ReportsStartingArraysTooLargeForTheDevice) {
  const ScopedEnvironment limit(kMemoryLimitVariable, "6000000");
  ClRuntime small(choose_device(""));
  const Scene scene = scene_file("occluder.obj");
  const PolygonBvh bvh(scene.polygons);
  try {
    solve_hierarchical_opencl(small, scene, &bvh, hierarchical_settings(Backend::opencl),
                              {1 << 20, 1 << 22});
    FAIL() << "no error for starting arrays larger than a device of 6 MB";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("starting arrays"), std::string::npos) << message;
    EXPECT_NE(message.find("device memory"), std::string::npos) << message;
  }
}

TEST_F(HierarchicalOpenClSolve, RunsFromTheCommandLine) {
  const TemporaryDirectory dir;
  const std::string report = (dir.path() / "report.json").string();
  const std::string command = std::string(RADIOSITY_BINARY) + " " + RADIOSITY_SCENES_DIR +
                              "/occluder.json --method hierarchical --backend opencl --eps 1e-3 " +
                              "--quiet --report " + report + " > /dev/null 2>&1";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  std::ifstream in(report);
  const nlohmann::json json = nlohmann::json::parse(in);
  EXPECT_EQ(json.value("backend", ""), "opencl");
  EXPECT_GT(json.value("leaves", 0), 0);
  EXPECT_GT(json.value("result_bytes", 0), 0);
  ASSERT_TRUE(json["per_iteration"].is_array());
  EXPECT_TRUE(json["per_iteration"][0].contains("transfer_bytes"));
}

}  // namespace
}  // namespace radiosity
