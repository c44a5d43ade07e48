// Hierarchical radiosity on an OpenCL device (docs/DESIGN.md section 4): refine rounds, gather and
// level-wise push/pull on the flattened hierarchy buffers of DeviceHierarchy. Per refine round
// the host reads one small group of counts (to allocate and to stop), the change of B of an
// iteration (for convergence) coming with them; the tree and B come back once at the end.
#include "solve/opencl/hierarchical_opencl.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "cl/kernel_source.h"
#include "cl/pinned_host_memory.h"
#include "shared/hierarchy_geometry.h"
#include "solve/leaf_links.h"
#include "solve/opencl/device_bvh.h"
#include "solve/opencl/device_hierarchy.h"
#include "solve/opencl/device_scan.h"
#include "solve/opencl/kernel_setup.h"
#include "solve/progress.h"
#include "solve/scene_form_factors.h"
#include "util/clock.h"
#include "util/input_error.h"
#include "util/numbers.h"

namespace radiosity {

namespace {

// Kernels by the phase of IterationStats their device time counts in.
const char* const kRefineKernels[] = {
    "decide_links",   "prefix_sum",     "split_nodes",       "scan_merged_sizes",
    "scatter_merged", "order_arrivals", "copy_round_counts", "fill"};
const char* const kFormFactorKernels[] = {"candidate_form_factors"};
// replace_links makes a round's replacements, takes their F, casts their rays and runs the
// oracle on them: rays dominate.
const char* const kVisibilityKernels[] = {"candidate_visibility", "replace_links"};
const char* const kGatherKernels[] = {"gather_links"};
const char* const kPushPullKernels[] = {"pull_leaves", "pull_level", "pull_top_levels",
                                        "add_ambient", "sum_radiated_power"};

template <size_t N>
double phase_seconds(KernelProfiler& profiler, const char* const (&names)[N]) {
  double sum = 0.0;
  const auto& totals = profiler.totals();
  for (const char* name : names) {
    const auto found = totals.find(name);
    if (found != totals.end()) sum += found->second.seconds;
  }
  return sum;
}

// Device seconds of every phase so far; an iteration's are the difference of two readings.
struct PhaseClock {
  double refine = 0.0, form_factors = 0.0, visibility = 0.0, gather = 0.0, push_pull = 0.0;

  static PhaseClock read(KernelProfiler& profiler) {
    profiler.collect();
    return {phase_seconds(profiler, kRefineKernels), phase_seconds(profiler, kFormFactorKernels),
            phase_seconds(profiler, kVisibilityKernels), phase_seconds(profiler, kGatherKernels),
            phase_seconds(profiler, kPushPullKernels)};
  }
};

// The refinement thresholds, as the CPU solver derives them: the power thresholds as fractions
// of the radiated power (which sum_radiated_power keeps on the device), the area in the scene's
// units.
struct Thresholds {
  float eps = 0.0f;
  float shadow_eps = 0.0f;
  float min_area = 0.0f;
  int max_depth = 0;
};

size_t groups_for(size_t count) { return round_up(std::max<size_t>(count, 1), kGroupSize); }

// Work-items for `count` candidates of candidate_visibility, kRayLanes each.
size_t ray_groups_for(size_t count) { return groups_for(count * kRayLanes); }

class HierarchySolver {
 public:
  HierarchySolver(ClRuntime& runtime, const Scene& scene, const PolygonBvh* bvh,
                  const SolveSettings& settings, const DeviceHierarchyCapacity& capacity)
      : runtime_(runtime),
        settings_(settings),
        rays_(bvh ? settings.visibility_rays : 0),
        root_slice_pairs_(capacity.root_pairs),
        roots_(scene),
        bvh_(runtime, bvh),
        scan_(runtime),
        h_(runtime),
        round_counts_(runtime.allocate(kRoundCounts * sizeof(cl_uint), "refine round counts")),
        counts_read_(runtime, kRoundCounts * sizeof(cl_uint), "refine round counts' read") {
    if (settings.hierarchical.device_read_queue) {
      counts_copy_ = runtime.allocate(kRoundCounts * sizeof(cl_uint), "refine round counts' copy");
    }
    const std::string options =
        group_options() + " -DLEVEL_COUNT=" + std::to_string(kMaxLevels) +
        " -DROUND_LEVELS_AT=" + std::to_string(kRoundLevelsAt) +
        " -DROUND_ADDED_AT=" + std::to_string(kRoundAddedAt) +
        " -DROUND_CHANGE_AT=" + std::to_string(kRoundChangeAt) +
        " -DSCATTER_SCANNED_BLOCKS=" + std::to_string(kScatterScannedBlocks);
    const cl::Program refine =
        runtime.build("hierarchy_refine",
                      program_source({"hierarchy_oracle.cl", "hierarchy_refine.cl"}), options);
    const cl::Program links = runtime.build(
        "hierarchy_links", program_source({"hierarchy_oracle.cl", "hierarchy_links.cl"}), options);
    const cl::Program merge = runtime.build(
        "hierarchy_merge", program_source({"hierarchy_oracle.cl", "hierarchy_merge.cl"}), options);
    const cl::Program solve =
        runtime.build("hierarchy_solve", program_source("hierarchy_solve.cl"), options);
    for (const char* name :
         {"decide_links", "split_nodes", "undo_splits", "make_root_pairs", "flag_surviving",
          "compact_root_links", "place_root_segments", "copy_round_counts"}) {
      kernels_[name] = ArgumentKeepingKernel(make_kernel(refine, name));
    }
    for (const char* name : {"candidate_form_factors", "candidate_visibility", "replace_links"}) {
      kernels_[name] = ArgumentKeepingKernel(make_kernel(links, name));
    }
    for (const char* name : {"scan_merged_sizes", "scatter_merged", "order_arrivals"}) {
      kernels_[name] = ArgumentKeepingKernel(make_kernel(merge, name));
    }
    for (const char* name :
         {"gather_links", "sum_columns", "pull_leaves", "pull_level", "pull_top_levels",
          "add_ambient", "sum_radiated_power"}) {
      kernels_[name] = ArgumentKeepingKernel(make_kernel(solve, name));
    }
    if (counts_copy_()) {
      // Its buffers stay for the whole solve.
      set_args(kernels_.at("copy_round_counts"), 0, cl_int(kRoundCounts), round_counts_,
               counts_copy_);
    }
    // The buffers growth replaced go when the budget releases them, not when their kernels
    // next set those arguments.
    h_.budget.before_release = [this] {
      for (auto& [name, kernel] : kernels_) kernel.forget();
    };
    level_fill_ = runtime.allocate(kMaxLevels * sizeof(cl_uint), "level list counters");
    ambient_scale_ = runtime.allocate(sizeof(cl_float4), "ambient step");
    radiated_power_ = runtime.allocate(sizeof(cl_float), "radiated power");
    fill(level_fill_, cl_uint(0), kMaxLevels);
    std::vector<cl_uint> counts(kRoundCounts, 0);
    counts[kRoundLevelsAt] = static_cast<cl_uint>(roots_.size());
    CL_CHECK(runtime.queue().enqueueWriteBuffer(round_counts_, CL_TRUE, 0,
                                                kRoundCounts * sizeof(cl_uint), counts.data()));
    transferred_ += kRoundCounts * sizeof(cl_uint);

    for (int r = 0; r < roots_.root_count; ++r) {
      emitted_power_ += roots_.area[r] * channel_sum(roots_.emission[r]);
      total_area_ += roots_.area[r];
    }
    const HierarchicalSettings& hs = settings.hierarchical;
    // The round's counts and the level lists hold kMaxDepthLimit levels below the roots.
    if (hs.max_depth < 0 || hs.max_depth > kMaxDepthLimit) {
      throw InputError("--max-depth", std::to_string(hs.max_depth) + " is not in 0.." +
                                          std::to_string(kMaxDepthLimit));
    }
    if (hs.device_replacement_groups_per_unit < 0) {
      throw InputError("device_replacement_groups_per_unit",
                       std::to_string(hs.device_replacement_groups_per_unit) + " is negative");
    }
    limits_.eps = static_cast<float>(hs.eps);
    limits_.shadow_eps = static_cast<float>(hs.eps * hs.shadow_eps);
    limits_.min_area = static_cast<float>(hs.min_area * total_area_);
    limits_.max_depth = hs.max_depth;

    const DeviceHierarchyCapacity start = starting_capacity(capacity);
    grow([&] { return h_.reserve_nodes(runtime, std::max<size_t>(start.nodes, roots_.size())); });
    // Every link-sized array starts from the same capacity: the next arrays and the candidates
    // would otherwise grow from a few hundred elements through the first rounds.
    const size_t link_room = std::max<size_t>(start.links, 1);
    grow([&] { return h_.reserve_links(runtime, link_room); });
    grow([&] { return h_.reserve_next_links(runtime, link_room); });
    grow([&] { return h_.reserve_candidate_sets(runtime, link_room); });
    grow([&] { return h_.reserve_added(runtime, link_room, 0); });
    set_scene_form_factors(roots_, 0, settings.form_factor.receiver_samples, settings.threads);
    h_.upload_roots(runtime, roots_);
    fill(h_.split_wanted.buffer(), cl_uint(0), roots_.size());
    fill(h_.arrivals.buffer(), cl_uint(0), roots_.size());
    transferred_ += h_.bytes_uploaded + bvh_.bytes_uploaded;
  }

