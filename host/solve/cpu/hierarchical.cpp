// Hierarchical radiosity on the CPU (HSA91 with visibility): initial linking, then refine with
// the BF oracle, gather and push/pull until B settles.
#include "solve/cpu/hierarchical.h"

#include <algorithm>
#include <atomic>
#include <memory>
#include <optional>

#include "mesh/cluster_tree.h"
#include "shared/hierarchical_link.h"
#include "shared/hierarchy_geometry.h"
#include "solve/cpu/cluster_links.h"
#include "solve/cpu/hierarchy_steps.h"
#include "solve/cpu/link_evaluator.h"
#include "solve/hierarchy_memory.h"
#include "solve/leaf_links.h"
#include "solve/phase_timings.h"
#include "solve/progress.h"
#include "solve/scene_form_factors.h"
#include "solve/skipped_effects.h"
#include "util/clock.h"
#include "util/numbers.h"
#include "util/parallel_for.h"
#include "util/vector_slack.h"

namespace radiosity {

namespace {

// Nodes per chunk that parallel_for hands out: few where a node may make many links (form
// factors, rays), many where a node's work is a short loop.
constexpr size_t kLinkingChunk = 8;
constexpr size_t kLoopChunk = 256;

// The refinement thresholds: the power thresholds as fractions of the radiated power, the
// area in the scene's units.
struct Thresholds {
  double eps = 0.0;         // power B_s F A_r above which a link is refined
  double shadow_eps = 0.0;  // the same for a partly occluded link
  double min_area = 0.0;
  int max_depth = 0;
  double total_area = 0.0;
};

// Refinement and linking. Every pass runs over receivers in parallel and writes only the lists
// of its own receivers, and new nodes are numbered in a serial pass in id order, so the
// hierarchy and its links are the same whatever the threads do.
class Refiner {
 public:
  // `clusters` null: the roots link to each other, not to clusters.
  Refiner(Hierarchy& hierarchy, const LinkEvaluator& evaluator, ClusterLinks* clusters,
          const Thresholds& thresholds, int receiver_samples, int threads)
      : h_(hierarchy),
        evaluator_(evaluator),
        clusters_(clusters),
        limits_(thresholds),
        samples_(receiver_samples),
        threads_(threads) {}

  // Links every pair of roots that can exchange light (F > 0), or with clusters every root to
  // the clusters far from it and to the roots near it. Returns the number of links.
  long long link_roots() {
    if (clusters_) {
      clusters_->link_all(link_thresholds_, h_.links, threads_);
      return test_root_visibility() + clusters_->link_count();
    }
    parallel_for(static_cast<size_t>(h_.root_count), threads_, kLinkingChunk,
                 [&](size_t begin, size_t end) {
                   for (size_t r = begin; r < end; ++r) {
                     for (int s = 0; s < h_.root_count; ++s) {
                       if (s != static_cast<int>(r)) add_link(h_.links[r], static_cast<int>(r), s);
                     }
                   }
                 });
    return test_root_visibility();
  }

