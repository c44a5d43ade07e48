// The initial linking of the hierarchy on the device: every pair of roots that can exchange
// light and see each other, grouped by receiver (kernels/hierarchy_refine.cl,
// hierarchy_links.cl).
#pragma once

#include <cstddef>

namespace radiosity {

struct HierarchyDevice;

// Links the device's roots; returns their links' number. The pairs go through the candidate
// arrays in slices of whole receivers (at least one) of about `slice_pairs` pairs (0: as many as
// the candidate arrays hold, and at least 2^20 or what a share of the device's memory holds), so
// that a scene of many polygons needs neither roots^2 candidates at once nor more of them in
// one launch than an int counts, nor a read per receiver.
long long link_roots(HierarchyDevice& device, size_t slice_pairs);

}  // namespace radiosity