  HierarchicalResult solve() {
    HierarchicalResult result;
    Solution& solution = result.solution;
    HierarchyStats& stats = result.stats;
    const auto iterate_start = Clock::now();
    // The constructor's reserves count as setup.
    const double waited_before = host_seconds("wait for read"), grown_before = host_seconds("grow");
    KernelProfiler& profiler = runtime_.profiler();
    profiler.collect();
    const double device_start = profiler.total_seconds();
    sum_radiated_power();
    stats.initial_links = link_roots();
    PhaseClock before = PhaseClock::read(profiler);
    solution.timings_s["initial_linking"] = profiler.total_seconds() - device_start;
    RoundCounts counts = decide_all();
    stats.setup_bytes = take_transferred();

    const int max_iterations = iteration_cap(settings_, kDefaultMaxHierarchicalIterations,
                                             max_reflectance(roots_.reflectance));
    size_t levels_listed_for = 0;
    int links_changed_at = 0;
    while (solution.iterations < max_iterations) {
      IterationStats iteration;
      refine(iteration, counts);
      launch("gather_links", h_.node_count * kGatherLanes, cl_int(h_.node_count),
             h_.link_begin.buffer(), h_.link_count_of.buffer(), h_.links.senders.buffer(),
             h_.links.form_factors.buffer(), h_.links.visibilities.buffer(), h_.sent.buffer(),
             h_.reflectance.buffer(), h_.gathered.buffer(), h_.linked_form_factors.buffer());
      if (iteration.links_added > 0) links_changed_at = solution.iterations;
      const bool balance = solution.iterations < links_changed_at + kColumnBalanceIterations;
      if (balance) {
        launch("sum_columns", h_.link_count, cl_int(h_.link_count), h_.links.receivers.buffer(),
               h_.links.senders.buffer(), h_.links.form_factors.buffer(), h_.areas.buffer(),
               h_.first_child.buffer(), h_.ambient_gains.buffer(), h_.column_sums.buffer());
      }
      const bool list = levels_listed_for != h_.node_count;
      if (list) {
        list_levels();
        levels_listed_for = h_.node_count;
      }
      push_pull(list, balance);
      // The read that ends the iteration gives the change of B, with the next iteration's first
      // round already decided (unused if this one converged) unless no iteration may follow.
      counts = solution.iterations + 1 < max_iterations ? decide_all()
                                                        : read_round_counts(Behind::nothing);
      iteration.residual = emitted_power_ > 0.0 ? counts.change / emitted_power_ : 0.0;
      iteration.links = static_cast<long long>(h_.link_count);
      iteration.leaves = leaves();
      const PhaseClock after = PhaseClock::read(profiler);
      iteration.refine_s = after.refine - before.refine;
      iteration.form_factors_s = after.form_factors - before.form_factors;
      iteration.visibility_s = after.visibility - before.visibility;
      iteration.gather_s = after.gather - before.gather;
      iteration.push_pull_s = after.push_pull - before.push_pull;
      before = after;
      iteration.transfer_bytes = take_transferred();
      stats.iterations.push_back(iteration);
      ++solution.iterations;
      solution.residual = iteration.residual;
      report_progress(settings_, "hierarchical", "iteration", solution.iterations, "residual",
                      solution.residual);
      if (settings_.on_iteration) show_iteration();
      if (solution.residual <= settings_.tolerance) {
        solution.converged = true;
        discard_splits(counts);
        break;
      }
    }
    for (const char* phase : {"refine", "form_factors", "visibility", "gather", "push_pull"}) {
      solution.timings_s[phase] = 0.0;
    }
    for (const IterationStats& it : stats.iterations) {
      solution.timings_s["refine"] += it.refine_s;
      solution.timings_s["form_factors"] += it.form_factors_s;
      solution.timings_s["visibility"] += it.visibility_s;
      solution.timings_s["gather"] += it.gather_s;
      solution.timings_s["push_pull"] += it.push_pull_s;
    }
    // Device time from the first link to convergence, without program builds or the download.
    solution.timings_s["device"] = profiler.total_seconds() - device_start;

    solution.timings_s["iterate"] = seconds_since(iterate_start);
    // Of which the host waited for the device in its reads (the rest it spent issuing work).
    solution.timings_s["waiting"] = host_seconds("wait for read") - waited_before;
    // And the host time spent growing the arrays' capacity.
    solution.timings_s["growing"] = host_seconds("grow") - grown_before;
    const auto result_start = Clock::now();
    const std::vector<int> first_child = download_tree();
    const std::vector<cl_float4> radiosity = download_radiosity();
    // The device is idle after the blocking downloads: the buffers growth replaced go now.
    h_.budget.release_retired();
    stats.nodes = static_cast<long long>(h_.node_count);
    stats.leaves = leaves();
    stats.capacity_growths = growths_;
    solution.links = static_cast<long long>(h_.link_count);
    result.leaves = leaf_mesh(roots_, first_child, settings_.threads);
    solution.radiosity.reserve(static_cast<size_t>(stats.leaves));
    for (size_t i = 0; i < first_child.size(); ++i) {
      if (first_child[i] < 0) solution.radiosity.push_back(rgb(radiosity[i]));
    }
    stats.depth = level_size_.empty() ? 0 : static_cast<int>(level_size_.size()) - 1;
    if (settings_.hierarchical.links_of >= 0) {
      result.links_of_leaf =
          links_of_leaf(replay(first_child, radiosity), settings_.hierarchical.links_of);
    }
    stats.result_bytes = take_transferred();
    solution.timings_s["result"] = seconds_since(result_start);
    return result;
  }

