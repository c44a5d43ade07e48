// Links from root polygons to distant clusters of roots, for the CPU hierarchical solver.
#include "solve/cpu/cluster_links.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <utility>

#include "shared/hierarchical_link.h"
#include "shared/sampling.h"
#include "util/fixed_point_sums.h"
#include "util/numbers.h"
#include "util/parallel_for.h"
#include "util/vector_slack.h"

namespace radiosity {

namespace {

// Set in the seed of a root-to-cluster pair, so that its rays differ from those of the root pair
// with the same two numbers.
constexpr vs_u64 kClusterSeedMark = 0x5bd1e9955bd1e995UL;

// The same for a pair of clusters.
constexpr vs_u64 kClusterPairSeedMark = 0x2545f4914f6cdd1dUL;

// The visibility of a cluster link whose rays are not cast yet.
constexpr float kUntested = -1.0f;

// Clusters (or roots) per chunk that parallel_for hands out: each casts the rays of a few links.
constexpr size_t kClustersPerChunk = 16;

// The member of `cluster` at `fraction` (in [0, 1)) of its members' areas laid end to end.
int member_at(const ClusterTree& tree, int cluster, double fraction) {
  const int first = tree.first_member[cluster];
  const int last = first + tree.member_count[cluster];
  const double area_first = tree.area_before[first];
  const double pick = area_first + (tree.area_before[last] - area_first) * fraction;
  const auto at =
      std::upper_bound(tree.area_before.begin() + first + 1, tree.area_before.begin() + last, pick);
  return tree.members[at - tree.area_before.begin() - 1];
}

// The farthest of the cluster's cubature points (cl_cubature_point) and corners from its
// centroid: points of a spread out cluster may lie beyond its radius.
double cubature_reach(const ClusterShape& shape) {
  double reach = shape.radius;
  for (const glm::dvec3& spread : shape.spread) reach = std::max(reach, glm::length(spread));
  return reach;
}

// The least angle (radians) from the receiver's cone axis of a direction from one of its points
// (or cubature points) to one of the sender's: G (cl_cluster_to_cluster) combines such
// directions with positive weights, so it lies at least that far off the axis too.
double nearest_off_axis(const ClusterShape& receiver, const ClusterShape& sender) {
  const glm::dvec3 between = sender.centroid - receiver.centroid;
  const double distance = glm::length(between);
  const double reach = cubature_reach(receiver) + cubature_reach(sender);
  if (!(reach < distance)) return 0.0;  // the points may come round the line between the centres
  const double off_axis =
      std::acos(std::clamp(glm::dot(receiver.cone_axis, between) / distance, -1.0, 1.0));
  return std::max(off_axis - std::asin(reach / distance), 0.0);
}

}  // namespace

ClusterLinks::ClusterLinks(const Hierarchy& h, const ClusterTree& tree,
                           const LinkEvaluator& evaluator, const PolygonBvh* bvh,
                           int receiver_samples, int rays, int faint_rays)
    : h_(h),
      tree_(tree),
      evaluator_(evaluator),
      bvh_(bvh),
      samples_(receiver_samples),
      rays_(rays),
      faint_rays_(std::min(faint_rays, rays)),
      links_(h.root_count),
      sent_(tree.size()),
      sent_scale_(tree.size()),
      radiosity_(tree.size()),
      emits_(tree.size()),
      row_weight_(tree.size()),
      received_(tree.size()) {
  pair_links_.resize(tree.size());
  pending_.resize(tree.size());
  parent_.assign(tree.size(), -1);
  std::vector<int> depth(tree.size(), 0);
  leaf_cluster_.assign(static_cast<size_t>(h.root_count), -1);
  for (size_t i = 0; i < tree.size(); ++i) {
    const int c = static_cast<int>(i);
    if (levels_.size() <= static_cast<size_t>(depth[c])) levels_.emplace_back();
    levels_[depth[c]].push_back(c);
    if (tree.is_leaf(c)) {
      const int first = tree.first_member[c];
      for (int k = first; k < first + tree.member_count[c]; ++k) leaf_cluster_[tree.members[k]] = c;
      continue;
    }
    for (int child : {tree.first_child(c), tree.second_child[c]}) {
      parent_[child] = c;
      depth[child] = depth[c] + 1;
    }
  }
  pull_senders(1);
}

double ClusterLinks::form_factor(int node, int cluster) const {
  return node_to_cluster_form_factor(h_, node, tree_.shape[cluster], samples_);
}

bool ClusterLinks::faint(int r, const HierarchyLink& link, const LinkThresholds& t) const {
  return faint_rays_ < rays_ && hr_faint_link(radiosity_[link.sender], link.form_factor, h_.area[r],
                                              t.eps, t.shadow_eps, t.mean_radiosity);
}

template <class RayEnds>
float ClusterLinks::unblocked_kernel_fraction(vs_u64 seed, vs_u32 n, RayEnds ends) const {
  const vs_rooks rooks[2] = {vs_rook_pattern(seed, 0, n), vs_rook_pattern(seed, 1, n)};
  // Each ray weighed by the point kernel between its ends, cos_r cos_s / d^2: the members are
  // drawn by area, and V is the fraction of the cluster's F, not of its area, that arrives.
  double weight = 0.0, unblocked = 0.0;
  int last_blocker = -1;  // tried first by the next ray
  for (vs_u32 k = 0; k < n; ++k) {
    float u_r, v_r, u_s, v_s;
    vs_sample_pair(seed, rooks, k, n, &u_r, &v_r, &u_s, &v_s);
    const auto [r, s] = ends(k);
    const glm::dvec3 from = ff_point_on(h_.corners[r].data(), h_.corner_count[r], u_r, v_r);
    const glm::dvec3 to = ff_point_on(h_.corners[s].data(), h_.corner_count[s], u_s, v_s);
    double r2;
    const double kernel =
        ff_cosines_times_r2(from, h_.normal[r], to, h_.normal[s], &r2) / (r2 * r2);
    if (!(kernel > 0.0)) continue;
    weight += kernel;
    const int blocker = bvh_->blocker(from, to, h_.surface[r], h_.surface[s], last_blocker);
    if (blocker < 0) {
      unblocked += kernel;
    } else {
      last_blocker = blocker;
    }
  }
  // No ray between faces that see each other: too few of the cluster's members face the other
  // end for the rays to find; its F says how much light there is, and nothing is known to block
  // it.
  return weight > 0.0 ? static_cast<float>(unblocked / weight) : 1.0f;
}

float ClusterLinks::visibility(int node, int cluster, bool faint) const {
  const int rays = faint ? faint_rays_ : rays_;
  if (!bvh_ || rays <= 0) return 1.0f;
  const vs_u64 seed =
      vs_pair_seed(static_cast<vs_u32>(node), static_cast<vs_u32>(cluster)) ^ kClusterSeedMark;
  const vs_u32 n = static_cast<vs_u32>(rays);
  // The member by area, stratified as the rays are.
  return unblocked_kernel_fraction(seed, n, [&](vs_u32 k) {
    return std::make_pair(node, member_at(tree_, cluster, (k + vs_uniform(seed, 2, k)) / n));
  });
}

float ClusterLinks::pair_visibility(int receiver, int sender, bool faint) const {
  const int rays = faint ? faint_rays_ : rays_;
  if (!bvh_ || rays <= 0) return 1.0f;
  const vs_u64 seed = vs_pair_seed(static_cast<vs_u32>(receiver), static_cast<vs_u32>(sender)) ^
                      kClusterPairSeedMark;
  const vs_u32 n = static_cast<vs_u32>(rays);
  // The sender's members stratified apart from the receiver's, as the points on them are.
  const vs_rooks members = vs_rook_pattern(seed, 2, n);
  return unblocked_kernel_fraction(seed, n, [&](vs_u32 k) {
    const vs_u32 column = static_cast<vs_u32>((vs_u64(members.step) * k + members.shift) % n);
    return std::make_pair(member_at(tree_, receiver, (k + vs_uniform(seed, 2, k)) / n),
                          member_at(tree_, sender, (column + vs_uniform(seed, 3, k)) / n));
  });
}

bool ClusterLinks::faint_pair(int receiver, const ClusterPairLink& link,
                              const LinkThresholds& t) const {
  return faint_rays_ < rays_ &&
         hr_faint_link(radiosity_[link.sender], link.form_factor, tree_.shape[receiver].area, t.eps,
                       t.shadow_eps, t.mean_radiosity);
}

void ClusterLinks::link_cut(int r, double radius, int c, std::vector<HierarchyLink>& out,
                            std::vector<HierarchyLink>& polygon_links) const {
  const ClusterShape& shape = tree_.shape[c];
  if (cl_behind(h_.centroid[r], h_.normal[r], &shape)) return;
  // Direct light, which the rest is made of, from twice as far (CL_SCENE_SEPARATION).
  const double separation = emits_[c] ? CL_SCENE_SEPARATION : CL_LINK_SEPARATION;
  if (cl_far(h_.centroid[r], radius, &shape, separation)) {
    const double f = form_factor(r, c);
    if (f > 0.0) out.push_back({c, kUntested, f});
    return;
  }
  if (!tree_.is_leaf(c)) {
    link_cut(r, radius, tree_.first_child(c), out, polygon_links);
    link_cut(r, radius, tree_.second_child[c], out, polygon_links);
    return;
  }
  link_members(r, c, polygon_links);
}

void ClusterLinks::link_members(int r, int c, std::vector<HierarchyLink>& polygon_links) const {
  const int first = tree_.first_member[c];
  for (int i = first; i < first + tree_.member_count[c]; ++i) {
    const int s = tree_.members[i];
    if (s == r) continue;
    const double f = evaluator_.form_factor(r, s);
    if (f <= 0.0) continue;
    polygon_links.push_back({s, 1.0f, f});
  }
}

void ClusterLinks::link_roots(int receiver, int sender,
                              std::vector<std::vector<HierarchyLink>>& root_links,
                              long long& made) {
  const int first = tree_.first_member[receiver];
  for (int k = first; k < first + tree_.member_count[receiver]; ++k) {
    const int root = tree_.members[k];
    const size_t before = links_[root].size() + root_links[root].size();
    link_cut(root, node_radius(h_, root), sender, links_[root], root_links[root]);
    made += static_cast<long long>(links_[root].size() + root_links[root].size() - before);
  }
}

void ClusterLinks::split_pair(int receiver, int sender, bool split_sender,
                              std::vector<ClusterPairLink>& out,
                              std::vector<std::vector<HierarchyLink>>& root_links,
                              long long& made) {
  if (split_sender) {
    link_pair(receiver, tree_.first_child(sender), out, root_links, made);
    link_pair(receiver, tree_.second_child[sender], out, root_links, made);
  } else if (tree_.is_leaf(receiver)) {
    link_roots(receiver, sender, root_links, made);
  } else {
    pending_[tree_.first_child(receiver)].push_back(sender);
    pending_[tree_.second_child[receiver]].push_back(sender);
  }
}

void ClusterLinks::link_pair(int receiver, int sender, std::vector<ClusterPairLink>& out,
                             std::vector<std::vector<HierarchyLink>>& root_links, long long& made) {
  // The roots of a leaf cluster link on their own: a link between clusters there would save a
  // link or two at the cost of G's 36 points (tried: 3% fewer links, 1-3% slower).
  if (tree_.is_leaf(receiver)) {
    link_roots(receiver, sender, root_links, made);
    return;
  }
  const ClusterShape& r = tree_.shape[receiver];
  const ClusterShape& s = tree_.shape[sender];
  // A receiver whose members face several ways is split until they face one; direct light
  // keeps each root's own links, at its own point (a receiving cluster's members would all take
  // the mean of the light's fall-off across it).
  const bool coherent = r.cone_cos > 0.0;
  const bool sender_small = cl_far(r.centroid, r.radius, &s, CL_LINK_SEPARATION);
  const bool receiver_small = cl_far(s.centroid, s.radius, &r, CL_SCENE_SEPARATION);
  if (coherent && !emits_[sender] && sender_small && receiver_small) {
    // Beyond the back of the receiver's normal cone every member faces away from every point of
    // the sender (nearest_off_axis): no light, and no need of G's 36 points to say so.
    if (nearest_off_axis(r, s) > 0.5 * kPi + std::acos(r.cone_cos)) return;
    const glm::dvec3 g = cl_cluster_to_cluster(&r, &s);
    const double length = glm::length(g);
    const double facing = glm::dot(r.cone_axis, g);
    // G behind every member, or the sender facing away: no light worth a link.
    if (!(length > 0.0) || facing <= -r.cone_sin * length) return;
    if (facing >= r.cone_sin * length) {
      const double f = std::min(glm::dot(g, r.area_vector) / r.area, 1.0);
      if (f > 0.0) {
        out.push_back({sender, false, kUntested, f, g});
        ++made;
      }
      return;
    }
  }
  split_pair(receiver, sender,
             coherent && !sender_small && !tree_.is_leaf(sender) &&
                 (receiver_small || s.radius > r.radius),
             out, root_links, made);
}

long long ClusterLinks::resolve_pairs(int c, const LinkThresholds& t, bool decide,
                                      std::vector<std::vector<HierarchyLink>>& root_links) {
  std::vector<ClusterPairLink> undecided;
  undecided.swap(pair_links_[c]);
  long long made = 0;
  // Spent once: its memory goes with it (kept, the lists of every level held 26% of a solve's
  // peak).
  std::vector<int> pending;
  pending.swap(pending_[c]);
  for (int sender : pending) link_pair(c, sender, undecided, root_links, made);
  std::vector<ClusterPairLink>& kept = pair_links_[c];
  const double area = tree_.shape[c].area;
  while (!undecided.empty()) {
    ClusterPairLink link = undecided.back();
    undecided.pop_back();
    const int s = link.sender;
    if (link.visibility == kUntested) {
      if (decide && hr_refined_whatever_visibility(radiosity_[s], link.form_factor, area, 0, 1,
                                                   t.eps, t.shadow_eps)) {
        link.visibility = 1.0f;
      } else {
        link.faint_rays = faint_pair(c, link, t);
        link.visibility = pair_visibility(c, s, link.faint_rays);
      }
    }
    if (!decide || hr_refine(radiosity_[s], emits_[s], link.form_factor, link.visibility, area,
                             tree_.shape[s].area, 0, 1, t.eps, t.shadow_eps) == HR_KEEP) {
      kept.push_back(link);
      continue;
    }
    // The larger cluster split; the receiver where the sender has no child clusters.
    split_pair(c, s, !tree_.is_leaf(s) && tree_.shape[s].radius > tree_.shape[c].radius, undecided,
               root_links, made);
  }
  // In cluster order, whatever order the decisions took.
  std::sort(kept.begin(), kept.end(),
            [](const ClusterPairLink& a, const ClusterPairLink& b) { return a.sender < b.sender; });
  release_slack(kept);
  return made;
}

long long ClusterLinks::resolve_all_pairs(const LinkThresholds& t, bool decide,
                                          std::vector<std::vector<HierarchyLink>>& root_links,
                                          int threads) {
  long long made = 0;
  for (const std::vector<int>& level : levels_) {
    std::atomic<long long> level_made{0};
    parallel_for(level.size(), threads, kClustersPerChunk, [&](size_t begin, size_t end) {
      long long found = 0;
      for (size_t i = begin; i < end; ++i) found += resolve_pairs(level[i], t, decide, root_links);
      level_made += found;
    });
    made += level_made;
  }
  return made;
}

void ClusterLinks::link_all(const LinkThresholds& thresholds,
                            std::vector<std::vector<HierarchyLink>>& root_links, int threads) {
  for (std::vector<HierarchyLink>& links : links_) links.clear();
  for (std::vector<ClusterPairLink>& links : pair_links_) links.clear();
  if (tree_.size() == 0) return;
  pending_[0].push_back(0);
  resolve_all_pairs(thresholds, false, root_links, threads);
  parallel_for(links_.size(), threads, kClustersPerChunk, [&](size_t begin, size_t end) {
    for (size_t r = begin; r < end; ++r) {
      release_slack(links_[r]);
      release_slack(root_links[r]);
      for (HierarchyLink& link : links_[r]) {
        link.faint_rays = faint(static_cast<int>(r), link, thresholds);
        link.visibility = visibility(static_cast<int>(r), link.sender, link.faint_rays);
      }
    }
  });
}

long long ClusterLinks::refine_pairs(const LinkThresholds& thresholds,
                                     std::vector<std::vector<HierarchyLink>>& root_links,
                                     int threads) {
  return resolve_all_pairs(thresholds, true, root_links, threads);
}

void ClusterLinks::recast_brightened_pairs(const LinkThresholds& thresholds, int threads) {
  parallel_for(pair_links_.size(), threads, kClustersPerChunk, [&](size_t begin, size_t end) {
    for (size_t c = begin; c < end; ++c) {
      const int receiver = static_cast<int>(c);
      for (ClusterPairLink& link : pair_links_[c]) {
        if (!link.faint_rays || faint_pair(receiver, link, thresholds)) continue;
        link.faint_rays = false;
        link.visibility = pair_visibility(receiver, link.sender, false);
      }
    }
  });
}

void ClusterLinks::recast_brightened(int r, const LinkThresholds& thresholds) {
  for (HierarchyLink& link : links_[r]) {
    if (!link.faint_rays || faint(r, link, thresholds)) continue;
    link.faint_rays = false;
    link.visibility = visibility(r, link.sender, false);
  }
}

long long ClusterLinks::refine_root(int r, const LinkThresholds& thresholds,
                                    std::vector<HierarchyLink>& polygon_links) {
  std::vector<HierarchyLink> undecided;
  undecided.swap(links_[r]);
  std::vector<HierarchyLink>& kept = links_[r];
  const size_t polygon_links_before = polygon_links.size();
  const double radius = node_radius(h_, r);
  long long cluster_links_made = 0;
  while (!undecided.empty()) {
    HierarchyLink link = undecided.back();
    undecided.pop_back();
    const int c = link.sender;
    // A link refined whatever its visibility casts no rays.
    if (link.visibility == kUntested) {
      if (hr_refined_whatever_visibility(radiosity_[c], link.form_factor, h_.area[r], 0, 1,
                                         thresholds.eps, thresholds.shadow_eps)) {
        link.visibility = 1.0f;
      } else {
        link.faint_rays = faint(r, link, thresholds);
        link.visibility = visibility(r, c, link.faint_rays);
      }
    }
    const int decision =
        hr_refine(radiosity_[c], emits_[c], link.form_factor, link.visibility, h_.area[r],
                  tree_.shape[c].area, 0, 1, thresholds.eps, thresholds.shadow_eps);
    if (decision == HR_KEEP) {
      kept.push_back(link);
      continue;
    }
    const size_t before = undecided.size();
    if (tree_.is_leaf(c)) {
      link_members(r, c, polygon_links);
    } else {
      link_cut(r, radius, tree_.first_child(c), undecided, polygon_links);
      link_cut(r, radius, tree_.second_child[c], undecided, polygon_links);
    }
    cluster_links_made += static_cast<long long>(undecided.size() - before);
  }
  // In cluster order, whatever order the decisions took.
  std::sort(kept.begin(), kept.end(),
            [](const HierarchyLink& a, const HierarchyLink& b) { return a.sender < b.sender; });
  release_slack(kept);
  return cluster_links_made + static_cast<long long>(polygon_links.size() - polygon_links_before);
}

void ClusterLinks::pull_senders(int threads) {
  for (size_t i = tree_.size(); i-- > 0;) {
    const int c = static_cast<int>(i);
    glm::dvec3 sent(0.0);
    glm::dvec3 row_weight(0.0);
    double scale = 0.0, radiosity = 0.0;
    unsigned char emits = 0;
    if (tree_.is_leaf(c)) {
      const int first = tree_.first_member[c];
      for (int k = first; k < first + tree_.member_count[c]; ++k) {
        const int root = tree_.members[k];
        const double a = h_.area[root];
        sent += a * h_.sent[root];
        scale += a * h_.sent_scale[root];
        radiosity += a * channel_sum(h_.radiosity[root]);
        emits |= channel_sum(h_.emission[root]) > 0.0;
        const double row_scale = h_.is_leaf(root) ? h_.own_scale[root] : h_.row_scale[root];
        row_weight += (a * row_scale) * h_.normal[root];
      }
    } else {
      for (int child : {tree_.first_child(c), tree_.second_child[c]}) {
        const double a = tree_.shape[child].area;
        sent += a * sent_[child];
        scale += a * sent_scale_[child];
        radiosity += a * radiosity_[child];
        emits |= emits_[child];
        row_weight += row_weight_[child];
      }
    }
    row_weight_[c] = row_weight;
    const double area = tree_.shape[c].area;
    sent_[c] = area > 0.0 ? sent / area : glm::dvec3(0.0);
    sent_scale_[c] = area > 0.0 ? scale / area : 1.0;
    radiosity_[c] = area > 0.0 ? radiosity / area : 0.0;
    emits_[c] = emits;
  }
  // What each cluster's own links bring, then (parents before children) its ancestors' too.
  parallel_for(tree_.size(), threads, kClustersPerChunk, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      PairGather received;
      for (const ClusterPairLink& link : pair_links_[i]) {
        const glm::dvec3 visible = double(link.visibility) * link.vector_form_factor;
        for (int channel = 0; channel < 3; ++channel) {
          received.light[channel] += sent_[link.sender][channel] * visible;
        }
        received.linked += sent_scale_[link.sender] * link.vector_form_factor;
        received.linked_visible += sent_scale_[link.sender] * visible;
      }
      received_[i] = received;
    }
  });
  for (size_t i = 0; i < tree_.size(); ++i) {
    if (parent_[i] < 0) continue;
    const PairGather& above = received_[parent_[i]];
    PairGather& received = received_[i];
    for (int channel = 0; channel < 3; ++channel) received.light[channel] += above.light[channel];
    received.linked += above.linked;
    received.linked_visible += above.linked_visible;
  }
}

