// Hierarchical radiosity on the CPU (HSA91 with visibility): initial linking, then refine with
// the BF oracle, gather and push/pull until B settles.
#include "solve/cpu/hierarchical.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <limits>
#include <memory>

#include "mesh/hierarchy_geometry.h"
#include "mesh/polygon_geometry.h"
#include "solve/ambient_correction.h"
#include "solve/cpu/parallel_for.h"
#include "solve/hierarchical_link.h"
#include "solve/hierarchy_memory.h"
#include "solve/progress.h"
#include "visibility/sampling.h"

namespace radiosity {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Nodes per chunk that parallel_for hands out: few where a node may make many links (form
// factors, rays), many where a node's work is a short loop.
constexpr size_t kLinkingChunk = 8;
constexpr size_t kLoopChunk = 256;

// Occluder tests are widened by this fraction of the scene's bounding-box diagonal: a polygon
// that comes this close to the region between two nodes is tested with rays. Far above
// rounding, and above the slack by which the BVH grows polygons past their edges.
constexpr double kShaftSlackFraction = 1e-6;

// The BVH's traversal stack bound (median splits keep its depth below 64).
constexpr int kBoxQueryStackSize = 64;

// Rays of a link are tested against its culled candidate occluders when they are at most this
// many, and through the whole BVH otherwise.
constexpr int kMaxBlockers = 32;

double channel_sum(const glm::dvec3& v) { return v.x + v.y + v.z; }

struct Box {
  glm::dvec3 lower{std::numeric_limits<double>::infinity()};
  glm::dvec3 upper{-std::numeric_limits<double>::infinity()};
  void include(const glm::dvec3& p) {
    lower = glm::min(lower, p);
    upper = glm::max(upper, p);
  }
  bool overlaps(const glm::dvec3& other_lower, const glm::dvec3& other_upper) const {
    return lower.x <= other_upper.x && other_lower.x <= upper.x && lower.y <= other_upper.y &&
           other_lower.y <= upper.y && lower.z <= other_upper.z && other_lower.z <= upper.z;
  }
};

// A polygon as a possible occluder: its bounding box and its plane, thick enough to hold a
// warped polygon's vertices.
struct Occluder {
  Box box;
  glm::dvec3 normal{0.0};
  double offset = 0.0;  // dot(normal, x) on the plane
  double thickness = 0.0;
};

// Form factors and visibility of links between the nodes of one hierarchy.
class LinkEvaluator {
 public:
  LinkEvaluator(const Scene& scene, const Hierarchy& hierarchy, const PolygonBvh* bvh,
                const SolveSettings& settings)
      : h_(hierarchy),
        bvh_(bvh),
        kind_(static_cast<int>(settings.form_factor.kind)),
        samples_(settings.form_factor.receiver_samples),
        rays_(settings.visibility_rays) {
    Box scene_box;
    for (const Polygon& p : scene.polygons) {
      for (const glm::dvec3& v : p.vertices) scene_box.include(v);
    }
    const double slack = kShaftSlackFraction * glm::length(scene_box.upper - scene_box.lower);
    for (const Polygon& p : scene.polygons) {
      Occluder o;
      o.normal = polygon_normal(p.vertices);
      o.offset = glm::dot(o.normal, polygon_centroid(p.vertices));
      for (const glm::dvec3& v : p.vertices) {
        o.box.include(v);
        o.thickness = std::max(o.thickness, std::abs(glm::dot(o.normal, v) - o.offset));
      }
      o.box.lower -= slack;
      o.box.upper += slack;
      o.thickness += slack;
      occluders_.push_back(o);
    }
    slack_ = slack;
  }

  // F from receiver to sender, unoccluded (hr_link_form_factor).
  double form_factor(int receiver, int sender) const {
    return hr_link_form_factor(h_.corners[receiver].data(), h_.corner_count[receiver],
                               h_.normal[receiver], h_.centroid[receiver], h_.area[receiver],
                               h_.corners[sender].data(), h_.corner_count[sender],
                               h_.normal[sender], h_.centroid[sender], h_.area[sender], kind_,
                               samples_);
  }

  // The unblocked fraction of the rays between stratified points of nodes a and b that count
  // (hr_ray_counts; all of them when none does), the same for (a, b) and (b, a): side 0 of the
  // pair is the lower id, the seed the unordered pair of ids. With `until_seen`, only whether
  // any light passes: 1 at the first unblocked ray that counts, else the fraction.
  float visibility(int a, int b, bool until_seen) const {
    if (!bvh_) return 1.0f;
    const int low = std::min(a, b);
    const int high = std::max(a, b);
    std::array<int, kMaxBlockers> blockers;
    const int count = possible_blockers(low, high, blockers);
    if (count == 0) return 1.0f;
    const double tolerance =
        hr_plane_tolerance(h_.centroid[low], h_.area[low], h_.centroid[high], h_.area[high]);
    const vs_u64 seed = vs_pair_seed(static_cast<vs_u32>(low), static_cast<vs_u32>(high));
    const vs_u32 n = static_cast<vs_u32>(rays_);
    int unblocked = 0, counted = 0, unblocked_counted = 0;
    const vs_rooks rooks_low = vs_rook_pattern(seed, 0, n);
    const vs_rooks rooks_high = vs_rook_pattern(seed, 1, n);
    for (vs_u32 k = 0; k < n; ++k) {
      float u_low, v_low, u_high, v_high;
      vs_sample_uv_with(seed, 0, rooks_low, k, n, &u_low, &v_low);
      vs_sample_uv_with(seed, 1, rooks_high, k, n, &u_high, &v_high);
      const glm::dvec3 from =
          ff_point_on(h_.corners[low].data(), h_.corner_count[low], u_low, v_low);
      const glm::dvec3 to =
          ff_point_on(h_.corners[high].data(), h_.corner_count[high], u_high, v_high);
      const bool open = !blocked(from, to, low, high, blockers, count);
      unblocked += open;
      if (hr_ray_counts(from, h_.normal[low], h_.centroid[low], to, h_.normal[high],
                        h_.centroid[high], tolerance)) {
        if (open && until_seen) return 1.0f;
        ++counted;
        unblocked_counted += open;
      }
    }
    return counted > 0 ? static_cast<float>(unblocked_counted) / static_cast<float>(counted)
                       : static_cast<float>(unblocked) / static_cast<float>(rays_);
  }

 private:
  // Whether the segment crosses a polygon other than those of nodes a and b, given the
  // `count` candidates of possible_blockers (which it reorders).
  bool blocked(const glm::dvec3& from, const glm::dvec3& to, int a, int b,
               std::array<int, kMaxBlockers>& candidates, int count) const {
    if (count > kMaxBlockers) return bvh_->occluded(from, to, h_.surface[a], h_.surface[b]);
    const int hit = bvh_->first_blocker(from, to, candidates.data(), count);
    if (hit < 0) return false;
    // Neighbouring rays tend to hit the same polygon: it goes first.
    std::swap(candidates[0], candidates[hit]);
    return true;
  }

  // Lists in `out` the polygons other than the two nodes' own that may cross a segment between
  // them, and returns their number (above kMaxBlockers: too many to list, test them all). Such
  // a segment lies in the convex hull of the nodes' corners, so a polygon cannot cross it when
  // it misses the hull's bounding box or when its plane has every corner on one side. Exact in
  // that direction: rays find nothing in the polygons left out.
  int possible_blockers(int a, int b, std::array<int, kMaxBlockers>& out) const {
    std::array<glm::dvec3, 8> points;
    int count = 0;
    Box box;
    for (int node : {a, b}) {
      for (int k = 0; k < h_.corner_count[node]; ++k) {
        points[count++] = h_.corners[node][k];
        box.include(h_.corners[node][k]);
      }
    }
    const auto separates = [&](const Occluder& o) {
      int above = 0, below = 0;
      for (int k = 0; k < count; ++k) {
        const double height = glm::dot(o.normal, points[k]) - o.offset;
        above += height > o.thickness;
        below += height < -o.thickness;
      }
      return above == count || below == count;
    };
    const int skip_a = h_.surface[a];
    const int skip_b = h_.surface[b];
    const std::vector<BvhNode>& nodes = bvh_->nodes();
    const std::vector<int>& order = bvh_->primitive_order();
    int found = 0;
    std::array<int, kBoxQueryStackSize> stack;
    int depth = 0;
    if (!nodes.empty()) stack[depth++] = 0;
    while (depth > 0) {
      const int index = stack[--depth];
      const BvhNode& node = nodes[index];
      if (!box.overlaps(node.lower - slack_, node.upper + slack_)) continue;
      if (node.count == 0) {
        stack[depth++] = node.first;
        stack[depth++] = index + 1;
        continue;
      }
      for (int i = node.first; i < node.first + node.count; ++i) {
        const int p = order[i];
        if (p == skip_a || p == skip_b) continue;
        const Occluder& o = occluders_[p];
        if (!box.overlaps(o.box.lower, o.box.upper) || separates(o)) continue;
        if (found == kMaxBlockers) return kMaxBlockers + 1;
        out[found++] = p;
      }
    }
    return found;
  }

  const Hierarchy& h_;
  const PolygonBvh* bvh_;
  int kind_;
  int samples_;
  int rays_;
  std::vector<Occluder> occluders_;
  double slack_ = 0.0;
};

// The refinement thresholds: the power thresholds as fractions of the radiated power, the
// area in the scene's units.
struct Thresholds {
  double eps = 0.0;         // power B_s F A_r above which a link is refined
  double shadow_eps = 0.0;  // the same for a partly occluded link
  double min_area = 0.0;
  int max_depth = 0;
};

// Refinement and linking. Every pass runs over receivers in parallel and writes only the lists
// of its own receivers, and new nodes are numbered in a serial pass in id order, so the
// hierarchy and its links are the same whatever the threads do.
class Refiner {
 public:
  Refiner(Hierarchy& hierarchy, const LinkEvaluator& evaluator, const Thresholds& thresholds,
          int receiver_samples, int threads)
      : h_(hierarchy),
        evaluator_(evaluator),
        limits_(thresholds),
        samples_(receiver_samples),
        threads_(threads) {}

  // Links every pair of roots that can exchange light (F > 0). Returns the number of links.
  long long link_roots() {
    std::vector<int> roots(h_.root_count);
    for (int r = 0; r < h_.root_count; ++r) roots[r] = r;
    first_new_.assign(h_.size(), 0);
    parallel_for(roots.size(), threads_, kLinkingChunk, [&](size_t begin, size_t end) {
      for (size_t r = begin; r < end; ++r) {
        for (int s = 0; s < h_.root_count; ++s) {
          if (s != static_cast<int>(r)) add_link(h_.links[r], static_cast<int>(r), s);
        }
      }
    });
    return test_visibility(roots, false);
  }

  // Refines against the current B until no link wants it: each round decides the links not yet
  // decided (all of them in the first round, then the ones the round before made), splits the
  // nodes they ask for and replaces each refined link by the four links of the split side. The
  // power thresholds are the fractions of `radiated_power`, the scene's sum of A B.
  void refine(double radiated_power, IterationStats& stats) {
    const auto refine_start = Clock::now();
    const double power = hr_threshold_power(radiated_power);
    eps_ = limits_.eps * power;
    shadow_eps_ = limits_.shadow_eps * power;
    std::vector<int> pending;
    for (size_t n = 0; n < h_.size(); ++n) {
      if (!h_.links[n].empty()) pending.push_back(static_cast<int>(n));
    }
    first_new_.assign(h_.size(), 0);
    pushes_down_.assign(h_.size(), 0);
    expands_.assign(h_.size(), 0);
    const size_t first_new_node = h_.size();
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
      stats.links_added += test_visibility(changed, true);
      stats.visibility_s += seconds_since(visibility_start);
      for (int node : pending) pushes_down_[node] = expands_[node] = 0;
      pending = changed;
    }
    // Once the rounds are done: a node split in the round after the one that made it never
    // needs its own.
    const auto form_factor_start = Clock::now();
    set_scene_form_factors(h_, first_new_node, samples_, threads_);
    stats.form_factors_s += seconds_since(form_factor_start);
    stats.refine_s = seconds_since(refine_start) - stats.form_factors_s - stats.visibility_s;
  }

 private:
  bool splittable(int node) const {
    return !h_.is_leaf(node) ||
           hr_may_split(h_.level[node], h_.area[node], limits_.max_depth, limits_.min_area);
  }

  int decision(int receiver, const HierarchyLink& link) const {
    const int sender = link.sender;
    return hr_refine(channel_sum(h_.radiosity[sender]), channel_sum(h_.emission[sender]) > 0.0,
                     link.form_factor, link.visibility, h_.area[receiver], h_.area[sender],
                     splittable(receiver), splittable(sender), eps_, shadow_eps_);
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
  // visibility is tested later, by test_visibility.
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
        if (p < 0 || !pushes_down_[p]) continue;
        const std::vector<HierarchyLink>& inherited = h_.links[p];
        for (size_t k = first_new_[p]; k < inherited.size(); ++k) {
          if (decision(p, inherited[k]) == HR_SPLIT_RECEIVER) add_link(out, r, inherited[k].sender);
        }
      }
    });
    for (size_t j = 0; j < changed.size(); ++j) {
      h_.links[changed[j]].swap(next[j]);
      first_new_[changed[j]] = kept[j];
    }
  }

  // Pass 4: rays for the new links of the given receivers. Fully occluded links are kept for
  // their F (hr_link_normalization), refined by their receivers alone (hr_refine). A link that the next round
  // refines unless it is fully occluded (hr_refined_unless_occluded) is traced only until one
  // ray passes: its V decides nothing else. Not so for the roots' links, decided later with
  // thresholds not yet known. Returns the number of new links.
  long long test_visibility(const std::vector<int>& receivers, bool in_refine_round) {
    std::atomic<long long> added{0};
    parallel_for(receivers.size(), threads_, kLinkingChunk, [&](size_t begin, size_t end) {
      long long found = 0;
      for (size_t j = begin; j < end; ++j) {
        const int r = receivers[j];
        std::vector<HierarchyLink>& links = h_.links[r];
        for (size_t k = first_new_[r]; k < links.size(); ++k) {
          HierarchyLink& link = links[k];
          const int sender = link.sender;
          const bool until_seen = in_refine_round && hr_refined_unless_occluded(
              channel_sum(h_.radiosity[sender]), link.form_factor, h_.area[r], splittable(r),
              splittable(sender), eps_, shadow_eps_);
          link.visibility = evaluator_.visibility(r, sender, until_seen);
        }
        found += static_cast<long long>(links.size() - first_new_[r]);
      }
      added += found;
    });
    return added;
  }

  Hierarchy& h_;
  const LinkEvaluator& evaluator_;
  Thresholds limits_;
  // This iteration's power thresholds in the scene's units.
  double eps_ = 0.0, shadow_eps_ = 0.0;
  int samples_;
  int threads_;
  // Per node, for the current round: where the undecided links start, whether refined links
  // push down to the children or expand to a sender's children, whether the node is to split.
  std::vector<size_t> first_new_;
  std::vector<unsigned char> pushes_down_;
  std::vector<unsigned char> expands_;
  std::vector<unsigned char> listed_;
  std::unique_ptr<std::atomic<unsigned char>[]> split_wanted_;
};

