// The scene form factor of hierarchy nodes, which both hierarchical solvers normalize links by.
#include "solve/scene_form_factors.h"

#include <vector>

#include "shared/formfactor.h"
#include "util/parallel_for.h"

namespace radiosity {

namespace {

// Nodes per chunk that parallel_for hands out: a leaf's work is hundreds of form factors (to the
// clusters of a cut, or to every root), and a late refinement makes only a few hundred leaves,
// which larger chunks left to one or two threads.
constexpr size_t kLeafChunk = 16;

double analytic(const Hierarchy& h, int n, int root, int receiver_samples) {
  return ff_element_to_element(h.corners[n].data(), h.corner_count[n], h.normal[n], h.centroid[n],
                               h.corners[root].data(), h.corner_count[root], h.normal[root],
                               h.centroid[root], h.area[root], FF_KIND_ANALYTIC, receiver_samples);
}

// Depth first through the tree: clusters behind the node skipped, far ones whole, the roots of
// near leaf clusters one by one.
double clustered_scene_form_factor(const Hierarchy& h, const ClusterTree& tree, int n,
                                   int receiver_samples, std::vector<int>& stack) {
  const double radius = node_radius(h, n);
  double total = 0.0;
  stack.assign(1, 0);
  while (!stack.empty()) {
    const int c = stack.back();
    stack.pop_back();
    const ClusterShape& shape = tree.shape[c];
    if (cl_behind(h.centroid[n], h.normal[n], &shape)) continue;
    if (cl_far(h.centroid[n], radius, &shape, CL_SCENE_SEPARATION)) {
      total += node_to_cluster_form_factor(h, n, shape, receiver_samples);
    } else if (!tree.is_leaf(c)) {
      stack.push_back(tree.second_child[c]);
      stack.push_back(tree.first_child(c));
    } else {
      const int first = tree.first_member[c];
      for (int k = first; k < first + tree.member_count[c]; ++k) {
        total += analytic(h, n, tree.members[k], receiver_samples);
      }
    }
  }
  return total;
}

}  // namespace

void set_scene_form_factors(Hierarchy& h, size_t first, int receiver_samples, int threads,
                            const ClusterTree* clusters) {
  const size_t count = h.size() - first;
  parallel_for(count, threads, kLeafChunk, [&](size_t begin, size_t end) {
    std::vector<int> stack;
    for (size_t n = first + begin; n < first + end; ++n) {
      const int node = static_cast<int>(n);
      if (!h.is_leaf(node)) continue;
      if (clusters && clusters->size() > 0) {
        h.scene_form_factor[n] =
            clustered_scene_form_factor(h, *clusters, node, receiver_samples, stack);
        continue;
      }
      double total = 0.0;
      for (int root = 0; root < h.root_count; ++root) {
        total += analytic(h, node, root, receiver_samples);
      }
      h.scene_form_factor[n] = total;
    }
  });
}

}  // namespace radiosity
