// The links one leaf gathers through, for drawing them (--links-of).
#include "solve/leaf_links.h"

namespace radiosity {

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

}  // namespace radiosity