 private:
  // Levels the per-level lists hold: roots and kMaxDepthLimit levels below, rounded up.
  static constexpr int kMaxLevels = 16;
  static_assert(kMaxDepthLimit < kMaxLevels);
  // The round's counts (kernels/hierarchy_oracle.cl): the links the iteration's rounds added
  // at 2, the change of B (a float) at 3, the level sizes, and three pairs of counters (links
  // refined, leaves to split) that rounds take in turn, at 0 and after the level sizes.
  static constexpr int kRoundAddedAt = 2;
  static constexpr int kRoundChangeAt = 3;
  static constexpr int kRoundLevelsAt = 4;
  static constexpr int kCounterPairs = 3;
  static constexpr int kCountersAt[kCounterPairs] = {0, kRoundLevelsAt + kMaxLevels,
                                                     kRoundLevelsAt + kMaxLevels + 2};
  static constexpr int kRoundCounts = kRoundLevelsAt + kMaxLevels + 4;
  // Up to this many blocks of the segment sizes' scan, scatter_merged adds the blocks before
  // each start itself (SCATTER_SCANNED_BLOCKS of hierarchy_merge.cl): a launch fewer.
  static constexpr size_t kScatterScannedBlocks = 2048;
  // Up to this many blocks of split counts, split_nodes sums those before its block itself;
  // beyond, their prefix sum comes first (a launch more per round).
  static constexpr size_t kSplitSummedBlocks = 2048;
  static_assert(DeviceHierarchy::kSplitBlock * HR_CHILD_COUNT == kGroupSize,
                "a block of split counts is the nodes of one split_nodes group");
  // Unless told otherwise, the arrays start at this share of the device's memory, with four
  // links per node (the Cornell box ends with about two; the rounds' candidates come on top),
  // and no fewer nodes than the least.
  static constexpr size_t kStartingMemoryShare = 1024;
  static constexpr size_t kStartingLinksPerNode = 4;
  static constexpr size_t kLeastStartingNodes = size_t(1) << 10;
  // The top levels of the hierarchy that pull_top_levels pulls by one work-group hold at most
  // this many nodes (a few passes of its work-items per level).
  static constexpr size_t kTopLevelNodes = 2048;
  // The least root pairs of a slice of the initial linking unless asked otherwise (or than the
  // share of the device's memory the arrays start from holds): the slices' reads and launches
  // stay few beside their work where the candidate arrays start small.
  static constexpr size_t kLeastRootSlicePairs = size_t(1) << 20;
  // The least guess of an iteration's first round (hierarchy_links.cl launches over it).
  static constexpr size_t kFirstRoundGuessFloor = 1024;

  // Growth in mid-solve costs the host an allocation per array and holds up the rounds behind
  // it (docs/HIERARCHICAL_DEVICE.md, "Buffers"), while a share of the memory
  // that a large device does not miss holds such a solve from the start.
  DeviceHierarchyCapacity starting_capacity(const DeviceHierarchyCapacity& asked) const {
    const size_t share = runtime_.device().global_memory / kStartingMemoryShare;
    const size_t nodes =
        asked.nodes > 0
            ? asked.nodes
            : std::max(kLeastStartingNodes,
                       share / (h_.node_bytes() + kStartingLinksPerNode * h_.link_bytes()));
    return {nodes, asked.links > 0 ? asked.links : kStartingLinksPerNode * nodes};
  }

  // The kernels index links, candidates and added links by int: `count` of `what` must fit.
  static void check_link_index(size_t count, const std::string& what, const std::string& advice) {
    constexpr int kLargest = std::numeric_limits<cl_int>::max();
    if (count <= static_cast<size_t>(kLargest)) return;
    throw InputError("opencl", what + " number " + std::to_string(count) +
                                   ", more than the device's int indices reach (" +
                                   std::to_string(kLargest) + "); " + advice);
  }

  // Sets the arguments in order and launches over `count` work-items (rounded up to groups).
  template <typename... Args>
  void launch(const char* name, size_t count, const Args&... args) {
    ArgumentKeepingKernel& kernel = kernels_.at(name);
    set_args(kernel, 0, args...);
    runtime_.launch(kernel, name, cl::NDRange(groups_for(count)), cl::NDRange(kGroupSize));
  }

  // Runs `call`, adding its host time to the runtime's host totals under `what`.
  template <typename Call>
  void host_timed(const char* what, Call call) {
    const auto start = Clock::now();
    call();
    runtime_.add_host_time(what, start, Clock::now());
  }

  // The host time the runtime has counted under `what`.
  double host_seconds(const char* what) const {
    const auto& totals = runtime_.host_totals();
    const auto found = totals.find(what);
    return found == totals.end() ? 0.0 : found->second.seconds;
  }

  // Runs a reserve (which returns whether any array moved), counting the moves and the host
  // time they take (allocation of the larger buffers, the copies enqueued).
  template <typename Reserve>
  void grow(Reserve reserve) {
    host_timed("grow", [&] { growths_ += reserve(); });
  }

  long long take_transferred() { return static_cast<long long>(std::exchange(transferred_, 0)); }