long long link_count(const Hierarchy& h) {
  long long count = 0;
  for (const std::vector<HierarchyLink>& links : h.links) count += links.size();
  return count;
}

long long leaf_count(const Hierarchy& h) {
  long long count = 0;
  for (int first : h.first_child) count += first < 0;
  return count;
}

}  // namespace

void gather(Hierarchy& h, int threads) {
  parallel_for(h.size(), threads, kLoopChunk, [&](size_t begin, size_t end) {
    for (size_t r = begin; r < end; ++r) {
      glm::dvec3 sum(0.0);
      double linked = 0.0, linked_visible = 0.0;
      for (const HierarchyLink& link : h.links[r]) {
        // The sender's links are seen through its column scale: it sends t B, and the rows add
        // up F t.
        const double f = link.form_factor * h.sent_scale[link.sender];
        const double visible = link.form_factor * link.visibility;
        sum += visible * h.sent[link.sender];
        linked += f;
        linked_visible += f * link.visibility;
      }
      h.gathered[r] = h.reflectance[r] * sum;
      h.linked_form_factor[r] = linked;
      h.linked_visible_form_factor[r] = linked_visible;
    }
  });
}

PushPullSums push_pull(Hierarchy& h, bool balance_columns) {
  // Push: parents come before their children, so one pass in id order accumulates down what
  // each node inherits: Bg and the links' form factors of its ancestors (kept apart from its
  // own for the rows' normalization), and the column sums of its ancestors and itself.
  std::vector<glm::dvec3> inherited(h.size(), glm::dvec3(0.0));
  std::vector<double> inherited_form_factor(h.size(), 0.0);
  std::vector<double> inherited_visible_form_factor(h.size(), 0.0);
  std::vector<double> column(h.size(), 0.0);
  for (size_t n = 0; n < h.size(); ++n) {
    const int p = h.parent[n];
    column[n] = h.column_sum[n];
    if (p < 0) continue;
    inherited[n] = inherited[p] + h.gathered[p];
    inherited_form_factor[n] = inherited_form_factor[p] + h.linked_form_factor[p];
    inherited_visible_form_factor[n] =
        inherited_visible_form_factor[p] + h.linked_visible_form_factor[p];
    column[n] += column[p];
  }
  // Pull: children come after their parents, so one pass in reverse order averages up.
  PushPullSums sums;
  for (size_t i = h.size(); i-- > 0;) {
    const int first = h.first_child[i];
    if (first < 0) {
      const double scale = hr_link_normalization(h.scene_form_factor[i], h.linked_form_factor[i],
                                                 inherited_form_factor[i]);
      const glm::dvec3 b = h.emission[i] + h.gathered[i] + scale * inherited[i];
      const glm::dvec3 step = b - h.radiosity[i];
      h.ambient_gain[i] = h.reflectance[i] * (h.linked_visible_form_factor[i] +
                                              scale * inherited_visible_form_factor[i]);
      sums.change += h.area[i] * channel_sum(glm::abs(step));
      sums.step_power += h.area[i] * step;
      sums.escape += h.area[i] * (1.0 - h.ambient_gain[i]);
      sums.area += h.area[i];
      h.radiosity[i] = b;
      h.row_scale[i] = scale;
      const double t =
          balance_columns
              ? hr_column_step(h.sent_scale[i],
                               hr_column_normalization(h.scene_form_factor[i], column[i]))
              : h.sent_scale[i];
      h.sent_scale[i] = t;
      h.sent[i] = t * b;
      h.sent_gain[i] = t * h.ambient_gain[i];
      continue;
    }
    glm::dvec3 power(0.0), gain(0.0), sent(0.0), sent_gain(0.0);
    double area = 0.0, row_scale = 0.0, sent_scale = 0.0;
    for (int c = first; c < first + HR_CHILD_COUNT; ++c) {
      const double a = h.area[c];
      power += a * h.radiosity[c];
      gain += a * h.ambient_gain[c];
      sent += a * h.sent[c];
      sent_gain += a * h.sent_gain[c];
      row_scale += a * h.row_scale[c];
      sent_scale += a * h.sent_scale[c];
      area += a;
    }
    h.radiosity[i] = power / area;
    h.ambient_gain[i] = gain / area;
    h.sent[i] = sent / area;
    h.sent_gain[i] = sent_gain / area;
    h.row_scale[i] = row_scale / area;
    h.sent_scale[i] = sent_scale / area;
  }
  return sums;
}

