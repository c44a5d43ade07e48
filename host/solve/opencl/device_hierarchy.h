// DeviceHierarchy: the nodes and links of hierarchical radiosity in device buffers
// (structure of arrays, docs/DESIGN.md section 4), with the scratch arrays of a refine round.
#pragma once

#include <array>

#include "cl/runtime.h"
#include "mesh/hierarchy.h"
#include "shared/hierarchy_geometry.h"
#include "solve/opencl/device_array.h"
#include "solve/opencl/kernel_setup.h"

namespace radiosity {

// Links (receiver, sender, F, V) with the oracle's decision of each (uchar): the links grouped
// by receiver (node n's are [link_begin[n], + link_count[n])), or a round's candidates.
struct DeviceLinks {
  DeviceLinks(const std::string& what, DeviceMemoryBudget& budget);
  DeviceArray<cl_int> receivers, senders;
  DeviceArray<cl_float> form_factors, visibilities;
  DeviceArray<cl_uchar> decisions;
};

// What a hierarchy too large for the device (its memory, or its int indices) can change.
inline constexpr const char* kCoarserHierarchyAdvice =
    "use a larger --eps, --min-area or a smaller --max-depth";

// Throws InputError, naming the nodes, links and bytes, when growing would take more than the
// device's global memory.
struct DeviceHierarchy {
  explicit DeviceHierarchy(ClRuntime& runtime);
  DeviceHierarchy(const DeviceHierarchy&) = delete;
  DeviceHierarchy& operator=(const DeviceHierarchy&) = delete;

  // Uploads the roots of `roots` (a hierarchy without splits, its scene form factors set) and
  // sets node_count.
  void upload_roots(ClRuntime& runtime, const Hierarchy& roots);

  // Writes rho and E of the roots of `roots` over the first nodes' (the rest of the nodes keep
  // theirs). Returns the bytes written.
  size_t upload_root_materials(ClRuntime& runtime, const Hierarchy& roots);

  // Room for `count` nodes, keeping the first node_count. Returns whether any array moved.
  bool reserve_nodes(ClRuntime& runtime, size_t count);
  // The nodes every node array has room for now.
  size_t node_room() const;
  // Bytes a node takes in the arrays sized by the nodes, and a link in those sized by the
  // links (current, next, both candidate sets, added).
  size_t node_bytes() const;
  size_t link_bytes() const;
  // Bytes a root pair takes in the arrays reserve_root_pairs sizes.
  size_t root_pair_bytes() const;
  // Room for `count` links in the current arrays, keeping the first link_count, and for the
  // per-link scratch of the iteration's first round (both slot arrays: a round that refined
  // nothing may have swapped them) and of the merge.
  bool reserve_links(ClRuntime& runtime, size_t count);
  // Room for `count` links in the next arrays, which the merge writes from scratch.
  bool reserve_next_links(ClRuntime& runtime, size_t count);
  // Room for `count` candidate links in the set the next round writes (and as many refined
  // ones for the round after), keeping the refined links those candidates replace.
  bool reserve_candidates(ClRuntime& runtime, size_t count);
  // Room for `count` candidate links in both sets, which rounds write in turn.
  bool reserve_candidate_sets(ClRuntime& runtime, size_t count);
  // Room for `count` root pairs as candidates, with their F and V (which a round's candidates
  // do not keep) and flags and slots for compacting them.
  bool reserve_root_pairs(ClRuntime& runtime, size_t count);
  // The candidate links every candidate array has room for now.
  size_t candidate_room() const;
  // Room for `count` links added by the iteration's rounds, keeping the first `keep`.
  bool reserve_added(ClRuntime& runtime, size_t count, size_t keep);
  // The added links every array of them has room for now.
  size_t added_room() const;

  size_t node_count = 0;
  size_t link_count = 0;
  size_t bytes_uploaded = 0;
  // Declared before the arrays, which hold a pointer to it.
  DeviceMemoryBudget budget;