  long long leaves() const { return roots_.root_count + 3 * splits_; }

  template <typename T>
  void fill(const cl::Buffer& buffer, T value, size_t count) {
    if (count == 0) return;
    if (!runtime_.profiling()) {
      CL_CHECK(runtime_.queue().enqueueFillBuffer(buffer, value, 0, count * sizeof(T)));
      return;
    }
    cl::Event event;
    CL_CHECK(
        runtime_.queue().enqueueFillBuffer(buffer, value, 0, count * sizeof(T), nullptr, &event));
    runtime_.profiler().record("fill", event);
  }

  // F and V of the root pairs [0, count) in the candidate arrays.
  void evaluate_root_pairs(size_t count) {
    ArgumentKeepingKernel& ff = kernels_.at("candidate_form_factors");
    int next = set_args(ff, 0, cl_int(count), h_.candidates.receivers.buffer(),
                        h_.candidates.senders.buffer());
    next = bvh_.bind(ff, bind_nodes(ff, bind_form_factor_settings(ff, next)));
    set_args(ff, next, h_.candidates.form_factors.buffer(), h_.candidates.visibilities.buffer());
    runtime_.launch(ff, "candidate_form_factors", cl::NDRange(groups_for(count)),
                    cl::NDRange(kGroupSize));
    if (rays_ == 0) return;
    ArgumentKeepingKernel& v = kernels_.at("candidate_visibility");
    next = set_args(v, 0, cl_int(count), h_.candidates.receivers.buffer(),
                    h_.candidates.senders.buffer(), cl_int(rays_));
    next = bvh_.bind(v, bind_nodes(v, next));
    set_args(v, next, h_.candidates.visibilities.buffer());
    runtime_.launch(v, "candidate_visibility", cl::NDRange(ray_groups_for(count)),
                    cl::NDRange(kGroupSize));
  }

  // The four replacements of each link the round refined (the kernel reads how many from the
  // round's counts, and does nothing if more than `refined_bound` or if the round's children
  // did not fit `node_room` beside the `nodes_before`), their pairs, F and V, and the oracle on
  // those that survive: kept ones join the iteration's added links, refined ones make the next
  // round, counted on the next pair of counters and split counts. The refined links are the
  // iteration's links in its first round, the round before's candidates later. The candidate
  // and added arrays must have room for four per link of the bound. The host's state moves on
  // to the next round (retreat_round takes it back when the kernel did nothing).
  void evaluate_replacements(size_t refined_bound, size_t nodes_before, size_t node_room) {
    const size_t bound = HR_CHILD_COUNT * refined_bound;
    const DeviceLinks& refined = refined_from_links_ ? h_.links : h_.refined_candidates;
    DeviceLinks& candidates = h_.candidates;
    ArgumentKeepingKernel& kernel = kernels_.at("replace_links");
    const size_t per_group =
        replacements_per_group(bound, settings_.hierarchical.device_replacement_groups_per_unit,
                               runtime_.device().compute_units);
    int next = set_args(
        kernel, 0, cl_int(bound), cl_int(per_group), counters_of(round_), cl_int(nodes_before),
        clamped(node_room), counters_of(round_ + 2), h_.split_counts.buffer(),
        refined.receivers.buffer(), refined.senders.buffer(), refined.decisions.buffer(),
        h_.refined_links.buffer(), candidates.receivers.buffer(), candidates.senders.buffer());
    next = bvh_.bind(kernel, bind_nodes(kernel, bind_form_factor_settings(kernel, next)));
    set_args(kernel,
             bind_oracle(kernel, next, h_.next_split_counts.buffer(), counters_of(round_ + 1)),
             candidates.decisions.buffer(), h_.next_refined_links.buffer(),
             h_.added_receivers.buffer(), h_.added_senders.buffer(), h_.added_form_factors.buffer(),
             h_.added_visibilities.buffer(), h_.arrivals.buffer(), h_.arrival_numbers.buffer());
    const size_t groups = (std::max<size_t>(bound, 1) + per_group - 1) / per_group;
    runtime_.launch(kernel, "replace_links", cl::NDRange(groups * kGroupSize),
                    cl::NDRange(kGroupSize));
    next_round();
    refined_from_links_ = false;
  }

  // The round's state handed on: these candidates, the slots that name those refined and the
  // split counts of the leaves they split are what the next round works from.
  void next_round() {
    swap_round_pairs();
    ++round_;
  }

  // Takes the host's state back to the round before evaluate_replacements, whose kernel found
  // that the round did not fit and did nothing.
  void retreat_round(bool refined_from_links) {
    swap_round_pairs();
    --round_;
    refined_from_links_ = refined_from_links;
  }

  // The arrays that a round and the next take in turn.
  void swap_round_pairs() {
    std::swap(h_.candidates, h_.refined_candidates);
    std::swap(h_.refined_links, h_.next_refined_links);
    std::swap(h_.split_counts, h_.next_split_counts);
  }

  // The pair of counters that round `round` counts its refined links and leaves to split on
  // (rounds take kCounterPairs pairs in turn).
  static cl_int counters_of(long long round) { return kCountersAt[round % kCounterPairs]; }

  // A count as a kernel's int argument, at most INT_MAX.
  static cl_int clamped(size_t count) {
    return cl_int(std::min<size_t>(count, std::numeric_limits<cl_int>::max()));
  }

  // How F is computed and how many rays V takes (kind, receiver samples, rays), from `next`.
  int bind_form_factor_settings(ArgumentKeepingKernel& kernel, int next) {
    return set_args(kernel, next, cl_int(static_cast<int>(settings_.form_factor.kind)),
                    cl_int(settings_.form_factor.receiver_samples), cl_int(rays_));
  }

  // The node arrays as MESH_ARGS.
  int bind_nodes(ArgumentKeepingKernel& kernel, int first) {
    return set_args(kernel, first, h_.corners.buffer(), h_.corner_counts.buffer(),
                    h_.normals.buffer(), h_.centroids.buffer(), h_.areas.buffer(),
                    h_.surfaces.buffer());
  }

  // Links every pair of roots that can exchange light and see each other; returns their number.
  // The pairs go through the candidate arrays in slices of whole receivers (at least one), so
  // that a scene of many polygons needs neither roots^2 candidates at once nor more of them in
  // one launch than an int counts, nor a read per receiver.
  long long link_roots() {
    const size_t roots = static_cast<size_t>(roots_.root_count);
    const size_t least_pairs =
        std::min(kLeastRootSlicePairs,
                 runtime_.device().global_memory / kStartingMemoryShare / h_.root_pair_bytes());
    const size_t slice_pairs =
        root_slice_pairs_ > 0 ? root_slice_pairs_ : std::max(h_.candidate_room(), least_pairs);
    const size_t receivers_per_slice =
        std::max<size_t>(1, slice_pairs / std::max<size_t>(roots, 1));
    h_.link_count = 0;
    for (size_t first = 0; first < roots; first += receivers_per_slice) {
      link_root_slice(first, std::min(receivers_per_slice, roots - first));
    }
    return static_cast<long long>(h_.link_count);
  }

