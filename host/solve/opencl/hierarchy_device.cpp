// HierarchyDevice: the device state the hierarchical solve's phases share.
#include "solve/opencl/hierarchy_device.h"

#include <limits>

#include "solve/opencl/device_merge.h"
#include "util/input_error.h"

namespace radiosity {

namespace {

// group_options and the layouts the hierarchical kernels are built for.
std::string hierarchy_options() {
  return group_options() + RoundCountsReader::layout_options() +
         " -DSCATTER_SCANNED_BLOCKS=" + std::to_string(DeviceMerge::kScatterScannedBlocks);
}

}  // namespace

cl_int clamped(size_t count) {
  return cl_int(std::min<size_t>(count, std::numeric_limits<cl_int>::max()));
}

void check_link_index(size_t count, const std::string& what, const std::string& advice) {
  constexpr int kLargest = std::numeric_limits<cl_int>::max();
  if (count <= static_cast<size_t>(kLargest)) return;
  throw InputError("opencl", what + " number " + std::to_string(count) +
                                 ", more than the device's int indices reach (" +
                                 std::to_string(kLargest) + "); " + advice);
}

HierarchyDevice::HierarchyDevice(ClRuntime& runtime, const PolygonBvh* bvh,
                                 const SolveSettings& settings, size_t root_count)
    : runtime(runtime),
      root_count(static_cast<cl_int>(root_count)),
      form_factor_kind(static_cast<int>(settings.form_factor.kind)),
      receiver_samples(settings.form_factor.receiver_samples),
      rays(bvh ? settings.visibility_rays : 0),
      bvh(runtime, bvh),
      scan(runtime),
      h(runtime),
      kernels(runtime, hierarchy_options()),
      round_counts(runtime, RoundCountsReader::kCount, "refine round counts"),
      round_reader(runtime, round_counts, kernels.copy_round_counts,
                   settings.hierarchical.device_read_queue, this->root_count, transferred),
      level_fill(runtime, RoundCountsReader::kMaxLevels, "level list counters"),
      ambient_scale(runtime, 1, "ambient step"),
      radiated_power(runtime, 1, "radiated power") {
  // The buffers growth replaced go when the budget releases them, not when their kernels next
  // set those arguments.
  h.budget.before_release = [this] {
    kernels.forget_arguments();
    scan.forget_arguments();
  };
  fill(level_fill, cl_uint(0), RoundCountsReader::kMaxLevels);
}

}  // namespace radiosity