  // Refines against the current B until no link wants it: each round decides the links not yet
  // decided (all of them in the first round, then the ones the round before made), splits the
  // nodes they ask for and replaces each refined link by the four links of the split side. The
  // power thresholds are the fractions of `radiated_power`, the scene's sum of A B.
  void refine(double radiated_power, IterationStats& stats) {
    const auto refine_start = Clock::now();
    const double power = hr_threshold_power(radiated_power);
    link_thresholds_.eps = limits_.eps * power;
    link_thresholds_.shadow_eps = limits_.shadow_eps * power;
    link_thresholds_.mean_radiosity = limits_.total_area > 0.0 ? power / limits_.total_area : 0.0;
    if (clusters_) {
      const auto recast_start = Clock::now();
      recast_brightened();
      stats.visibility_s += seconds_since(recast_start);
      const auto cluster_start = Clock::now();
      stats.links_added += refine_cluster_links();
      stats.form_factors_s += seconds_since(cluster_start);
      const auto visibility_start = Clock::now();
      test_visibility(roots());
      stats.visibility_s += seconds_since(visibility_start);
    }
    std::vector<int> pending;
    for (size_t n = 0; n < h_.size(); ++n) {
      if (!h_.links[n].empty()) pending.push_back(static_cast<int>(n));
    }
    first_new_.assign(h_.size(), 0);
    pushes_down_.assign(h_.size(), 0);
    expands_.assign(h_.size(), 0);
    while (!pending.empty()) {
      const long long refined = decide(pending);
      if (refined == 0) break;
      // Each refined link becomes four: refused before they are made where they cannot fit.
      require_refinement_memory(4.0 * static_cast<double>(refined));
      ++stats.refine_rounds;
      const std::vector<int> changed = split_and_collect(pending);

      const auto form_factor_start = Clock::now();
      relink(changed);
      stats.form_factors_s += seconds_since(form_factor_start);

      const auto visibility_start = Clock::now();
      stats.links_added += test_visibility(changed);
      stats.visibility_s += seconds_since(visibility_start);
      for (int node : pending) pushes_down_[node] = expands_[node] = 0;
      pending = changed;
    }
    const auto form_factor_start = Clock::now();
    set_pending_scene_form_factors();
    stats.form_factors_s += seconds_since(form_factor_start);
    stats.refine_s = seconds_since(refine_start) - stats.form_factors_s - stats.visibility_s;
  }

  // The scene form factors of the leaves made since the last call (the roots, at the first), as
  // the gather needs them. Once the rounds are done: a node split in the round after the one that
  // made it never needs its own, nor does a root that the first refinement splits.
  void set_pending_scene_form_factors() {
    if (scene_form_factors_from_ == h_.size()) return;
    set_scene_form_factors(h_, scene_form_factors_from_, samples_, threads_,
                           clusters_ ? &clusters_->tree() : nullptr);
    scene_form_factors_from_ = h_.size();
  }

 private:
  // Whether the link r <- sender is faint (hr_faint_link) in a clustered solve whose faint
  // links take fewer rays; its V then takes those.
  bool faint(int r, int sender, double form_factor) const {
    const LinkThresholds& t = link_thresholds_;
    return clusters_ && evaluator_.fewer_faint_rays() &&
           hr_faint_link(channel_sum(h_.radiosity[sender]), form_factor, h_.area[r], t.eps,
                         t.shadow_eps, t.mean_radiosity);
  }

  // Sets the link's V from its rays, the faint link's where it is faint.
  void cast_visibility(int r, HierarchyLink& link) const {
    link.faint_rays = faint(r, link.sender, link.form_factor);
    link.visibility = evaluator_.visibility(r, link.sender, link.faint_rays);
  }

  // Casts again with all the rays the visibility of every link that was faint and is no longer,
  // before the oracle decides by it.
  void recast_brightened() {
    parallel_for(h_.size(), threads_, kLinkingChunk, [&](size_t begin, size_t end) {
      for (size_t r = begin; r < end; ++r) {
        const int receiver = static_cast<int>(r);
        for (HierarchyLink& link : h_.links[r]) {
          if (link.faint_rays && !faint(receiver, link.sender, link.form_factor)) {
            link.faint_rays = false;
            link.visibility = evaluator_.visibility(receiver, link.sender, false);
          }
        }
        if (receiver < h_.root_count) clusters_->recast_brightened(receiver, link_thresholds_);
      }
    });
    clusters_->recast_brightened_pairs(link_thresholds_, threads_);
  }

  std::vector<int> roots() const {
    std::vector<int> ids(h_.root_count);
    for (int r = 0; r < h_.root_count; ++r) ids[r] = r;
    return ids;
  }

  // The oracle on the roots' cluster links, before the rounds (which then decide the links to
  // roots that replace refined ones). The links to roots it makes start at first_new_, for
  // test_visibility. Returns the links made.
  long long refine_cluster_links() {
    first_new_.assign(h_.size(), 0);
    for (int r = 0; r < h_.root_count; ++r) first_new_[r] = h_.links[r].size();
    std::atomic<long long> made{clusters_->refine_pairs(link_thresholds_, h_.links, threads_)};
    parallel_for(
        static_cast<size_t>(h_.root_count), threads_, kLinkingChunk, [&](size_t begin, size_t end) {
          long long found = 0;
          for (size_t r = begin; r < end; ++r) {
            found += clusters_->refine_root(static_cast<int>(r), link_thresholds_, h_.links[r]);
          }
          made += found;
        });
    return made;
  }