  // The links of receivers [first, first + receivers) with every root, after those of the
  // slices before; one read (their number, to make room for them).
  void link_root_slice(size_t first, size_t receivers) {
    const size_t roots = static_cast<size_t>(roots_.root_count);
    const size_t pairs = receivers * roots;
    grow([&] { return h_.reserve_root_pairs(runtime_, pairs); });
    launch("make_root_pairs", pairs, cl_int(first), cl_int(receivers), cl_int(roots),
           h_.candidates.receivers.buffer(), h_.candidates.senders.buffer());
    evaluate_root_pairs(pairs);
    launch("flag_surviving", pairs, cl_int(pairs), h_.candidates.form_factors.buffer(),
           h_.candidate_flags.buffer());
    scan_(h_.candidate_flags, h_.candidate_slots, pairs);
    cl_uint links = 0;
    CL_CHECK(runtime_.queue().enqueueReadBuffer(h_.candidate_slots, CL_TRUE,
                                                pairs * sizeof(cl_uint), sizeof links, &links));
    transferred_ += sizeof links;
    const size_t base = h_.link_count;
    check_link_index(base + links, "the roots' links",
                     "the scene has too many polygons that see each other");
    grow([&] { return h_.reserve_links(runtime_, base + links); });
    launch("compact_root_links", pairs, cl_int(pairs), cl_int(base),
           h_.candidates.receivers.buffer(), h_.candidates.senders.buffer(),
           h_.candidates.form_factors.buffer(), h_.candidates.visibilities.buffer(),
           h_.candidate_slots.buffer(), h_.links.receivers.buffer(), h_.links.senders.buffer(),
           h_.links.form_factors.buffer(), h_.links.visibilities.buffer());
    launch("place_root_segments", receivers + 1, cl_int(first), cl_int(receivers), cl_int(roots),
           cl_int(base), h_.candidate_slots.buffer(), h_.link_begin.buffer(),
           h_.link_count_of.buffer());
    h_.link_count = base + links;
  }

  // What the host reads of a round's counts (the level sizes it keeps aside), and the change of
  // B the iteration before left with them.
  struct RoundCounts {
    size_t refined = 0, splits = 0, added = 0;
    double change = 0.0;
  };

  // The oracle on every link (the first round of an iteration), which also scans the links'
  // kept flags by blocks for the merge, and the read of its counts.
  RoundCounts decide_all() {
    const size_t l = h_.link_count;
    ArgumentKeepingKernel& kernel = kernels_.at("decide_links");
    const int next =
        set_args(kernel, 0, cl_int(l), h_.links.receivers.buffer(), h_.links.senders.buffer(),
                 h_.links.form_factors.buffer(), h_.links.visibilities.buffer(), h_.areas.buffer());
    set_args(kernel, bind_oracle(kernel, next, h_.split_counts.buffer(), counters_of(round_)),
             h_.links.decisions.buffer(), h_.refined_links.buffer(), h_.kept_scan.buffer(),
             h_.kept_totals.buffer());
    runtime_.launch(kernel, "decide_links", cl::NDRange(DeviceScan::blocks(l) * kGroupSize),
                    cl::NDRange(kGroupSize));
    // The first round goes behind the read over a guess of what it refines: twice what the
    // iteration before's first round refined. If the iteration has converged, discard_splits
    // takes back the children it made.
    refined_from_links_ = true;
    added_bound_ = 0;
    const RoundCounts counts =
        read_round_counts(Behind::round_start, std::min(l, first_round_guess_));
    first_round_guess_ = std::max(kFirstRoundGuessFloor, 2 * counts.refined);
    return counts;
  }

  // The children that the first round of an iteration that did not come made behind the read:
  // their parents are leaves again (the node count never counted them). Only the tree, which
  // the result reads: the level sizes, flags and counts on the device stay as that round left
  // them, and nothing reads them after the solve.
  void discard_splits(const RoundCounts& counts) {
    if (!split_behind_read_ || counts.splits == 0) return;
    launch("undo_splits", h_.node_count, cl_int(h_.node_count), h_.first_child.buffer());
  }

  // The oracle's arguments (ORACLE_ARGS of hierarchy_oracle.cl) from `first`: the nodes it
  // reads, its thresholds, and the split counts and counters of the round it decides.
  int bind_oracle(ArgumentKeepingKernel& kernel, int first, const cl::Buffer& split_counts,
                  cl_int counters) {
    return set_args(kernel, first, h_.radiosity.buffer(), h_.emission.buffer(), h_.levels.buffer(),
                    h_.first_child.buffer(), limits_.eps, limits_.shadow_eps, radiated_power_,
                    limits_.min_area,
                    cl_int(limits_.max_depth), h_.split_wanted.buffer(), split_counts,
                    round_counts_, counters);
  }

  // Refine rounds until the oracle keeps every link, from the counts of the iteration's first
  // round (decided over the links and read), then the merge of the links they added. Each
  // round decides the next; one read per round: the links refined, the leaves to split, the
  // links added so far and the level sizes.
  void refine(IterationStats& stats, RoundCounts counts) {
    const size_t replaced = counts.refined;
    if (replaced == 0) return;
    size_t added = 0;
    while (counts.refined > 0) {
      const size_t n = h_.node_count;
      const size_t refined = counts.refined, splits = counts.splits;
      ++stats.refine_rounds;

      // Rounds that refine only links of nodes split before make no children.
      const size_t nodes = n + HR_CHILD_COUNT * splits;
      if (splits > 0 && !split_behind_read_) {
        grow([&] { return h_.reserve_nodes(runtime_, nodes); });
        split_nodes(h_.node_room());
      }
      h_.node_count = nodes;
      splits_ += static_cast<long long>(splits);

      if (!replacements_behind_read_) {
        const size_t bound = HR_CHILD_COUNT * refined;
        check_link_index(added_bound_ + bound, "a refine round's candidates",
                         kCoarserHierarchyAdvice);
        grow([&] { return h_.reserve_candidates(runtime_, bound); });
        grow([&] { return h_.reserve_added(runtime_, added_bound_ + bound, added_bound_); });
        evaluate_replacements(refined, n, h_.node_room());
        added_bound_ += bound;
      }
      // The next round refines at most four per link this one refined.
      counts = read_round_counts(Behind::round_start, HR_CHILD_COUNT * refined);
      // The links that survived the round: those added, and those it refined again.
      stats.links_added += static_cast<long long>(counts.added - added + counts.refined);
      added = counts.added;
    }
    merge(replaced, added);
  }