glm::dvec3 add_ambient_step(Hierarchy& h, const PushPullSums& sums) {
  glm::dvec3 scale;
  for (int c = 0; c < 3; ++c) scale[c] = ambient_scale(sums.step_power[c], sums.escape[c], sums.area);
  for (size_t n = 0; n < h.size(); ++n) {
    h.radiosity[n] += scale * h.ambient_gain[n];
    h.sent[n] += scale * h.sent_gain[n];
  }
  return scale;
}

void sum_columns(Hierarchy& h) {
  std::fill(h.column_sum.begin(), h.column_sum.end(), 0.0);
  // Serial: many receivers add to one sender (the device sums in fixed point, in any order). The
  // row scales are the last push/pull's.
  for (size_t a = 0; a < h.size(); ++a) {
    // A leaf's own links are not scaled; a node's links reach its leaves at their row scales.
    const double weight = h.area[a] * (h.is_leaf(static_cast<int>(a)) ? 1.0 : h.row_scale[a]);
    for (const HierarchyLink& link : h.links[a]) {
      h.column_sum[link.sender] += weight * link.form_factor / h.area[link.sender];
    }
  }
}

void set_scene_form_factors(Hierarchy& h, size_t first, int receiver_samples, int threads) {
  const size_t count = h.size() - first;
  parallel_for(count, threads, kLoopChunk, [&](size_t begin, size_t end) {
    for (size_t n = first + begin; n < first + end; ++n) {
      if (!h.is_leaf(static_cast<int>(n))) continue;
      double total = 0.0;
      for (int root = 0; root < h.root_count; ++root) {
        total += ff_element_to_element(h.corners[n].data(), h.corner_count[n], h.normal[n],
                                       h.centroid[n], h.corners[root].data(),
                                       h.corner_count[root], h.normal[root], h.centroid[root],
                                       h.area[root], FF_KIND_ANALYTIC, receiver_samples);
      }
      h.scene_form_factor[n] = total;
    }
  });
}