  bool splittable(int node) const {
    return !h_.is_leaf(node) ||
           hr_may_split(h_.level[node], h_.area[node], limits_.max_depth, limits_.min_area);
  }

  int decision(int receiver, const HierarchyLink& link) const {
    const int sender = link.sender;
    return hr_refine(channel_sum(h_.radiosity[sender]), channel_sum(h_.emission[sender]) > 0.0,
                     link.form_factor, link.visibility, h_.area[receiver], h_.area[sender],
                     splittable(receiver), splittable(sender), link_thresholds_.eps,
                     link_thresholds_.shadow_eps);
  }

  // Pass 1: the oracle on every undecided link of the pending receivers. Marks the leaves to
  // split and the receivers whose lists change. Returns the number of links refined.
  long long decide(const std::vector<int>& pending) {
    split_wanted_ = std::make_unique<std::atomic<unsigned char>[]>(h_.size());
    std::atomic<long long> refined{0};
    parallel_for(pending.size(), threads_, kLoopChunk, [&](size_t begin, size_t end) {
      long long found = 0;
      for (size_t i = begin; i < end; ++i) {
        const int r = pending[i];
        const std::vector<HierarchyLink>& links = h_.links[r];
        for (size_t k = first_new_[r]; k < links.size(); ++k) {
          const int d = decision(r, links[k]);
          if (d == HR_SPLIT_RECEIVER) {
            pushes_down_[r] = 1;
            if (h_.is_leaf(r)) split_wanted_[r].store(1, std::memory_order_relaxed);
          } else if (d == HR_SPLIT_SENDER) {
            expands_[r] = 1;
            if (h_.is_leaf(links[k].sender)) {
              split_wanted_[links[k].sender].store(1, std::memory_order_relaxed);
            }
          }
          found += d != HR_KEEP;
        }
      }
      refined += found;
    });
    return refined;
  }

  // Pass 2 (serial, in id order, so node ids do not depend on the threads): splits the marked
  // leaves, and lists the receivers whose lists change: those with refined links and the
  // children that inherit links from a refined parent.
  std::vector<int> split_and_collect(const std::vector<int>& pending) {
    const size_t before = h_.size();
    size_t splits = 0;
    for (size_t n = 0; n < before; ++n) splits += split_wanted_[n].load(std::memory_order_relaxed);
    h_.reserve(before + HR_CHILD_COUNT * splits);
    for (size_t n = 0; n < before; ++n) {
      if (split_wanted_[n].load(std::memory_order_relaxed)) h_.split(static_cast<int>(n));
    }
    first_new_.resize(h_.size(), 0);
    pushes_down_.resize(h_.size(), 0);
    expands_.resize(h_.size(), 0);
    listed_.resize(h_.size(), 0);
    std::vector<int> changed;
    const auto add = [&](int node) {
      if (!listed_[node]) changed.push_back(node);
      listed_[node] = 1;
    };
    for (int r : pending) {
      if (pushes_down_[r] || expands_[r]) add(r);
      if (pushes_down_[r]) {
        for (int c = 0; c < HR_CHILD_COUNT; ++c) add(h_.first_child[r] + c);
      }
    }
    for (int node : changed) listed_[node] = 0;
    return changed;
  }

  // Appends the link receiver <- sender with its form factor when light can pass (F > 0); its
  // visibility is tested later (test_root_visibility, test_visibility).
  void add_link(std::vector<HierarchyLink>& list, int receiver, int sender) const {
    const double f = evaluator_.form_factor(receiver, sender);
    if (f > 0.0) list.push_back({sender, 1.0f, f});
  }