  // The links the iteration added merged into the links grouped by receiver, without the
  // `refined` ones the first round replaced (hierarchy_merge.cl), from the kept links' prefix
  // sum by blocks that its oracle left (decide_all): the next segment sizes (kept links and the
  // arrivals that the rounds counted per receiver) with theirs by blocks (scatter_merged adds the
  // blocks before, or with very many blocks the scan is finished first), the kept links moved and
  // the added ones filed, then put in order.
  void merge(size_t refined, size_t added) {
    const size_t n = h_.node_count, l = h_.link_count;
    const cl::Buffer& kept_scan = h_.kept_scan.buffer();
    const cl::Buffer& kept_totals = h_.kept_totals.buffer();
    const size_t segment_blocks = DeviceScan::blocks(n);
    // A handle, not a reference: finish may move DeviceScan's levels.
    const cl::Buffer segment_totals = scan_.block_totals(n);
    ArgumentKeepingKernel& sizes = kernels_.at("scan_merged_sizes");
    set_args(sizes, 0, static_cast<cl_uint>(n), h_.link_begin.buffer(), h_.link_count_of.buffer(),
             kept_scan, kept_totals, h_.arrivals.buffer(), h_.next_count.buffer(),
             h_.segment_scan.buffer(), segment_totals);
    runtime_.launch(sizes, "scan_merged_sizes", cl::NDRange(segment_blocks * kGroupSize),
                    cl::NDRange(kGroupSize));
    const bool scatter_scans = segment_blocks <= kScatterScannedBlocks;
    if (!scatter_scans) scan_.finish(h_.segment_scan, n);

    const size_t merged = l - refined + added;
    check_link_index(merged, "the merged links", kCoarserHierarchyAdvice);
    grow([&] { return h_.reserve_next_links(runtime_, merged); });
    const DeviceLinks& next = h_.next_links;
    launch("scatter_merged", std::max({l, added, n + 1}), cl_int(l), h_.links.receivers.buffer(),
           h_.links.senders.buffer(), h_.links.form_factors.buffer(),
           h_.links.visibilities.buffer(), h_.links.decisions.buffer(), kept_scan, kept_totals,
           h_.link_begin.buffer(), h_.link_count_of.buffer(), h_.segment_scan.buffer(),
           segment_totals, cl_int(scatter_scans ? segment_blocks : 0), cl_int(n),
           h_.next_begin.buffer(), next.receivers.buffer(), next.senders.buffer(),
           next.form_factors.buffer(), next.visibilities.buffer(), cl_int(added),
           h_.added_receivers.buffer(), h_.arrival_numbers.buffer(), h_.merge_order.buffer(),
           round_counts_);
    if (added > 0) {
      launch("order_arrivals", added, cl_int(added), h_.added_receivers.buffer(),
             h_.added_senders.buffer(), h_.added_form_factors.buffer(),
             h_.added_visibilities.buffer(), h_.link_begin.buffer(), h_.link_count_of.buffer(),
             kept_scan, kept_totals, h_.next_begin.buffer(), h_.next_count.buffer(),
             h_.merge_order.buffer(), next.receivers.buffer(), next.senders.buffer(),
             next.form_factors.buffer(), next.visibilities.buffer());
    }
    std::swap(h_.links, h_.next_links);
    std::swap(h_.link_begin, h_.next_begin);
    std::swap(h_.link_count_of, h_.next_count);
    h_.link_count = merged;
    grow([&] { return h_.reserve_links(runtime_, merged); });
  }

  // The children of the leaves the round's oracle flagged (at node_count + 4 slot), numbered
  // from the flags' counts per block (the counts' prefix sum first when the blocks are more
  // than split_nodes sums itself); nothing when the round's counters count no leaf to split or
  // the children would not fit `node_room`.
  void split_nodes(size_t node_room) {
    const size_t n = h_.node_count;
    // One group per block that holds a node of [0, n): ceil(n / kSplitBlock). (The counts'
    // arrays are sized by split_blocks(), which covers node n as well.)
    const size_t groups = groups_for(HR_CHILD_COUNT * n) / kGroupSize;
    const bool offsets_given = groups > kSplitSummedBlocks;
    if (offsets_given) scan_(h_.split_counts, h_.split_offsets, groups);
    launch("split_nodes", HR_CHILD_COUNT * n, cl_int(n), clamped(node_room), counters_of(round_),
           cl_int(roots_.root_count), cl_int(settings_.form_factor.receiver_samples),
           h_.split_wanted.buffer(), h_.split_counts.buffer(), cl_int(offsets_given),
           h_.split_offsets.buffer(), h_.corners.buffer(), h_.corner_counts.buffer(),
           h_.normals.buffer(), h_.centroids.buffer(), h_.areas.buffer(), h_.surfaces.buffer(),
           h_.reflectance.buffer(), h_.emission.buffer(), h_.radiosity.buffer(),
           h_.gathered.buffer(), h_.parents.buffer(), h_.first_child.buffer(), h_.levels.buffer(),
           h_.scene_form_factors.buffer(), h_.ambient_gains.buffer(), h_.sent.buffer(),
           h_.sent_gains.buffer(), h_.column_sums.buffer(), h_.link_begin.buffer(), h_.link_count_of.buffer(), h_.arrivals.buffer(), round_counts_);
  }

  // What a round's read has enqueued behind it, for the device to run while the host takes in
  // the counts: nothing, or the whole next round (the splits, the replacements evaluated and
  // decided) over a bound of refined links, where
  // the candidate and added arrays have room for what the bound could need. The kernels check
  // on the device that the round fits the bound and the node arrays' room; what did not fit
  // the host does after the read, and a round that refines nothing leaves them without effect.
  enum class Behind { nothing, round_start };

