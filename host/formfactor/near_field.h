// Each element's near-field scale (pair_formfactor.h, ff_near_field_scale), found without
// visiting every pair: the centroids sorted along the scene's longest axis bound where an
// element's near senders can lie.
#pragma once

#include <cstddef>
#include <vector>

#include "formfactor/element_formfactor.h"
#include "mesh/mesh.h"

namespace radiosity {

class NearFieldIndex {
 public:
  explicit NearFieldIndex(const Mesh& mesh);

  // The near-field scale of element `receiver`: the sum of its near senders' receiver-point
  // factors (element_form_factor) over the sum of their reciprocal ones.
  double scale(size_t receiver, const FormFactorSettings& settings) const;

 private:
  const Mesh& mesh_;
  int axis_ = 0;                  // the axis the centroids spread most along
  std::vector<double> sizes_;     // ff_element_size of each element
  std::vector<size_t> order_;     // element indices by centroid coordinate on axis_, then index
  std::vector<double> position_;  // that coordinate, in the same order
  double largest_size_ = 0.0;
};

}  // namespace radiosity