  // Pass 3: new lists for the changed receivers, from the old ones (read only): the links kept,
  // then those to the children of split senders, then those the parent pushes down to this
  // child. The new ones start at first_new_.
  void relink(const std::vector<int>& changed) {
    std::vector<std::vector<HierarchyLink>> next(changed.size());
    std::vector<size_t> kept(changed.size());
    parallel_for(changed.size(), threads_, kLinkingChunk, [&](size_t begin, size_t end) {
      std::vector<int> decisions;
      for (size_t j = begin; j < end; ++j) {
        const int r = changed[j];
        const std::vector<HierarchyLink>& own = h_.links[r];
        std::vector<HierarchyLink>& out = next[j];
        out.reserve(own.size());
        const size_t first = first_new_[r];
        out.insert(out.end(), own.begin(), own.begin() + first);
        decisions.clear();
        for (size_t k = first; k < own.size(); ++k) {
          decisions.push_back(decision(r, own[k]));
          if (decisions.back() == HR_KEEP) out.push_back(own[k]);
        }
        kept[j] = out.size();
        for (size_t k = first; k < own.size(); ++k) {
          if (decisions[k - first] != HR_SPLIT_SENDER) continue;
          const int children = h_.first_child[own[k].sender];
          for (int c = 0; c < HR_CHILD_COUNT; ++c) add_link(out, r, children + c);
        }
        const int p = h_.parent[r];
        if (p >= 0 && pushes_down_[p]) {
          const std::vector<HierarchyLink>& inherited = h_.links[p];
          for (size_t k = first_new_[p]; k < inherited.size(); ++k) {
            if (decision(p, inherited[k]) == HR_SPLIT_RECEIVER) {
              add_link(out, r, inherited[k].sender);
            }
          }
        }
        release_slack(out);
      }
    });
    for (size_t j = 0; j < changed.size(); ++j) {
      h_.links[changed[j]].swap(next[j]);
      first_new_[changed[j]] = kept[j];
    }
  }

  // Rays for the roots' first links, which all join two roots. A pair's V is the same both ways
  // (LinkEvaluator::visibility) and most pairs of roots are linked both ways, so the link whose
  // receiver has the lower id casts the rays and the reverse link copies its V where it takes
  // as many rays. Returns the number of links.
  long long test_root_visibility() {
    const size_t root_count = static_cast<size_t>(h_.root_count);
    // What the reverse link needs of a cast, 8 bytes.
    struct Cast {
      int sender : 31;
      bool faint_rays : 1;
      float visibility;
    };
    // Per root, the casts of its links to higher roots, by sender.
    std::vector<std::vector<Cast>> upward(root_count);
    parallel_for(root_count, threads_, kLinkingChunk, [&](size_t begin, size_t end) {
      for (size_t r = begin; r < end; ++r) {
        const int receiver = static_cast<int>(r);
        for (HierarchyLink& link : h_.links[r]) {
          if (link.sender < receiver) continue;
          cast_visibility(receiver, link);
          upward[r].push_back({link.sender, link.faint_rays, link.visibility});
        }
        std::sort(upward[r].begin(), upward[r].end(),
                  [](const Cast& a, const Cast& b) { return a.sender < b.sender; });
      }
    });
    std::atomic<long long> added{0};
    parallel_for(root_count, threads_, kLinkingChunk, [&](size_t begin, size_t end) {
      long long found = 0;
      for (size_t r = begin; r < end; ++r) {
        const int receiver = static_cast<int>(r);
        for (HierarchyLink& link : h_.links[r]) {
          if (link.sender > receiver) continue;
          const std::vector<Cast>& reverse = upward[link.sender];
          const auto at =
              std::lower_bound(reverse.begin(), reverse.end(), receiver,
                               [](const Cast& entry, int id) { return entry.sender < id; });
          const bool shared = at != reverse.end() && at->sender == receiver &&
                              at->faint_rays == faint(receiver, link.sender, link.form_factor);
          if (shared) {
            link.visibility = at->visibility;
            link.faint_rays = at->faint_rays;
          } else {
            cast_visibility(receiver, link);
          }
        }
        found += static_cast<long long>(h_.links[r].size());
      }
      added += found;
    });
    return added;
  }

