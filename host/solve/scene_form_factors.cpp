// The scene form factor of hierarchy nodes, which both hierarchical solvers normalize links by.
#include "solve/scene_form_factors.h"

#include "shared/formfactor.h"
#include "util/parallel_for.h"

namespace radiosity {

namespace {

// Nodes per chunk that parallel_for hands out: a node's work is a short loop over the roots.
constexpr size_t kLoopChunk = 256;

}  // namespace

void set_scene_form_factors(Hierarchy& h, size_t first, int receiver_samples, int threads) {
  const size_t count = h.size() - first;
  parallel_for(count, threads, kLoopChunk, [&](size_t begin, size_t end) {
    for (size_t n = first + begin; n < first + end; ++n) {
      if (!h.is_leaf(static_cast<int>(n))) continue;
      double total = 0.0;
      for (int root = 0; root < h.root_count; ++root) {
        total += ff_element_to_element(h.corners[n].data(), h.corner_count[n], h.normal[n],
                                       h.centroid[n], h.corners[root].data(), h.corner_count[root],
                                       h.normal[root], h.centroid[root], h.area[root],
                                       FF_KIND_ANALYTIC, receiver_samples);
      }
      h.scene_form_factor[n] = total;
    }
  });
}

}  // namespace radiosity