  // The one read of a round (the counts the kernels keep); keeps the level sizes for push/pull.
  RoundCounts read_round_counts(Behind behind, size_t refined_bound = 0) {
    // The pair the last oracle counted on (the next round behind the read counts on the one
    // after it).
    const int counters = counters_of(round_);
    const size_t n = h_.node_count;
    const bool from_links = refined_from_links_;
    cl::Event read;
    // The wait comes even when a call after the read's enqueue fails: the read writes a member.
    // (An event never enqueued has no object, and waiting on it does nothing.)
    struct WaitFor {
      cl::Event& event;
      ~WaitFor() {
        if (event()) event.wait();
      }
    } wait_for_read{read};
    // Flushed at once, so that the device reads as soon as the round's kernels end, not once
    // the host has enqueued what goes behind the read (OpenCL issues commands at a flush).
    if (counts_copy_()) {
      // A copy read on the read queue: the work queue goes on to the kernels behind the read
      // at once (the copy's launch counts under its own name).
      const std::vector<cl::Event> copied = {runtime_.launch_with_event(
          kernels_.at("copy_round_counts"), "copy_round_counts",
          cl::NDRange(groups_for(kRoundCounts)), cl::NDRange(kGroupSize))};
      host_timed("read round counts", [&] {
        CL_CHECK(runtime_.queue().flush());
        CL_CHECK(runtime_.read_queue().enqueueReadBuffer(
            counts_copy_, CL_FALSE, 0, counts_read_.size(), counts_read_.data(), &copied, &read));
        CL_CHECK(runtime_.read_queue().flush());
      });
    } else {
      host_timed("read round counts", [&] {
        CL_CHECK(runtime_.queue().enqueueReadBuffer(round_counts_, CL_FALSE, 0, counts_read_.size(),
                                                    counts_read_.data(), nullptr, &read));
        CL_CHECK(runtime_.queue().flush());
      });
    }
    bool splits_launched = false, replacements_launched = false;
    size_t node_room = 0;
    if (behind != Behind::nothing) {
      const size_t bound = HR_CHILD_COUNT * refined_bound;
      // As the kernels see it (clamped), so that the host's test below is theirs.
      node_room = static_cast<size_t>(clamped(h_.node_room()));
      split_nodes(node_room);
      splits_launched = true;
      if (bound <= h_.candidate_room() && added_bound_ + bound <= h_.added_room()) {
        evaluate_replacements(refined_bound, n, node_room);
        replacements_launched = true;
      }
    }
    host_timed("flush", [&] { CL_CHECK(runtime_.queue().flush()); });
    host_timed("wait for read", [&] { CL_CHECK(read.wait()); });
    if (runtime_.profiling()) runtime_.profiler().record_for_trace("read round counts", read);
    const cl_uint* values = static_cast<const cl_uint*>(counts_read_.data());
    transferred_ += counts_read_.size();
    level_sizes_read_.assign(values + kRoundLevelsAt, values + kRoundLevelsAt + kMaxLevels);
    float change = 0.0f;
    std::memcpy(&change, &values[kRoundChangeAt], sizeof change);
    const RoundCounts counts{values[counters], values[counters + 1], values[kRoundAddedAt], change};
    // What the kernels behind the read did: the tests of splits_fit and candidate_count.
    const bool children_made =
        counts.splits == 0 || n + HR_CHILD_COUNT * counts.splits <= node_room;
    split_behind_read_ = splits_launched && children_made;
    replacements_behind_read_ =
        replacements_launched && children_made && counts.refined <= refined_bound;
    if (replacements_launched && !replacements_behind_read_) retreat_round(from_links);
    added_bound_ = counts.added + (replacements_behind_read_ ? HR_CHILD_COUNT * counts.refined : 0);
    return counts;
  }

  // The levels' places in the per-level node lists (which pull_leaves files), from the level
  // sizes the last round read.
  void list_levels() {
    level_first_.clear();
    level_size_.clear();
    size_t first = 0;
    for (cl_uint size : level_sizes_read_) {
      if (size == 0) break;
      level_first_.push_back(first);
      level_size_.push_back(size);
      first += size;
    }
  }

  // The scene's radiated power from the roots' B, for the oracle's next decisions.
  void sum_radiated_power() {
    launch("sum_radiated_power", 1, cl_int(roots_.root_count), h_.areas.buffer(),
           h_.radiosity.buffer(), radiated_power_);
  }

  // Push Bg down and pull B up: the leaves in one launch (which sums the change of B and the
  // ambient step's sums over its groups, and with `list` files the nodes by level), then the
  // interior nodes two levels per launch from the deepest, and the top levels, which hold few
  // nodes, by one work-group, which sums the groups' sums: the change into the round's counts
  // that the next read brings back, the ambient step's scale for add_ambient, which follows,
  // and the radiated power of the result.
  void push_pull(bool list, bool balance_columns) {
    const size_t n = h_.node_count;
    launch("pull_leaves", n, cl_int(n), h_.parents.buffer(), h_.first_child.buffer(),
           h_.areas.buffer(), h_.emission.buffer(), h_.reflectance.buffer(), h_.gathered.buffer(),
           h_.linked_form_factors.buffer(), h_.scene_form_factors.buffer(),
           cl_int(balance_columns), h_.column_sums.buffer(), h_.radiosity.buffer(),
           h_.ambient_gains.buffer(),
           h_.sent.buffer(), h_.sent_gains.buffer(), h_.change.buffer(), cl_int(list),
           h_.levels.buffer(), round_counts_, level_fill_, h_.level_nodes.buffer());
    // The deepest level holds only leaves; the interior levels below the top ones go two per
    // launch (not three: the work-items of the top levels would run long).
    size_t top = 0, top_nodes = 0;
    while (top + 1 < level_size_.size() && top_nodes + level_size_[top] <= kTopLevelNodes) {
      top_nodes += level_size_[top++];
    }
    size_t interior = level_size_.empty() ? 0 : level_size_.size() - 1;
    while (interior > top) {
      const bool two = interior - top >= 2;
      const size_t l = interior - (two ? 2 : 1);
      launch("pull_level", level_size_[l], cl_int(level_first_[l]), cl_int(level_size_[l]),
             cl_int(two), h_.level_nodes.buffer(), h_.first_child.buffer(), h_.areas.buffer(),
             h_.radiosity.buffer(), h_.ambient_gains.buffer(), h_.sent.buffer(),
             h_.sent_gains.buffer());
      interior = l;
    }
    launch("pull_top_levels", 1, cl_int(top), h_.level_nodes.buffer(), h_.first_child.buffer(),
           h_.areas.buffer(), h_.radiosity.buffer(), h_.ambient_gains.buffer(), h_.sent.buffer(),
           h_.sent_gains.buffer(), cl_int(groups_for(n) / kGroupSize), h_.change.buffer(),
           round_counts_, level_fill_, ambient_scale_);
    launch("add_ambient", n, cl_int(n), ambient_scale_, h_.ambient_gains.buffer(),
           h_.sent_gains.buffer(), h_.radiosity.buffer(), h_.sent.buffer(),
           h_.column_sums.buffer());
    sum_radiated_power();
  }

