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
#include "util/input_error.h"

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

}  // namespace

class HierarchicalOpenclSolver::Solver {
 public:
  Solver(ClRuntime& runtime, const Scene& scene, const PolygonBvh* bvh,
         const SolveSettings& settings, const DeviceHierarchyCapacity& capacity)
      : programs_before_(host_seconds(runtime, ClRuntime::kBuildPrograms)),
        settings_(settings),
        root_slice_pairs_(capacity.root_pairs),
        roots_(scene),
        device_(runtime, bvh, settings, roots_.size()),
        refine_(device_, settings.hierarchical, total_area(roots_)),
        merge_(device_),
        push_pull_(device_) {
    emitted_power_ = roots_.emitted_power();
    DeviceHierarchy& h = device_.h;
    const DeviceHierarchyCapacity room = starting_capacity(capacity);
    device_.grow(
        [&] { return h.reserve_nodes(runtime, std::max<size_t>(room.nodes, roots_.size())); });
    // Every link-sized array starts from the same capacity: the next arrays and the candidates
    // would otherwise grow from a few hundred elements through the first rounds.
    const size_t link_room = std::max<size_t>(room.links, 1);
    device_.grow([&] { return h.reserve_links(runtime, link_room); });
    device_.grow([&] { return h.reserve_next_links(runtime, link_room); });
    device_.grow([&] { return h.reserve_candidate_sets(runtime, link_room); });
    device_.grow([&] { return h.reserve_added(runtime, link_room, 0); });
    set_scene_form_factors(roots_, 0, settings.form_factor.receiver_samples, settings.threads);
    h.upload_roots(runtime, roots_);
    device_.fill(h.split_wanted, cl_uint(0), roots_.size());
    device_.fill(h.arrivals, cl_uint(0), roots_.size());
    device_.transferred += h.bytes_uploaded + device_.bvh.bytes_uploaded;
    setup_s_ = seconds_since(created_);
    programs_s_ = host_seconds(runtime, ClRuntime::kBuildPrograms) - programs_before_;
  }

  void set_materials(const Scene& scene) {
    for (int r = 0; r < roots_.root_count; ++r) {
      const Material& material = scene.material_of(scene.polygons[roots_.surface[r]]);
      roots_.reflectance[r] = material.reflectance;
      roots_.emission[r] = material.emission;
    }
    emitted_power_ = roots_.emitted_power();
    DeviceHierarchy& h = device_.h;
    device_.transferred += h.upload_root_materials(device_.runtime, roots_);
    auto& inherit = device_.kernels.inherit_materials;
    inherit.set<InheritMaterials::node_count>(cl_int(h.node_count));
    device_.launch(inherit, h.node_count - roots_.size());
  }

  void set_progress_step(std::function<void(long long, double)> step) {
    settings_.progress_step = std::move(step);
  }