std::vector<LinkSegment> links_of_leaf(const Hierarchy& h, int leaf) {
  std::vector<LinkSegment> segments;
  int node = -1;
  for (int n = 0, leaves = 0; n < static_cast<int>(h.size()) && node < 0; ++n) {
    if (h.is_leaf(n) && leaves++ == leaf) node = n;
  }
  for (; node >= 0; node = h.parent[node]) {
    for (const HierarchyLink& link : h.links[node]) {
      segments.push_back({h.centroid[node], h.centroid[link.sender], link.visibility});
    }
  }
  return segments;
}

namespace {

// The scene's radiated power, sum A B over the channels: the roots', whose B the pull made the
// area-weighted means of their leaves' (in root order, as the device sums it).
double radiated_power(const Hierarchy& h) {
  double power = 0.0;
  for (int r = 0; r < h.root_count; ++r) power += h.area[r] * channel_sum(h.radiosity[r]);
  return power;
}

}  // namespace

HierarchicalResult solve_hierarchical_cpu(const Scene& scene, const PolygonBvh* bvh,
                                          const SolveSettings& settings) {
  const auto start = Clock::now();
  Hierarchy h(scene);
  double emitted_power = 0.0, total_area = 0.0;
  for (int r = 0; r < h.root_count; ++r) {
    emitted_power += h.area[r] * channel_sum(h.emission[r]);
    total_area += h.area[r];
  }
  const HierarchicalSettings& hs = settings.hierarchical;
  Thresholds thresholds;
  thresholds.eps = hs.eps;
  thresholds.shadow_eps = hs.eps * hs.shadow_eps;
  thresholds.min_area = hs.min_area * total_area;
  thresholds.max_depth = hs.max_depth;

  const LinkEvaluator evaluator(scene, h, bvh, settings);
  Refiner refiner(h, evaluator, thresholds, settings.form_factor.receiver_samples,
                  settings.threads);
  HierarchicalResult result;
  Solution& solution = result.solution;
  HierarchyStats& stats = result.stats;
  const auto linking_start = Clock::now();
  set_scene_form_factors(h, 0, settings.form_factor.receiver_samples, settings.threads);
  stats.initial_links = refiner.link_roots();
  solution.timings_s["initial_linking"] = seconds_since(linking_start);

  const int max_iterations =
      iteration_cap(settings, kDefaultMaxHierarchicalIterations, max_reflectance(h.reflectance));
  int links_changed_at = 0;
  while (solution.iterations < max_iterations) {
    IterationStats iteration;
    refiner.refine(radiated_power(h), iteration);
    const auto gather_start = Clock::now();
    gather(h, settings.threads);
    iteration.gather_s = seconds_since(gather_start);
    const auto push_pull_start = Clock::now();
    if (iteration.links_added > 0) links_changed_at = solution.iterations;
    const bool balance = solution.iterations < links_changed_at + kColumnBalanceIterations;
    if (balance) sum_columns(h);
    const PushPullSums sums = push_pull(h, balance);
    add_ambient_step(h, sums);
    iteration.push_pull_s = seconds_since(push_pull_start);

    iteration.residual = emitted_power > 0.0 ? sums.change / emitted_power : 0.0;
    iteration.links = link_count(h);
    iteration.leaves = leaf_count(h);
    stats.iterations.push_back(iteration);
    ++solution.iterations;
    solution.residual = iteration.residual;
    report_progress(settings, "hierarchical", "iteration", solution.iterations, "residual",
                    solution.residual);
    if (settings.on_iteration) settings.on_iteration(leaf_mesh(h), leaf_radiosity(h));
    if (solution.residual <= settings.tolerance) {
      solution.converged = true;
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
  stats.nodes = static_cast<long long>(h.size());
  stats.leaves = leaf_count(h);
  stats.depth = h.level.empty() ? 0 : *std::max_element(h.level.begin(), h.level.end());
  solution.links = link_count(h);
  result.leaves = leaf_mesh(h);
  solution.radiosity = leaf_radiosity(h);
  result.links_of_leaf = links_of_leaf(h, hs.links_of);
  solution.timings_s["solve"] = seconds_since(start);
  return result;
}

}  // namespace radiosity
