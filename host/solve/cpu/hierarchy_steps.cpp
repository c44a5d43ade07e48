// The steps of a hierarchical iteration after refinement, on the CPU.
#include "solve/cpu/hierarchy_steps.h"

#include <algorithm>
#include <glm/common.hpp>

#include "shared/ambient_correction.h"
#include "shared/hierarchical_link.h"
#include "shared/hierarchy_geometry.h"
#include "solve/cpu/cluster_links.h"
#include "util/fixed_point_sums.h"
#include "util/numbers.h"
#include "util/parallel_for.h"

namespace radiosity {

namespace {

// Nodes per chunk that parallel_for hands out: a node's work is a short loop over its links.
constexpr size_t kLoopChunk = 256;

}  // namespace

void gather(Hierarchy& h, int threads, const ClusterLinks* clusters) {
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
      if (clusters && r < static_cast<size_t>(h.root_count)) {
        clusters->gather(static_cast<int>(r), sum, linked, linked_visible);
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
      const double own = hr_own_normalization(h.scene_form_factor[i], h.linked_form_factor[i],
                                              inherited_form_factor[i]);
      const glm::dvec3 b = h.emission[i] + own * h.gathered[i] + scale * inherited[i];
      const glm::dvec3 step = b - h.radiosity[i];
      h.ambient_gain[i] = h.reflectance[i] * (own * h.linked_visible_form_factor[i] +
                                              scale * inherited_visible_form_factor[i]);
      sums.change += h.area[i] * channel_sum(glm::abs(step));
      sums.step_power += h.area[i] * step;
      sums.escape += h.area[i] * (1.0 - h.ambient_gain[i]);
      sums.area += h.area[i];
      h.radiosity[i] = b;
      h.row_scale[i] = scale;
      h.own_scale[i] = own;
      const double t = balance_columns
                           ? hr_column_step(h.sent_scale[i], hr_column_normalization(
                                                                 h.scene_form_factor[i], column[i]))
                           : h.sent_scale[i];
      h.sent_scale[i] = t;
      h.sent[i] = t * b;
      h.sent_gain[i] = t * h.ambient_gain[i];
      continue;
    }
    glm::dvec3 power(0.0), gain(0.0), sent(0.0), sent_gain(0.0);
    double area = 0.0, row_scale = 0.0, own_scale = 0.0, sent_scale = 0.0;
    for (int c = first; c < first + HR_CHILD_COUNT; ++c) {
      const double a = h.area[c];
      power += a * h.radiosity[c];
      gain += a * h.ambient_gain[c];
      sent += a * h.sent[c];
      sent_gain += a * h.sent_gain[c];
      row_scale += a * h.row_scale[c];
      own_scale += a * h.own_scale[c];
      sent_scale += a * h.sent_scale[c];
      area += a;
    }
    h.radiosity[i] = power / area;
    h.ambient_gain[i] = gain / area;
    h.sent[i] = sent / area;
    h.sent_gain[i] = sent_gain / area;
    h.row_scale[i] = row_scale / area;
    h.own_scale[i] = own_scale / area;
    h.sent_scale[i] = sent_scale / area;
  }
  return sums;
}

glm::dvec3 add_ambient_step(Hierarchy& h, const PushPullSums& sums) {
  glm::dvec3 scale;
  for (int c = 0; c < 3; ++c)
    scale[c] = ambient_scale(sums.step_power[c], sums.escape[c], sums.area);
  for (size_t n = 0; n < h.size(); ++n) {
    for (int c = 0; c < 3; ++c) {
      h.radiosity[n][c] = ambient_step_of(h.radiosity[n][c], scale[c], h.ambient_gain[n][c]);
      h.sent[n][c] = ambient_step_of(h.sent[n][c], scale[c], h.sent_gain[n][c]);
    }
  }
  return scale;
}

void sum_columns(Hierarchy& h, int threads, const ClusterLinks* clusters) {
  // Many receivers add to one sender: in fixed point, so that the threads sum in any order. The
  // row scales are the last push/pull's.
  h.column_sum = fixed_point_column_sums(h.size(), h.size(), threads, [&h](size_t a, auto& add) {
    // A leaf's own links reach it at its own scale; a node's links reach its leaves at their
    // row scales.
    const double weight =
        h.area[a] * (h.is_leaf(static_cast<int>(a)) ? h.own_scale[a] : h.row_scale[a]);
    for (const HierarchyLink& link : h.links[a]) {
      add(link.sender, weight * link.form_factor / h.area[link.sender]);
    }
  });
  if (clusters) clusters->add_column_sums(h.column_sum, threads);
}

}  // namespace radiosity
