// Links from root polygons to distant clusters of roots, for the CPU hierarchical solver.
#include "solve/cpu/cluster_links.h"

#include <algorithm>

#include "shared/hierarchical_link.h"
#include "shared/sampling.h"
#include "util/fixed_point_sums.h"
#include "util/numbers.h"

namespace radiosity {

namespace {

// Set in the seed of a root-to-cluster pair, so that its rays differ from those of the root pair
// with the same two numbers.
constexpr vs_u64 kClusterSeedMark = 0x5bd1e9955bd1e995UL;

// The visibility of a cluster link whose rays are not cast yet.
constexpr float kUntested = -1.0f;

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
      emits_(tree.size()) {
  pull_senders();
}

double ClusterLinks::form_factor(int node, int cluster) const {
  return node_to_cluster_form_factor(h_, node, tree_.shape[cluster], samples_);
}

bool ClusterLinks::faint(int r, const HierarchyLink& link, const LinkThresholds& t) const {
  return faint_rays_ < rays_ && hr_faint_link(radiosity_[link.sender], link.form_factor, h_.area[r],
                                              t.eps, t.shadow_eps, t.mean_radiosity);
}

float ClusterLinks::visibility(int node, int cluster, bool faint) const {
  const int rays = faint ? faint_rays_ : rays_;
  if (!bvh_ || rays <= 0) return 1.0f;
  const vs_u64 seed =
      vs_pair_seed(static_cast<vs_u32>(node), static_cast<vs_u32>(cluster)) ^ kClusterSeedMark;
  const vs_u32 n = static_cast<vs_u32>(rays);
  const vs_rooks rooks[2] = {vs_rook_pattern(seed, 0, n), vs_rook_pattern(seed, 1, n)};
  const int first = tree_.first_member[cluster];
  const int last = first + tree_.member_count[cluster];
  const double area_first = tree_.area_before[first];
  const double area = tree_.area_before[last] - area_first;
  // Each ray weighed by the point kernel between its ends, cos_r cos_s / d^2: the members are
  // drawn by area, and V is the fraction of the cluster's F, not of its area, that arrives.
  double weight = 0.0, unblocked = 0.0;
  int last_blocker = -1;  // tried first by the next ray
  for (vs_u32 k = 0; k < n; ++k) {
    float u_node, v_node, u_member, v_member;
    vs_sample_pair(seed, rooks, k, n, &u_node, &v_node, &u_member, &v_member);
    // The member by area, stratified as the rays are.
    const double pick = area_first + area * ((k + vs_uniform(seed, 2, k)) / n);
    const auto at = std::upper_bound(tree_.area_before.begin() + first + 1,
                                     tree_.area_before.begin() + last, pick);
    const int member = tree_.members[at - tree_.area_before.begin() - 1];
    const glm::dvec3 from =
        ff_point_on(h_.corners[node].data(), h_.corner_count[node], u_node, v_node);
    const glm::dvec3 to =
        ff_point_on(h_.corners[member].data(), h_.corner_count[member], u_member, v_member);
    double r2;
    const double kernel =
        ff_cosines_times_r2(from, h_.normal[node], to, h_.normal[member], &r2) / (r2 * r2);
    if (!(kernel > 0.0)) continue;
    weight += kernel;
    const int blocker = bvh_->blocker(from, to, h_.surface[node], h_.surface[member], last_blocker);
    if (blocker < 0) {
      unblocked += kernel;
    } else {
      last_blocker = blocker;
    }
  }
  // No ray between faces that see each other: too few of the cluster's members face the node
  // for the rays to find; its F says how much light there is, and nothing is known to block it.
  return weight > 0.0 ? static_cast<float>(unblocked / weight) : 1.0f;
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

void ClusterLinks::link_root(int r, const LinkThresholds& thresholds,
                             std::vector<HierarchyLink>& polygon_links) {
  links_[r].clear();
  if (tree_.size() > 0) link_cut(r, node_radius(h_, r), 0, links_[r], polygon_links);
  for (HierarchyLink& link : links_[r]) {
    link.faint_rays = faint(r, link, thresholds);
    link.visibility = visibility(r, link.sender, link.faint_rays);
  }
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
  return cluster_links_made + static_cast<long long>(polygon_links.size() - polygon_links_before);
}

void ClusterLinks::pull_senders() {
  for (size_t i = tree_.size(); i-- > 0;) {
    const int c = static_cast<int>(i);
    glm::dvec3 sent(0.0);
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
      }
    } else {
      for (int child : {tree_.first_child(c), tree_.second_child[c]}) {
        const double a = tree_.shape[child].area;
        sent += a * sent_[child];
        scale += a * sent_scale_[child];
        radiosity += a * radiosity_[child];
        emits |= emits_[child];
      }
    }
    const double area = tree_.shape[c].area;
    sent_[c] = area > 0.0 ? sent / area : glm::dvec3(0.0);
    sent_scale_[c] = area > 0.0 ? scale / area : 1.0;
    radiosity_[c] = area > 0.0 ? radiosity / area : 0.0;
    emits_[c] = emits;
  }
}

void ClusterLinks::gather(int r, glm::dvec3& sum, double& linked, double& linked_visible) const {
  for (const HierarchyLink& link : links_[r]) {
    const double f = link.form_factor * sent_scale_[link.sender];
    sum += (link.form_factor * link.visibility) * sent_[link.sender];
    linked += f;
    linked_visible += f * link.visibility;
  }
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
  return count;
}

long long ClusterLinks::link_count() const {
  long long count = 0;
  for (const std::vector<HierarchyLink>& links : links_)
    count += static_cast<long long>(links.size());
  return count;
}

}  // namespace radiosity
