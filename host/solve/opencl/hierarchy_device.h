// What every phase of the hierarchical solve on the device works on: the runtime, the
// hierarchy's arrays, its kernels and the round's counts, the few buffers the phases pass
// between them, and the tallies of growth and bytes transferred.
#pragma once

#include <algorithm>
#include <string>
#include <utility>

#include "cl/runtime.h"
#include "solve/opencl/device_array.h"
#include "solve/opencl/device_bvh.h"
#include "solve/opencl/device_hierarchy.h"
#include "solve/opencl/device_scan.h"
#include "solve/opencl/hierarchy_kernels.h"
#include "solve/opencl/kernel_setup.h"
#include "solve/opencl/phase_timer.h"
#include "solve/opencl/round_counts.h"
#include "solve/settings.h"
#include "visibility/bvh.h"

namespace radiosity {

// Work-items for `count` of a launch, rounded up to whole groups (one group for none).
inline size_t groups_for(size_t count) {
  return round_up(std::max<size_t>(count, 1), kGroupSize);
}

// Unless told otherwise, the arrays start at this share of the device's memory.
inline constexpr size_t kStartingMemoryShare = 1024;

// A count as a kernel's int argument, at most INT_MAX.
cl_int clamped(size_t count);

// The kernels index links, candidates and added links by int: `count` of `what` must fit
// (else InputError with `advice`).
void check_link_index(size_t count, const std::string& what, const std::string& advice);

// A set of links under the names a kernel gives the arrays of one of the sets it takes
// (BoundKernel::set_from): PREFIX_receivers, PREFIX_senders, ...
#define NAMED_LINK_SET(Name, prefix)                   \
  struct Name {                                        \
    explicit Name(const DeviceLinks& links)            \
        : prefix##receivers(links.receivers),          \
          prefix##senders(links.senders),              \
          prefix##form_factors(links.form_factors),    \
          prefix##visibilities(links.visibilities),    \
          prefix##decisions(links.decisions) {}        \
    const DeviceArray<cl_int>& prefix##receivers;      \
    const DeviceArray<cl_int>& prefix##senders;        \
    const DeviceArray<cl_float>& prefix##form_factors; \
    const DeviceArray<cl_float>& prefix##visibilities; \
    const DeviceArray<cl_uchar>& prefix##decisions;    \
  }
NAMED_LINK_SET(AsLinks, link_);
NAMED_LINK_SET(AsNextLinks, next_);
NAMED_LINK_SET(AsCandidates, candidate_);
#undef NAMED_LINK_SET

struct HierarchyDevice {
  // `bvh` null: nothing occludes (no rays).
  HierarchyDevice(ClRuntime& runtime, const PolygonBvh* bvh, const SolveSettings& settings,
                  size_t root_count);
  HierarchyDevice(const HierarchyDevice&) = delete;
  HierarchyDevice& operator=(const HierarchyDevice&) = delete;

  // Runs a reserve (which returns whether any array moved), counting the moves and the host
  // time they take (allocation of the larger buffers, the copies enqueued).
  template <typename Reserve>
  void grow(Reserve reserve) {
    host_timed(runtime, "grow", [&] { growths += reserve(); });
  }

  // The first `count` values of `array` (a DeviceArray or DeviceBuffer) set to `value`,
  // profiled as "fill".
  template <typename Array>
  void fill(const Array& array, typename Array::value_type value, size_t count) {
    using T = typename Array::value_type;
    if (count == 0) return;
    if (!runtime.profiling()) {
      CL_CHECK(runtime.queue().enqueueFillBuffer(array.buffer(), value, 0, count * sizeof(T)));
      return;
    }
    cl::Event event;
    CL_CHECK(runtime.queue().enqueueFillBuffer(array.buffer(), value, 0, count * sizeof(T),
                                               nullptr, &event));
    runtime.profiler().record("fill", event);
  }

  // The bytes moved between host and device since the last take.
  long long take_transferred() { return static_cast<long long>(std::exchange(transferred, 0)); }

  // Launches `kernel` over `count` work-items (rounded up to groups), its arguments that name
  // an array of the hierarchy, an array or value of this or an array of the BVH set to it unless
  // set otherwise since its last launch.
  template <typename Kernel>
  void launch(Kernel& kernel, size_t count) {
    kernel.set_from(h).set_from(*this).set_from(bvh);
    kernel.launch(runtime, groups_for(count));
  }

  ClRuntime& runtime;
  const cl_int root_count;
  // How a candidate's F is computed and how many rays its V takes (FORM_FACTOR_SETTING_ARGS).
  const cl_int form_factor_kind, receiver_samples;
  const cl_int rays;  // 0 without a BVH
  const DeviceBvh bvh;
  DeviceScan scan;
  DeviceHierarchy h;
  HierarchyKernels kernels;
  size_t transferred = 0;
  int growths = 0;
  DeviceBuffer<cl_uint> round_counts;  // the refine round's counts (round_counts.h)
  RoundCountsReader round_reader;
  DeviceBuffer<cl_uint> level_fill;  // a counter per level for pull_leaves' listing
  DeviceBuffer<cl_float4> ambient_scale;  // the ambient step's scale per channel
  DeviceBuffer<cl_float> radiated_power;  // sum A B, the scale of the oracle's thresholds
};

}  // namespace radiosity
