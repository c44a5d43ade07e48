// Each element's near-field scale, its near senders found along the centroids' longest axis.
#include "formfactor/near_field.h"

#include <algorithm>
#include <glm/geometric.hpp>

#include "shared/formfactor.h"
#include "shared/pair_formfactor.h"

namespace radiosity {

NearFieldIndex::NearFieldIndex(const Mesh& mesh) : mesh_(mesh) {
  glm::dvec3 lower(0.0), upper(0.0);
  for (size_t i = 0; i < mesh.elements.size(); ++i) {
    const Element& e = mesh.elements[i];
    ff_vec3 corners[4];
    for (int k = 0; k < e.corner_count; ++k) corners[k] = mesh.corner(e, k);
    sizes_.push_back(ff_element_size(corners, e.corner_count, e.centroid));
    largest_size_ = std::max(largest_size_, sizes_.back());
    lower = i == 0 ? e.centroid : glm::min(lower, e.centroid);
    upper = i == 0 ? e.centroid : glm::max(upper, e.centroid);
  }
  const glm::dvec3 extent = upper - lower;
  axis_ = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
  for (size_t i = 0; i < mesh.elements.size(); ++i) order_.push_back(i);
  std::sort(order_.begin(), order_.end(), [&](size_t a, size_t b) {
    const double pa = mesh.elements[a].centroid[axis_], pb = mesh.elements[b].centroid[axis_];
    return pa < pb || (pa == pb && a < b);
  });
  for (size_t i : order_) position_.push_back(mesh.elements[i].centroid[axis_]);
}

double NearFieldIndex::scale(size_t receiver, const FormFactorSettings& settings) const {
  const Element& r = mesh_.elements[receiver];
  // A near sender's centroid lies within size_r + size_s + 2 max(size_r, size_s) of r's
  // (ff_near_sizes), so within 3 (size_r + the largest size) along the axis.
  const double reach = 3.0 * (sizes_[receiver] + largest_size_);
  const double at = r.centroid[axis_];
  const size_t first =
      std::lower_bound(position_.begin(), position_.end(), at - reach) - position_.begin();
  double point_sum = 0.0, reciprocal_sum = 0.0;
  for (size_t k = first; k < order_.size() && position_[k] <= at + reach; ++k) {
    const size_t sender = order_[k];
    const Element& s = mesh_.elements[sender];
    if (s.surface == r.surface ||
        !ff_near_sizes(sizes_[receiver], sizes_[sender], glm::length(s.centroid - r.centroid))) {
      continue;
    }
    point_sum += element_form_factor(mesh_, r, s, settings);
    reciprocal_sum += full_matrix_form_factor(mesh_, receiver, sender, settings, 1.0);
  }
  return ff_near_field_scale(point_sum, reciprocal_sum);
}

}  // namespace radiosity
