// DeviceHierarchy: the nodes and links of hierarchical radiosity in device buffers
// (structure of arrays, DESIGN.md section 4), with the scratch arrays of a refine round.
#pragma once

#include "cl/runtime.h"
#include "mesh/hierarchy.h"
#include "solve/opencl/device_array.h"

namespace radiosity {

// The links, grouped by receiver (node n's are [link_begin[n], + link_count[n])).
struct DeviceLinks {
  explicit DeviceLinks(DeviceMemoryBudget& budget);
  DeviceArray receivers, senders, form_factors, visibilities;
  // The oracle's decision of each (uchar), and each refined link's candidate slot.
  DeviceArray decisions, refined_slots;
};

// Throws InputError, naming the nodes, links and bytes, when growing would take more than the
// device's global memory.
struct DeviceHierarchy {
  explicit DeviceHierarchy(ClRuntime& runtime);
  DeviceHierarchy(const DeviceHierarchy&) = delete;
  DeviceHierarchy& operator=(const DeviceHierarchy&) = delete;

  // Uploads the roots of `roots` (a hierarchy without splits) and sets node_count.
  void upload_roots(ClRuntime& runtime, const Hierarchy& roots);

  // Room for `count` nodes, keeping the first node_count. Returns whether any array moved.
  bool reserve_nodes(ClRuntime& runtime, size_t count);
  // The nodes every node array has room for now.
  size_t node_room() const;
  // Room for `count` links in the current arrays, keeping the first link_count, and for the
  // per-link scratch of a round.
  bool reserve_links(ClRuntime& runtime, size_t count);
  // Room for `count` links in the next arrays (written from scratch) and for as many refined
  // links of the next round.
  bool reserve_next_links(ClRuntime& runtime, size_t count);
  // Room for `count` candidate links.
  bool reserve_candidates(ClRuntime& runtime, size_t count);
  // The candidate links every candidate array has room for now.
  size_t candidate_room() const;

  size_t node_count = 0;
  size_t link_count = 0;
  size_t bytes_uploaded = 0;
  // Declared before the arrays, which hold a pointer to it.
  DeviceMemoryBudget budget;

  // Nodes: geometry as MESH_ARGS of common.cl, then material, radiosity and the tree.
  DeviceArray corners;  // 4 float4 per node, a triangle's last corner repeated
  DeviceArray corner_counts, normals, centroids, areas, surfaces;
  DeviceArray reflectance, emission, radiosity, gathered;  // float4
  DeviceArray parents, first_child, levels;
  // Link segments, now and after the round (starts as a prefix sum: node_count + 1 values),
  // and the next starts as scan_segment_sizes leaves them (scanned by blocks).
  DeviceArray link_begin, link_count_of, next_begin, next_count, segment_scan;
  // Per-node scratch: leaves to split and their prefix sum (node_count + 1), level lists; the
  // change of B per group of kGroupSize nodes (sized per node, which is room enough).
  DeviceArray split_wanted, split_slots, level_nodes, change;

  DeviceLinks links, next_links;
  // Per-link scratch: the refined links by their candidate slots, and the prefix sums of the
  // placement counts (uint2, packed, +1) per block of 512 links, with the blocks' totals.
  DeviceArray refined_links, placement_slots, placement_totals;

  // Candidate links of a round (or the root pairs) with their F and V; flags and slots for
  // compacting the root pairs.
  DeviceArray candidate_receivers, candidate_senders, candidate_form_factors,
      candidate_visibilities, candidate_flags, candidate_slots;
};

}  // namespace radiosity
