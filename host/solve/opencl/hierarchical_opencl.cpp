// Hierarchical radiosity on an OpenCL device (docs/DESIGN.md section 4): the iteration loop over
// the phases that run on the flattened hierarchy buffers of DeviceHierarchy (HierarchyDevice):
// the initial linking (device_root_links), the refine rounds (DeviceRefine), the merge of the
// links they add (DeviceMerge), the gather and push/pull (DevicePushPull). Per refine round the
// host reads one small group of counts (to allocate and to stop), the change of B of an
// iteration (for convergence) coming with them; the tree and B come back once at the end
// (hierarchy_download).
#include "solve/opencl/hierarchical_opencl.h"

#include <algorithm>
#include <string>
#include <vector>

#include "solve/leaf_links.h"
#include "solve/opencl/device_merge.h"
#include "solve/opencl/device_push_pull.h"
#include "solve/opencl/device_refine.h"
#include "solve/opencl/device_root_links.h"
#include "solve/opencl/hierarchy_device.h"
#include "solve/opencl/hierarchy_download.h"
#include "solve/opencl/phase_timer.h"
#include "solve/progress.h"
#include "solve/scene_form_factors.h"
#include "util/clock.h"
#include "util/numbers.h"

namespace radiosity {

namespace {

// Unless told otherwise, the arrays start (at kStartingMemoryShare of the device's memory) with
// four links per node (the Cornell box ends with about two; the rounds' candidates come on
// top), and no fewer nodes than the least.
constexpr size_t kStartingLinksPerNode = 4;
constexpr size_t kLeastStartingNodes = size_t(1) << 10;

double total_area(const Hierarchy& roots) {
  double area = 0.0;
  for (int r = 0; r < roots.root_count; ++r) area += roots.area[r];
  return area;
}

class HierarchySolver {
 public:
  HierarchySolver(ClRuntime& runtime, const Scene& scene, const PolygonBvh* bvh,
                  const SolveSettings& settings, const DeviceHierarchyCapacity& capacity)
      : settings_(settings),
        root_slice_pairs_(capacity.root_pairs),
        roots_(scene),
        device_(runtime, bvh, settings, roots_.size()),
        refine_(device_, settings.hierarchical, total_area(roots_)),
        merge_(device_),
        push_pull_(device_) {
    for (int r = 0; r < roots_.root_count; ++r) {
      emitted_power_ += roots_.area[r] * channel_sum(roots_.emission[r]);
    }
    DeviceHierarchy& h = device_.h;
    const DeviceHierarchyCapacity start = starting_capacity(capacity);
    device_.grow(
        [&] { return h.reserve_nodes(runtime, std::max<size_t>(start.nodes, roots_.size())); });
    // Every link-sized array starts from the same capacity: the next arrays and the candidates
    // would otherwise grow from a few hundred elements through the first rounds.
    const size_t link_room = std::max<size_t>(start.links, 1);
    device_.grow([&] { return h.reserve_links(runtime, link_room); });
    device_.grow([&] { return h.reserve_next_links(runtime, link_room); });
    device_.grow([&] { return h.reserve_candidate_sets(runtime, link_room); });
    device_.grow([&] { return h.reserve_added(runtime, link_room, 0); });
    set_scene_form_factors(roots_, 0, settings.form_factor.receiver_samples, settings.threads);
    h.upload_roots(runtime, roots_);
    device_.fill(h.split_wanted, cl_uint(0), roots_.size());
    device_.fill(h.arrivals, cl_uint(0), roots_.size());
    device_.transferred += h.bytes_uploaded + device_.bvh.bytes_uploaded;
  }

