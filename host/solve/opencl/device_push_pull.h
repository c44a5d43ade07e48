// DevicePushPull: an iteration's solve over the links on the device (kernels/hierarchy_solve.cl):
// the gather, then push/pull level by level, the ambient step and the radiated power.
#pragma once

#include <cstddef>
#include <vector>

namespace radiosity {

struct HierarchyDevice;

class DevicePushPull {
 public:
  explicit DevicePushPull(HierarchyDevice& device) : device_(device) {}

  // Bg of every node from its links (8 lanes per node); with `balance_columns` the column sums
  // of hr_column_normalization too.
  void gather(bool balance_columns);

  // Push Bg down and pull B up: the leaves in one launch (which sums the change of B and the
  // ambient step's sums over its groups, and files the nodes by level when the node count
  // changed), then the interior nodes two levels per launch from the deepest, and the top
  // levels, which hold few nodes, by one work-group, which sums the groups' sums: the change
  // into the round's counts that the next read brings back, the ambient step's scale for
  // add_ambient, which follows, and the radiated power of the result. `balance_columns`: the
  // column scales step towards the column sums (else they stay).
  void push_pull(bool balance_columns);

  // The scene's radiated power from the roots' B, for the oracle's next decisions.
  void sum_radiated_power();

  // The levels below the roots as the last listing found them, and the nodes of each.
  int depth() const;
  const std::vector<size_t>& level_sizes() const { return level_size_; }

 private:
  // The levels' places in the per-level node lists (which pull_leaves files), from the level
  // sizes the last round read.
  void list_levels();

  HierarchyDevice& device_;
  size_t levels_listed_for_ = 0;  // the node count the lists were made for
  std::vector<size_t> level_first_, level_size_;
};

}  // namespace radiosity