  // Pass 4: rays for the new links of the given receivers. Fully occluded links are kept for
  // their F (hr_link_normalization). A link that the next round refines whatever its V
  // (hr_refined_whatever_visibility) casts none: V = 1 stands in, and decides nothing. Returns
  // the number of new links.
  long long test_visibility(const std::vector<int>& receivers) {
    std::atomic<long long> added{0};
    parallel_for(receivers.size(), threads_, kLinkingChunk, [&](size_t begin, size_t end) {
      long long found = 0;
      for (size_t j = begin; j < end; ++j) {
        const int r = receivers[j];
        std::vector<HierarchyLink>& links = h_.links[r];
        for (size_t k = first_new_[r]; k < links.size(); ++k) {
          HierarchyLink& link = links[k];
          const int sender = link.sender;
          const bool refined = hr_refined_whatever_visibility(
              channel_sum(h_.radiosity[sender]), link.form_factor, h_.area[r], splittable(r),
              splittable(sender), link_thresholds_.eps, link_thresholds_.shadow_eps);
          if (refined) {
            link.visibility = 1.0f;
          } else {
            cast_visibility(r, link);
          }
        }
        found += static_cast<long long>(links.size() - first_new_[r]);
      }
      added += found;
    });
    return added;
  }

  Hierarchy& h_;
  const LinkEvaluator& evaluator_;
  ClusterLinks* clusters_;
  Thresholds limits_;
  // This iteration's thresholds (all 0 before the first refinement).
  LinkThresholds link_thresholds_;
  int samples_;
  int threads_;
  // Per node, for the current round: where the undecided links start, whether refined links
  // push down to the children or expand to a sender's children, whether the node is to split.
  std::vector<size_t> first_new_;
  std::vector<unsigned char> pushes_down_;
  std::vector<unsigned char> expands_;
  std::vector<unsigned char> listed_;
  std::unique_ptr<std::atomic<unsigned char>[]> split_wanted_;
  // The first node whose scene form factor is not set yet.
  size_t scene_form_factors_from_ = 0;
};

long long link_count(const Hierarchy& h, const ClusterLinks* clusters) {
  long long count = clusters ? clusters->link_count() : 0;
  for (const std::vector<HierarchyLink>& links : h.links) count += links.size();
  return count;
}

long long faint_link_count(const Hierarchy& h, const ClusterLinks* clusters) {
  long long count = clusters ? clusters->faint_link_count() : 0;
  for (const std::vector<HierarchyLink>& links : h.links) {
    for (const HierarchyLink& link : links) count += link.faint_rays;
  }
  return count;
}

long long leaf_count(const Hierarchy& h) {
  long long count = 0;
  for (int first : h.first_child) count += first < 0;
  return count;
}

}  // namespace

namespace {

// The scene's radiated power, sum A B over the channels: the roots', whose B the pull made the
// area-weighted means of their leaves' (in root order, as the device sums it).
double radiated_power(const Hierarchy& h) {
  double power = 0.0;
  for (int r = 0; r < h.root_count; ++r) power += h.area[r] * channel_sum(h.radiosity[r]);
  return power;
}

}  // namespace

// What outlives one solve: the hierarchy with its links, and what refines and links it.
struct HierarchicalCpuSolver::State {
  State(const Scene& scene, const PolygonBvh* bvh, const SolveSettings& solve_settings)
      : settings(solve_settings),
        h(scene),
        evaluator(scene, h, bvh, settings),
        tree(clustered(h, settings) ? std::make_unique<ClusterTree>(h) : nullptr),
        clusters(tree ? std::make_unique<ClusterLinks>(
                            h, *tree, evaluator, bvh, settings.form_factor.receiver_samples,
                            settings.visibility_rays, settings.hierarchical.faint_rays)
                      : nullptr),
        refiner(h, evaluator, clusters.get(), thresholds(), settings.form_factor.receiver_samples,
                settings.threads) {}

  static bool clustered(const Hierarchy& h, const SolveSettings& settings) {
    switch (settings.hierarchical.clustering) {
      case Clustering::on:
        return true;
      case Clustering::off:
        return false;
      case Clustering::automatic:
        break;
    }
    return h.root_count >= kClusterMinRoots;
  }