  HierarchicalResult solve(LeafMesh leaf_mesh_wanted) {
    const auto start = Clock::now();
    HierarchicalResult result;
    Solution& solution = result.solution;
    HierarchyStats& stats = result.stats;
    ClRuntime& runtime = device_.runtime;
    // The constructor's reserves count as setup.
    const double waited_before = host_seconds(runtime, "wait for read");
    const double grown_before = host_seconds(runtime, "grow");
    KernelProfiler& profiler = runtime.profiler();
    profiler.collect();
    const double device_start = profiler.total_seconds();
    // A solve after a change of E or rho refines only from a settled B, as the CPU's does
    // (HierarchicalCpuSolver::solve says why).
    bool refining = !solved_;
    RoundCounts counts;
    if (!solved_) {
      push_pull_.sum_radiated_power();
      initial_links_ = link_roots(device_, root_slice_pairs_);
      solution.timings_s["initial_linking"] = profiler.total_seconds() - device_start;
    } else {
      refine_.restart(push_pull_.level_sizes());
    }
    stats.initial_links = initial_links_;
    PhaseClock before = PhaseClock::read(profiler);
    if (refining) counts = refine_.decide_all();
    stats.setup_bytes = device_.take_transferred();
    // Where nothing emits, B = 0: the change of B, relative to the emitted power, cannot say
    // so. (The device keeps the B it had, which the next light starts from.)
    const bool dark = solved_ && emitted_power_ == 0.0;
    solution.converged = dark;

    const int max_iterations = iteration_cap(settings_, kDefaultMaxHierarchicalIterations,
                                             max_reflectance(roots_.reflectance));
    int links_changed_at = 0;
    while (!solution.converged && solution.iterations < max_iterations) {
      IterationStats iteration;
      if (refining) {
        const DeviceRefine::LinkChanges changes = refine_.rounds(iteration, counts);
        if (changes.replaced > 0) merge_(changes.replaced, changes.added);
      }
      iteration.links = static_cast<long long>(device_.h.link_count);
      if (restarts_column_balance(iteration.links_added, iteration.links)) {
        links_changed_at = solution.iterations;
      }
      const bool balance = solution.iterations < links_changed_at + kColumnBalanceIterations;
      push_pull_.gather(balance);
      push_pull_.push_pull(balance);
      // The read that ends the iteration gives the change of B, with the next iteration's first
      // round already decided (unused if this one converged) unless no iteration may follow.
      const bool another = solution.iterations + 1 < max_iterations;
      counts = refining && another ? refine_.decide_all() : refine_.read_change();
      iteration.residual = emitted_power_ > 0.0 ? counts.change / emitted_power_ : 0.0;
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
      if (solution.residual > settings_.tolerance) continue;
      if (refining) {
        solution.converged = true;
        refine_.discard_splits(counts);
      } else if (another) {
        refining = true;
        counts = refine_.decide_all();
      }
    }
    add_phase_timings(stats, solution.timings_s);
    // Device time from the first link to convergence, without program builds or the download.
    solution.timings_s["device"] = profiler.total_seconds() - device_start;

    solution.timings_s["iterate"] = seconds_since(start);
    // Of which the host waited for the device in its reads (the rest it spent issuing work).
    solution.timings_s["waiting"] = host_seconds(runtime, "wait for read") - waited_before;
    // And the host time spent growing the arrays' capacity.
    solution.timings_s["growing"] = host_seconds(runtime, "grow") - grown_before;
    const auto result_start = Clock::now();
    // The tree changes only by growing: a solve that split nothing keeps the tree it read.
    const bool grown = first_child_.size() != device_.h.node_count;
    if (grown) first_child_ = download_tree(device_);
    if (grown || leaf_mesh_wanted == LeafMesh::every_solve) {
      result.leaves = leaf_mesh(roots_, first_child_, settings_.threads);
    }
    const cl_float4* radiosity = nullptr;
    if (dark) {
      solution.radiosity.assign(static_cast<size_t>(leaves()), glm::dvec3(0.0));
    } else {
      radiosity = radiosity_reader_.read(device_);
      solution.radiosity = radiosity_of_leaves(first_child_, radiosity);
    }
    // The device is idle after the blocking downloads: the buffers growth replaced go now.
    device_.h.budget.release_retired();
    stats.nodes = static_cast<long long>(device_.h.node_count);
    stats.leaves = leaves();
    stats.capacity_growths = device_.growths;
    solution.links = static_cast<long long>(device_.h.link_count);
    stats.depth = push_pull_.depth();
    if (settings_.hierarchical.links_of >= 0 && !dark) {
      result.links_of_leaf = links_of_leaf(replay(device_, roots_, first_child_, radiosity),
                                           settings_.hierarchical.links_of);
    }
    stats.result_bytes = device_.take_transferred();
    solution.timings_s["result"] = seconds_since(result_start);
    // setup: programs (built once per runtime; `programs` is that part), buffers, roots and
    // BVH, charged to the first solve; iterate: initial linking to convergence; result: the
    // download and the leaves rebuilt on the host.
    if (!solved_) {
      solution.timings_s["setup"] = setup_s_;
      solution.timings_s["programs"] = programs_s_;
    }
    solution.timings_s["solve"] = seconds_since(start) + (solved_ ? 0.0 : setup_s_);
    solved_ = true;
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
    const cl_float4* radiosity = radiosity_reader_.read(device_);
    settings_.on_iteration(leaf_mesh(roots_, first_child, settings_.threads),
                           radiosity_of_leaves(first_child, radiosity));
    device_.take_transferred();
  }

  // Set first, so that setup counts the programs' builds (HierarchyDevice) too.
  Clock::time_point created_ = Clock::now();
  double programs_before_;  // the runtime's program builds before this solver's
  SolveSettings settings_;
  size_t root_slice_pairs_;  // as asked (DeviceHierarchyCapacity::root_pairs)
  // The roots with the current materials.
  Hierarchy roots_;
  HierarchyDevice device_;
  DeviceRefine refine_;
  DeviceMerge merge_;
  DevicePushPull push_pull_;
  double emitted_power_ = 0.0;
  double setup_s_ = 0.0;
  double programs_s_ = 0.0;  // of setup_s_, building (or loading) the programs
  bool solved_ = false;
  long long initial_links_ = 0;
  // The tree as the last solve read it.
  std::vector<int> first_child_;
  RadiosityReader radiosity_reader_;
};

HierarchicalOpenclSolver::HierarchicalOpenclSolver(ClRuntime& runtime, const Scene& scene,
                                                   const PolygonBvh* bvh,
                                                   const SolveSettings& settings,
                                                   const DeviceHierarchyCapacity& capacity) {
  if (settings.hierarchical.clustering == Clustering::on) {
    throw InputError("--clustering on",
                     "clusters are built on the CPU backend only (the OpenCL hierarchy links "
                     "every pair of input polygons); use --backend cpu, or --clustering auto");
  }
  solver_ = std::make_unique<Solver>(runtime, scene, bvh, settings, capacity);
}

HierarchicalOpenclSolver::~HierarchicalOpenclSolver() = default;

void HierarchicalOpenclSolver::set_materials(const Scene& scene) { solver_->set_materials(scene); }

void HierarchicalOpenclSolver::set_progress_step(std::function<void(long long, double)> step) {
  solver_->set_progress_step(std::move(step));
}

HierarchicalResult HierarchicalOpenclSolver::solve(LeafMesh leaf_mesh) {
  return solver_->solve(leaf_mesh);
}

DeviceHierarchyCapacity device_capacity(const HierarchicalSettings& settings) {
  DeviceHierarchyCapacity capacity;
  if (settings.device_nodes > 0) capacity.nodes = settings.device_nodes;
  if (settings.device_links > 0) capacity.links = settings.device_links;
  return capacity;
}

HierarchicalResult solve_hierarchical_opencl(ClRuntime& runtime, const Scene& scene,
                                             const PolygonBvh* bvh, const SolveSettings& settings,
                                             const DeviceHierarchyCapacity& capacity) {
  return HierarchicalOpenclSolver(runtime, scene, bvh, settings, capacity)
      .solve(LeafMesh::every_solve);
}

}  // namespace radiosity