  // The leaves and their B so far, read back for settings_.on_iteration (--image-every-
  // iteration). Children that the next round made behind the read are numbered from the node
  // count, which does not count them yet: their parents are leaves still. The reads are the
  // pictures', not the solve's, and stay out of its transfer statistics.
  void show_iteration() {
    std::vector<int> first_child = download_tree();
    for (int& child : first_child) {
      if (child >= static_cast<int>(h_.node_count)) child = -1;
    }
    const std::vector<cl_float4> radiosity = download_radiosity();
    std::vector<glm::dvec3> leaf_b;
    for (size_t i = 0; i < first_child.size(); ++i) {
      if (first_child[i] < 0) leaf_b.push_back(rgb(radiosity[i]));
    }
    settings_.on_iteration(leaf_mesh(roots_, first_child, settings_.threads), leaf_b);
    take_transferred();
  }

  // The tree (first child of every node), read back.
  std::vector<int> download_tree() {
    const size_t n = h_.node_count;
    static_assert(std::is_same_v<cl_int, int>, "the tree is read into the host's ints");
    std::vector<int> first_child(n);
    CL_CHECK(runtime_.queue().enqueueReadBuffer(h_.first_child, CL_TRUE, 0, n * sizeof(cl_int),
                                                first_child.data()));
    transferred_ += n * sizeof(cl_int);
    return first_child;
  }

  // B of every node, read back (RGB and a fourth float that is not used).
  std::vector<cl_float4> download_radiosity() {
    const size_t n = h_.node_count;
    std::vector<cl_float4> values(n);
    CL_CHECK(runtime_.queue().enqueueReadBuffer(h_.radiosity, CL_TRUE, 0, n * sizeof(cl_float4),
                                                values.data()));
    transferred_ += n * sizeof(cl_float4);
    return values;
  }

  static glm::dvec3 rgb(const cl_float4& b) { return glm::dvec3(b.s[0], b.s[1], b.s[2]); }

  // The whole hierarchy with its links on the host (for --links-of): the splits replayed in
  // the order their children were numbered, so the node ids agree, then the links read back.
  Hierarchy replay(const std::vector<int>& first_child, const std::vector<cl_float4>& radiosity) {
    std::vector<std::pair<int, int>> splits;  // (first child, node)
    for (size_t i = 0; i < first_child.size(); ++i) {
      if (first_child[i] >= 0) splits.emplace_back(first_child[i], static_cast<int>(i));
    }
    std::sort(splits.begin(), splits.end());
    Hierarchy hierarchy = roots_;
    hierarchy.reserve(first_child.size());
    for (const auto& [child, node] : splits) {
      hierarchy.split(node);
      if (hierarchy.first_child[node] != child) {
        throw std::logic_error("device children are not numbered in split order");
      }
    }
    if (hierarchy.size() != radiosity.size()) {
      throw std::logic_error("the replayed splits do not make the device's nodes");
    }
    for (size_t i = 0; i < radiosity.size(); ++i) hierarchy.radiosity[i] = rgb(radiosity[i]);
    const size_t l = h_.link_count;
    std::vector<cl_int> receivers(l), senders(l);
    std::vector<cl_float> form_factors(l), visibilities(l);
    cl::CommandQueue& queue = runtime_.queue();
    CL_CHECK(queue.enqueueReadBuffer(h_.links.receivers, CL_TRUE, 0, l * sizeof(cl_int),
                                     receivers.data()));
    CL_CHECK(
        queue.enqueueReadBuffer(h_.links.senders, CL_TRUE, 0, l * sizeof(cl_int), senders.data()));
    CL_CHECK(queue.enqueueReadBuffer(h_.links.form_factors, CL_TRUE, 0, l * sizeof(cl_float),
                                     form_factors.data()));
    CL_CHECK(queue.enqueueReadBuffer(h_.links.visibilities, CL_TRUE, 0, l * sizeof(cl_float),
                                     visibilities.data()));
    transferred_ += l * 16;
    for (size_t k = 0; k < l; ++k) {
      hierarchy.links[receivers[k]].push_back({senders[k], visibilities[k], form_factors[k]});
    }
    return hierarchy;
  }

  ClRuntime& runtime_;
  const SolveSettings& settings_;
  int rays_;
  size_t root_slice_pairs_;  // as asked (DeviceHierarchyCapacity::root_pairs)
  Hierarchy roots_;
  DeviceBvh bvh_;
  DeviceScan scan_;
  DeviceHierarchy h_;
  cl::Buffer round_counts_, level_fill_;
  cl::Buffer ambient_scale_;  // float4: the ambient step's scale per channel
  cl::Buffer radiated_power_;  // float: sum A B, the scale of the oracle's thresholds
  // With the read queue (HierarchicalSettings::device_read_queue), what its reads read.
  cl::Buffer counts_copy_;
  std::map<std::string, ArgumentKeepingKernel> kernels_;
  Thresholds limits_;
  double emitted_power_ = 0.0, total_area_ = 0.0;
  long long splits_ = 0;
  int growths_ = 0;
  // The rounds so far: the one being decided counts on counters_of(round_), h_.split_counts
  // and h_.refined_links.
  long long round_ = 0;
  // What the last read enqueued behind it: the splits, the replacements.
  bool split_behind_read_ = false, replacements_behind_read_ = false;
  // Whether the next replacements replace links of the iteration's links (its first round) or
  // of the round before's candidates.
  bool refined_from_links_ = true;
  // A bound on the links the iteration's rounds have added, counting those enqueued.
  size_t added_bound_ = 0;
  // The bound of refined links over which the next iteration's first round goes behind its
  // read (at first all links).
  size_t first_round_guess_ = std::numeric_limits<size_t>::max();
  PinnedHostMemory counts_read_;  // what the round's read writes
  size_t transferred_ = 0;
  std::vector<cl_uint> level_sizes_read_;
  std::vector<size_t> level_first_, level_size_;
};

}  // namespace

size_t replacements_per_group(size_t bound, int groups_per_unit, unsigned compute_units) {
  size_t per_group = kGroupSize / kRayLanes;
  const size_t enough = static_cast<size_t>(groups_per_unit) * std::max(compute_units, 1u);
  while (groups_per_unit > 0 && per_group < static_cast<size_t>(kGroupSize) &&
         bound / (2 * per_group) >= enough) {
    per_group *= 2;
  }
  return per_group;
}

HierarchicalResult solve_hierarchical_opencl(ClRuntime& runtime, const Scene& scene,
                                             const PolygonBvh* bvh, const SolveSettings& settings,
                                             const DeviceHierarchyCapacity& capacity) {
  const auto start = Clock::now();
  HierarchySolver solver(runtime, scene, bvh, settings, capacity);
  const double setup_seconds = seconds_since(start);
  HierarchicalResult result = solver.solve();
  // setup: programs (built once per runtime), buffers, roots and BVH; iterate: initial linking
  // to convergence; result: the download and the leaves rebuilt on the host.
  result.solution.timings_s["setup"] = setup_seconds;
  result.solution.timings_s["solve"] = seconds_since(start);
  return result;
}

}  // namespace radiosity
