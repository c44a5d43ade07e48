// DevicePushPull: gather, push/pull and the ambient step of an iteration on the device.
#include "solve/opencl/device_push_pull.h"

#include "solve/opencl/hierarchy_device.h"

namespace radiosity {

namespace {

// The top levels of the hierarchy that pull_top_levels pulls by one work-group hold at most
// this many nodes (a few passes of its work-items per level).
constexpr size_t kTopLevelNodes = 2048;

}  // namespace

void DevicePushPull::gather(bool balance_columns) {
  DeviceHierarchy& h = device_.h;
  HierarchyKernels& k = device_.kernels;
  k.gather_links.set<GatherLinks::node_count>(cl_int(h.node_count)).set_from(h.links);
  device_.launch(k.gather_links, h.node_count * kGatherLanes);
  if (!balance_columns) return;
  k.sum_columns.set<SumColumns::link_count>(cl_int(h.link_count)).set_from(h.links);
  device_.launch(k.sum_columns, h.link_count);
}

void DevicePushPull::push_pull(bool balance_columns) {
  HierarchyKernels& k = device_.kernels;
  const size_t n = device_.h.node_count;
  const bool list = levels_listed_for_ != n;
  if (list) {
    list_levels();
    levels_listed_for_ = n;
  }
  k.pull_leaves.set<PullLeaves::node_count>(cl_int(n))
      .set<PullLeaves::balance_columns>(cl_int(balance_columns))
      .set<PullLeaves::list_levels>(cl_int(list));
  device_.launch(k.pull_leaves, n);
  // The deepest level holds only leaves; the interior levels below the top ones go two per
  // launch (not three: the work-items of the top levels would run long).
  size_t top = 0, top_nodes = 0;
  while (top + 1 < level_size_.size() && top_nodes + level_size_[top] <= kTopLevelNodes) {
    top_nodes += level_size_[top++];
  }
  size_t interior = level_size_.empty() ? 0 : level_size_.size() - 1;
  while (interior > top) {
    const bool two = interior - top >= 2;
    const size_t l = interior - (two ? 2 : 1);
    k.pull_level.set<PullLevel::first>(cl_int(level_first_[l]))
        .set<PullLevel::count>(cl_int(level_size_[l]))
        .set<PullLevel::two_levels>(cl_int(two));
    device_.launch(k.pull_level, level_size_[l]);
    interior = l;
  }
  k.pull_top_levels.set<PullTopLevels::top_levels>(cl_int(top))
      .set<PullTopLevels::change_groups>(cl_int(groups_for(n) / kGroupSize))
      .set<PullTopLevels::ambient>(device_.ambient_scale);
  device_.launch(k.pull_top_levels, 1);
  k.add_ambient.set<AddAmbient::node_count>(cl_int(n))
      .set<AddAmbient::ambient>(device_.ambient_scale);
  device_.launch(k.add_ambient, n);
  sum_radiated_power();
}

void DevicePushPull::sum_radiated_power() {
  device_.launch(device_.kernels.sum_radiated_power, 1);
}

int DevicePushPull::depth() const {
  return level_size_.empty() ? 0 : static_cast<int>(level_size_.size()) - 1;
}

void DevicePushPull::list_levels() {
  level_first_.clear();
  level_size_.clear();
  size_t first = 0;
  for (cl_uint size : device_.round_reader.level_sizes()) {
    if (size == 0) break;
    level_first_.push_back(first);
    level_size_.push_back(size);
    first += size;
  }
}

}  // namespace radiosity
