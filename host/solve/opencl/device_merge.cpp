// DeviceMerge: the iteration's added links merged into the links grouped by receiver.
#include "solve/opencl/device_merge.h"

#include <algorithm>
#include <utility>

#include "solve/opencl/hierarchy_device.h"

namespace radiosity {

void DeviceMerge::operator()(size_t replaced, size_t added) {
  DeviceHierarchy& h = device_.h;
  HierarchyKernels& k = device_.kernels;
  const size_t n = h.node_count, l = h.link_count;
  const size_t segment_blocks = DeviceScan::blocks(n);
  // A handle, not a reference: finish may move DeviceScan's levels.
  const DeviceBuffer<cl_uint> segment_totals = device_.scan.block_totals(n);
  k.scan_merged_sizes.set<ScanMergedSizes::node_count>(static_cast<cl_uint>(n))
      .set<ScanMergedSizes::block_totals>(segment_totals);
  device_.launch(k.scan_merged_sizes, segment_blocks * kGroupSize);
  const bool scatter_scans = segment_blocks <= kScatterScannedBlocks;
  if (!scatter_scans) device_.scan.finish(h.segment_scan, n);

  const size_t merged = l - replaced + added;
  check_link_index(merged, "the merged links", kCoarserHierarchyAdvice);
  device_.grow([&] { return h.reserve_next_links(device_.runtime, merged); });
  using Scatter = ScatterMerged;
  k.scatter_merged.set<Scatter::link_count>(cl_int(l))
      .set<Scatter::segment_totals>(segment_totals)
      .set<Scatter::segment_blocks>(cl_int(scatter_scans ? segment_blocks : 0))
      .set<Scatter::node_count>(cl_int(n))
      .set<Scatter::added_count>(cl_int(added))
      .set_from(AsLinks(h.links))
      .set_from(AsNextLinks(h.next_links));
  device_.launch(k.scatter_merged, std::max({l, added, n + 1}));
  if (added > 0) {
    k.order_arrivals.set<OrderArrivals::added_count>(cl_int(added))
        .set_from(AsNextLinks(h.next_links));
    device_.launch(k.order_arrivals, added);
  }
  std::swap(h.links, h.next_links);
  std::swap(h.link_begin, h.next_begin);
  std::swap(h.link_count_of, h.next_count);
  h.link_count = merged;
  device_.grow([&] { return h.reserve_links(device_.runtime, merged); });
}

}  // namespace radiosity