  HierarchicalResult solve() {
    HierarchicalResult result;
    Solution& solution = result.solution;
    HierarchyStats& stats = result.stats;
    ClRuntime& runtime = device_.runtime;
    const auto iterate_start = Clock::now();
    // The constructor's reserves count as setup.
    const double waited_before = host_seconds(runtime, "wait for read");
    const double grown_before = host_seconds(runtime, "grow");
    KernelProfiler& profiler = runtime.profiler();
    profiler.collect();
    const double device_start = profiler.total_seconds();
    push_pull_.sum_radiated_power();
    stats.initial_links = link_roots(device_, root_slice_pairs_);
    PhaseClock before = PhaseClock::read(profiler);
    solution.timings_s["initial_linking"] = profiler.total_seconds() - device_start;
    RoundCounts counts = refine_.decide_all();
    stats.setup_bytes = device_.take_transferred();

    const int max_iterations = iteration_cap(settings_, kDefaultMaxHierarchicalIterations,
                                             max_reflectance(roots_.reflectance));
    int links_changed_at = 0;
    while (solution.iterations < max_iterations) {
      IterationStats iteration;
      const DeviceRefine::LinkChanges changes = refine_.rounds(iteration, counts);
      if (changes.replaced > 0) merge_(changes.replaced, changes.added);
      if (iteration.links_added > 0) links_changed_at = solution.iterations;
      const bool balance = solution.iterations < links_changed_at + kColumnBalanceIterations;
      push_pull_.gather(balance);
      push_pull_.push_pull(balance);
      // The read that ends the iteration gives the change of B, with the next iteration's first
      // round already decided (unused if this one converged) unless no iteration may follow.
      counts = solution.iterations + 1 < max_iterations ? refine_.decide_all()
                                                        : refine_.read_change();
      iteration.residual = emitted_power_ > 0.0 ? counts.change / emitted_power_ : 0.0;
      iteration.links = static_cast<long long>(device_.h.link_count);
      iteration.leaves = leaves();
      const PhaseClock after = PhaseClock::read(profiler);
      after.since(before, iteration);
      before = after;
      iteration.transfer_bytes = device_.take_transferred();
      stats.iterations.push_back(iteration);
      ++solution.iterations;
      solution.residual = iteration.residual;
      report_progress(settings_, "hierarchical", "iteration", solution.iterations, "residual",
                      solution.residual);
      if (settings_.on_iteration) show_iteration();
      if (solution.residual <= settings_.tolerance) {
        solution.converged = true;
        refine_.discard_splits(counts);
        break;
      }
    }
    add_phase_timings(stats, solution.timings_s);
    // Device time from the first link to convergence, without program builds or the download.
    solution.timings_s["device"] = profiler.total_seconds() - device_start;

    solution.timings_s["iterate"] = seconds_since(iterate_start);
    // Of which the host waited for the device in its reads (the rest it spent issuing work).
    solution.timings_s["waiting"] = host_seconds(runtime, "wait for read") - waited_before;
    // And the host time spent growing the arrays' capacity.
    solution.timings_s["growing"] = host_seconds(runtime, "grow") - grown_before;
    const auto result_start = Clock::now();
    const std::vector<int> first_child = download_tree(device_);
    const std::vector<cl_float4> radiosity = download_radiosity(device_);
    // The device is idle after the blocking downloads: the buffers growth replaced go now.
    device_.h.budget.release_retired();
    stats.nodes = static_cast<long long>(device_.h.node_count);
    stats.leaves = leaves();
    stats.capacity_growths = device_.growths;
    solution.links = static_cast<long long>(device_.h.link_count);
    result.leaves = leaf_mesh(roots_, first_child, settings_.threads);
    solution.radiosity = radiosity_of_leaves(first_child, radiosity);
    stats.depth = push_pull_.depth();
    if (settings_.hierarchical.links_of >= 0) {
      result.links_of_leaf = links_of_leaf(replay(device_, roots_, first_child, radiosity),
                                           settings_.hierarchical.links_of);
    }
    stats.result_bytes = device_.take_transferred();
    solution.timings_s["result"] = seconds_since(result_start);
    return result;
  }

 private:
  // Growth in mid-solve costs the host an allocation per array and holds up the rounds behind
  // it (docs/HIERARCHICAL_DEVICE.md, "Buffers"), while a share of the memory that a large device
  // does not miss holds such a solve from the start.
  DeviceHierarchyCapacity starting_capacity(const DeviceHierarchyCapacity& asked) const {
    const DeviceHierarchy& h = device_.h;
    const size_t share = device_.runtime.device().global_memory / kStartingMemoryShare;
    const size_t nodes =
        asked.nodes > 0
            ? asked.nodes
            : std::max(kLeastStartingNodes,
                       share / (h.node_bytes() + kStartingLinksPerNode * h.link_bytes()));
    return {nodes, asked.links > 0 ? asked.links : kStartingLinksPerNode * nodes};
  }

  long long leaves() const { return roots_.root_count + 3 * refine_.splits(); }

  // The leaves and their B so far, read back for settings_.on_iteration (--image-every-
  // iteration). Children that the next round made behind the read are numbered from the node
  // count, which does not count them yet: their parents are leaves still. The reads are the
  // pictures', not the solve's, and stay out of its transfer statistics.
  void show_iteration() {
    std::vector<int> first_child = download_tree(device_);
    for (int& child : first_child) {
      if (child >= static_cast<int>(device_.h.node_count)) child = -1;
    }
    const std::vector<cl_float4> radiosity = download_radiosity(device_);
    settings_.on_iteration(leaf_mesh(roots_, first_child, settings_.threads),
                           radiosity_of_leaves(first_child, radiosity));
    device_.take_transferred();
  }

  const SolveSettings& settings_;
  size_t root_slice_pairs_;  // as asked (DeviceHierarchyCapacity::root_pairs)
  Hierarchy roots_;
  HierarchyDevice device_;
  DeviceRefine refine_;
  DeviceMerge merge_;
  DevicePushPull push_pull_;
  double emitted_power_ = 0.0;
};

}  // namespace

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