  Thresholds thresholds() const {
    double total_area = 0.0;
    for (int r = 0; r < h.root_count; ++r) total_area += h.area[r];
    const HierarchicalSettings& hs = settings.hierarchical;
    Thresholds t;
    t.eps = hs.eps;
    t.shadow_eps = hs.eps * hs.shadow_eps;
    t.min_area = hs.min_area * total_area;
    t.total_area = total_area;
    t.max_depth = hs.max_depth;
    return t;
  }

  SolveSettings settings;
  Hierarchy h;
  LinkEvaluator evaluator;
  std::unique_ptr<ClusterTree> tree;       // null: the roots are not clustered
  std::unique_ptr<ClusterLinks> clusters;  // with the tree
  Refiner refiner;
  long long initial_links = 0;
  double linking_s = 0.0;
  double setup_s = 0.0;  // the hierarchy's roots and their links, charged to the first solve
  bool solved = false;
  size_t nodes_solved = 0;  // the tree's nodes at the end of the last solve
  // Per root, whether it emitted when the cluster tree was built.
  std::vector<unsigned char> tree_emitters = root_emitters(h);

  static std::vector<unsigned char> root_emitters(const Hierarchy& h) {
    std::vector<unsigned char> emits(h.root_count);
    for (int r = 0; r < h.root_count; ++r) emits[r] = channel_sum(h.emission[r]) > 0.0;
    return emits;
  }
};

HierarchicalCpuSolver::HierarchicalCpuSolver(const Scene& scene, const PolygonBvh* bvh,
                                             const SolveSettings& settings)
    : bvh_(bvh) {
  start(scene, settings);
}

HierarchicalCpuSolver::~HierarchicalCpuSolver() = default;

void HierarchicalCpuSolver::start(const Scene& scene, const SolveSettings& settings) {
  const auto start = Clock::now();
  state_ = std::make_unique<State>(scene, bvh_, settings);
  const auto linking_start = Clock::now();
  state_->initial_links = state_->refiner.link_roots();
  state_->linking_s = seconds_since(linking_start);
  state_->setup_s = seconds_since(start);
}

namespace {

// Whether some root of `h` emits under `scene`'s materials that did not emit as `emitted` says.
bool new_emitters(const Hierarchy& h, const std::vector<unsigned char>& emitted,
                  const Scene& scene) {
  for (int r = 0; r < h.root_count; ++r) {
    if (!emitted[r] && scene.material_of(scene.polygons[h.surface[r]]).emits()) return true;
  }
  return false;
}

}  // namespace

void HierarchicalCpuSolver::set_materials(const Scene& scene) {
  // The cluster tree keeps the roots that emit apart from those beside them (ClusterTree): where a
  // root emits now that did not when it was built, it, the links to its clusters and the
  // hierarchy start again. A root that no longer emits harms no cluster.
  if (state_->tree && new_emitters(state_->h, state_->tree_emitters, scene)) {
    const SolveSettings settings = state_->settings;
    start(scene, settings);
    return;
  }
  Hierarchy& h = state_->h;
  for (size_t n = 0; n < h.size(); ++n) {
    const Material& material = scene.material_of(scene.polygons[h.surface[n]]);
    h.reflectance[n] = material.reflectance;
    h.emission[n] = material.emission;
  }
}

void HierarchicalCpuSolver::set_progress_step(std::function<void(long long, double)> step) {
  state_->settings.progress_step = std::move(step);
}

HierarchicalResult HierarchicalCpuSolver::solve(LeafMesh leaves) {
  const auto start = Clock::now();
  State& s = *state_;
  Hierarchy& h = s.h;
  const SolveSettings& settings = s.settings;
  HierarchicalResult result;
  Solution& solution = result.solution;
  HierarchyStats& stats = result.stats;
  stats.initial_links = s.initial_links;
  if (!s.solved) solution.timings_s["initial_linking"] = s.linking_s;
  const double emitted_power = h.emitted_power();
  // Where nothing emits, B = 0: the change of B, relative to the emitted power, cannot say so.
  if (emitted_power == 0.0) {
    std::fill(h.radiosity.begin(), h.radiosity.end(), glm::dvec3(0.0));
    std::fill(h.sent.begin(), h.sent.end(), glm::dvec3(0.0));
    solution.converged = true;
  }

  const int max_iterations =
      iteration_cap(settings, kDefaultMaxHierarchicalIterations, max_reflectance(h.reflectance));
  // A solve after a change of E or rho refines only from a settled B: the oracle's thresholds
  // are fractions of the radiated power, so a B on its way (the emitters' ahead of the rest)
  // would split links that neither the old nor the new solution asks for, and twice the light
  // would not give twice the B.
  bool refining = !s.solved;
  int links_changed_at = 0;
  while (!solution.converged && solution.iterations < max_iterations) {
    IterationStats iteration;
    if (refining) s.refiner.refine(radiated_power(h), iteration);
    // A gather before any refinement (a first solve of a scene without light) needs them too.
    s.refiner.set_pending_scene_form_factors();
    const auto gather_start = Clock::now();
    if (s.clusters) s.clusters->pull_senders(settings.threads);
    gather(h, settings.threads, s.clusters.get());
    iteration.gather_s = seconds_since(gather_start);
    const auto push_pull_start = Clock::now();
    iteration.links = link_count(h, s.clusters.get());
    if (restarts_column_balance(iteration.links_added, iteration.links)) {
      links_changed_at = solution.iterations;
    }
    const bool balance = solution.iterations < links_changed_at + kColumnBalanceIterations;
    if (balance) sum_columns(h, settings.threads, s.clusters.get());
    const PushPullSums sums = push_pull(h, balance);
    add_ambient_step(h, sums);
    iteration.push_pull_s = seconds_since(push_pull_start);

    iteration.residual = sums.change / emitted_power;
    iteration.leaves = leaf_count(h);
    stats.iterations.push_back(iteration);
    ++solution.iterations;
    solution.residual = iteration.residual;
    report_progress(settings, "hierarchical", "iteration", solution.iterations, "residual",
                    solution.residual);
    if (settings.on_iteration) settings.on_iteration(leaf_mesh(h), leaf_radiosity(h));
    const bool settled = solution.residual <= settings.tolerance;
    solution.converged = settled && refining;
    refining = refining || settled;
  }

  sum_phase_timings(stats.iterations, solution.timings_s);
  stats.nodes = static_cast<long long>(h.size());
  stats.leaves = leaf_count(h);
  stats.depth = h.level.empty() ? 0 : *std::max_element(h.level.begin(), h.level.end());
  solution.links = link_count(h, s.clusters.get());
  stats.clusters = s.tree ? static_cast<long long>(s.tree->size()) : 0;
  stats.cluster_links = s.clusters ? s.clusters->link_count() : 0;
  stats.cluster_pair_links = s.clusters ? s.clusters->pair_link_count() : 0;
  stats.faint_links = faint_link_count(h, s.clusters.get());
  // Said among the skips (a run that computes everything lists none), though every pair of roots
  // linked is the exact side of the choice.
  if (!s.tree && settings.hierarchical.clustering == Clustering::automatic &&
      settings.skip_unneeded_effects) {
    solution.skipped.push_back(
        {"clustering", std::to_string(h.root_count) + " root polygons, fewer than " +
                           std::to_string(kClusterMinRoots) + ": every pair of roots linked"});
  }
  if (leaves == LeafMesh::every_solve || h.size() != s.nodes_solved) result.leaves = leaf_mesh(h);
  s.nodes_solved = h.size();
  solution.radiosity = leaf_radiosity(h);
  result.links_of_leaf = links_of_leaf(h, settings.hierarchical.links_of);
  if (const std::optional<SkippedEffect> culled = unoccluded_pairs(
          s.evaluator.unoccluded_links(), s.evaluator.links_tested(), "link visibility tests")) {
    solution.skipped.push_back(*culled);
  }
  solution.timings_s["solve"] = seconds_since(start) + (s.solved ? 0.0 : s.setup_s);
  s.solved = true;
  return result;
}

HierarchicalResult solve_hierarchical_cpu(const Scene& scene, const PolygonBvh* bvh,
                                          const SolveSettings& settings) {
  return HierarchicalCpuSolver(scene, bvh, settings).solve(LeafMesh::every_solve);
}

}  // namespace radiosity