  // Nodes: geometry as MESH_ARGS of common.cl, then material, radiosity and the tree.
  DeviceArray<cl_float4> corners;  // 4 per node, a triangle's last corner repeated
  DeviceArray<cl_int> corner_counts;
  DeviceArray<cl_float4> normals, centroids;
  DeviceArray<cl_float> areas;
  DeviceArray<cl_int> surfaces;
  DeviceArray<cl_float4> reflectance, emission, radiosity, gathered;
  DeviceArray<cl_int> parents, first_child, levels;
  // The F sums of hr_link_normalization: the scene's (float), the node's links' without and
  // with V (float2); rho kappa of the ambient step with the mean row scale in w (float4); what
  // the node sends, t B with the mean column scale t in w, and t rho kappa (float4); the column
  // sum of its links in fixed point (uint, kernels/hierarchy_solve.cl).
  DeviceArray<cl_float> scene_form_factors;
  DeviceArray<cl_float2> linked_form_factors;
  DeviceArray<cl_float4> ambient_gains, sent, sent_gains;
  DeviceArray<cl_uint> column_sums;
  // Link segments, now and after the merge (starts as a prefix sum: node_count + 1 values),
  // and the next starts as scan_merged_sizes leaves them (scanned by blocks).
  DeviceArray<cl_int> link_begin, link_count_of, next_begin, next_count;
  DeviceArray<cl_uint> segment_scan;
  // Per-node scratch: leaves to split, the links added per receiver (the rounds count them for
  // the merge), level lists; the sums of push/pull (8 floats: the change of B and the ambient
  // step's) per group of kGroupSize nodes (sized per node, which is room enough).
  DeviceArray<cl_uint> split_wanted, arrivals;
  DeviceArray<cl_int> level_nodes;
  DeviceArray<cl_float> change_sums;
  // The leaves to split counted per block of kSplitBlock nodes (SPLIT_BLOCK of
  // kernels/hierarchy_oracle.cl), zero where nothing is flagged: those the round splits, and
  // those its oracle counts for the next (rounds swap them); room for the exclusive prefix sum
  // of the first (for split_nodes when the blocks are many).
  DeviceArray<cl_uint> split_counts, next_split_counts, split_offsets;
  static constexpr size_t kSplitBlock = kGroupSize / HR_CHILD_COUNT;
  // The blocks of split_counts that cover nodes [0, nodes]: nodes / kSplitBlock + 1.
  static size_t split_blocks(size_t nodes);

  DeviceLinks links, next_links;
  // Per-link scratch: the refined links by their candidate slots (of the links for the first
  // round, of the round before's candidates later), and those the round's oracle names for the
  // next (rounds swap them); the kept flags' prefix sum per block of 512 links (+1) with the
  // blocks' totals, and the added links filed by receiver.
  DeviceArray<cl_int> refined_links, next_refined_links;
  DeviceArray<cl_uint> kept_scan, kept_totals;
  DeviceArray<cl_int> merge_order;

  // The candidate links of a round with their decisions (the root pairs with their F and V
  // too), and the round before's, which they replace; flags and slots for compacting the root
  // pairs.
  DeviceLinks candidates, refined_candidates;
  DeviceArray<cl_uint> candidate_flags, candidate_slots;

  // The links the iteration's rounds added, in any order, and each one's number among its
  // receiver's.
  DeviceArray<cl_int> added_receivers, added_senders;
  DeviceArray<cl_float> added_form_factors, added_visibilities;
  DeviceArray<cl_uint> arrival_numbers;

 private:
  // The arrays of one value per node, and those of one value more (segment starts).
  // (std::array: node_room() asks for them a few times a round, without a heap allocation.)
  std::array<const GrowingBuffer*, 25> per_node_arrays() const;
  std::array<const GrowingBuffer*, 3> per_node_plus_one_arrays() const;
};

}  // namespace radiosity