void ClusterLinks::gather(int r, glm::dvec3& sum, double& linked, double& linked_visible) const {
  for (const HierarchyLink& link : links_[r]) {
    const double f = link.form_factor * sent_scale_[link.sender];
    sum += (link.form_factor * link.visibility) * sent_[link.sender];
    linked += f;
    linked_visible += f * link.visibility;
  }
  const PairGather& received = received_[leaf_cluster_[r]];
  const glm::dvec3& n = h_.normal[r];
  for (int channel = 0; channel < 3; ++channel)
    sum[channel] += glm::dot(n, received.light[channel]);
  linked += glm::dot(n, received.linked);
  linked_visible += glm::dot(n, received.linked_visible);
}

void ClusterLinks::add_column_sums(std::vector<double>& column_sum, int threads) const {
  std::vector<double> column = fixed_point_column_sums(
      static_cast<size_t>(h_.root_count), tree_.size(), threads, [this](size_t r, auto& add) {
        const int root = static_cast<int>(r);
        const double weight =
            h_.area[root] * (h_.is_leaf(root) ? h_.own_scale[root] : h_.row_scale[root]);
        for (const HierarchyLink& link : links_[root]) {
          add(link.sender, weight * link.form_factor / tree_.shape[link.sender].area);
        }
      });
  const std::vector<double> from_clusters =
      fixed_point_column_sums(tree_.size(), tree_.size(), threads, [this](size_t c, auto& add) {
        for (const ClusterPairLink& link : pair_links_[c]) {
          add(link.sender,
              glm::dot(link.vector_form_factor, row_weight_[c]) / tree_.shape[link.sender].area);
        }
      });
  for (size_t c = 0; c < tree_.size(); ++c) column[c] += from_clusters[c];
  // Down the tree: a root sends through the links of every cluster that holds it.
  for (size_t c = 0; c < tree_.size(); ++c) {
    if (tree_.is_leaf(static_cast<int>(c))) {
      const int first = tree_.first_member[c];
      for (int k = first; k < first + tree_.member_count[c]; ++k) {
        column_sum[tree_.members[k]] += column[c];
      }
      continue;
    }
    column[tree_.first_child(static_cast<int>(c))] += column[c];
    column[tree_.second_child[c]] += column[c];
  }
}

long long ClusterLinks::faint_link_count() const {
  long long count = 0;
  for (const std::vector<HierarchyLink>& links : links_) {
    for (const HierarchyLink& link : links) count += link.faint_rays;
  }
  for (const std::vector<ClusterPairLink>& links : pair_links_) {
    for (const ClusterPairLink& link : links) count += link.faint_rays;
  }
  return count;
}

long long ClusterLinks::link_count() const {
  long long count = pair_link_count();
  for (const std::vector<HierarchyLink>& links : links_)
    count += static_cast<long long>(links.size());
  return count;
}

long long ClusterLinks::pair_link_count() const {
  long long count = 0;
  for (const std::vector<ClusterPairLink>& links : pair_links_)
    count += static_cast<long long>(links.size());
  return count;
}

}  // namespace radiosity
