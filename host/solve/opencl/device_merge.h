// DeviceMerge: the links an iteration's refine rounds added merged into the links grouped by
// receiver (kernels/hierarchy_merge.cl), once its rounds end.
#pragma once

#include <cstddef>

namespace radiosity {

struct HierarchyDevice;

class DeviceMerge {
 public:
  // Up to this many blocks of the segment sizes' scan, scatter_merged adds the blocks before
  // each start itself (SCATTER_SCANNED_BLOCKS of hierarchy_merge.cl): a launch fewer.
  static constexpr size_t kScatterScannedBlocks = 2048;

  explicit DeviceMerge(HierarchyDevice& device) : device_(device) {}

  // The `added` links merged in, without the `replaced` ones the first round refined, from the
  // kept links' prefix sum by blocks that its oracle left (decide_links): the next segment sizes
  // (kept links and the arrivals that the rounds counted per receiver) with theirs by blocks
  // (scatter_merged adds the blocks before, or with very many blocks the scan is finished
  // first), the kept links moved and the added ones filed, then put in order.
  void operator()(size_t replaced, size_t added);

 private:
  HierarchyDevice& device_;
};

}  // namespace radiosity
