// DeviceRefine: the refine rounds of an iteration on the device (kernels/hierarchy_refine.cl and
// hierarchy_links.cl): the oracle, the splits and the replacements of refined links, with one
// read of the round's counts per round and the next round enqueued behind it.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

#include "solve/opencl/round_counts.h"
#include "solve/settings.h"
#include "solve/solution.h"

namespace radiosity {

struct HierarchyDevice;

// Replacements per work-group of the kernel that makes and settles a round's replacements
// (replace_links) in a launch over `bound` of them: 16 work-items cast each one's rays, so 16 per
// group of 256, doubled up to 256 (one per work-item, for the form factors) while the groups
// still number `groups_per_unit` per compute unit; 0: 16 always.
size_t replacements_per_group(size_t bound, int groups_per_unit, unsigned compute_units);

class DeviceRefine {
 public:
  // The thresholds as the CPU solver derives them, from the settings and the roots' total area.
  // Throws InputError for a max_depth or replacement groups out of range.
  DeviceRefine(HierarchyDevice& device, const HierarchicalSettings& settings, double total_area);

  // The oracle on every link (the first round of an iteration), which also scans the links'
  // kept flags by blocks for the merge, and the read of its counts, which brings the change of
  // B of the iteration before; the round's splits and replacements go behind the read.
  RoundCounts decide_all();
  // Only the read: the change of B, when no iteration follows.
  RoundCounts read_change();

  // What an iteration's rounds leave for the merge: the links the first round replaced and the
  // links the rounds added.
  struct LinkChanges {
    size_t replaced = 0, added = 0;
  };
  // Refine rounds until the oracle keeps every link, from the counts of the iteration's first
  // round (decide_all). Each round decides the next; one read per round: the links refined, the
  // leaves to split, the links added so far and the level sizes.
  LinkChanges rounds(IterationStats& stats, RoundCounts counts);

  // The children that the first round of an iteration that did not come made behind the read:
  // their parents are leaves again (the node count never counted them). Only the tree, which
  // the result reads: the level sizes, flags and counts on the device stay as that round left
  // them, and nothing reads them after the solve.
  void discard_splits(const RoundCounts& counts);

  // A new solve of the hierarchy a converged one left (live mode, after discard_splits): the
  // flags, split counts, arrivals and round counts that the discarded round's oracle left are
  // cleared, the level sizes set to `level_sizes` (the nodes per level, roots first).
  void restart(const std::vector<size_t>& level_sizes);

  // The leaves split so far.
  long long splits() const { return splits_; }

 private:
  // The refinement thresholds, named as ORACLE_ARGS names them: the power thresholds as
  // fractions of the radiated power (which sum_radiated_power keeps on the device), the area in
  // the scene's units.
  struct Thresholds {
    cl_float eps = 0.0f;
    cl_float shadow_eps = 0.0f;
    cl_float min_area = 0.0f;
    cl_int max_depth = 0;
  };

  // The one read of a round, with the next round behind it (over `refined_bound` refined links)
  // or not.
  RoundCounts read_round_counts(bool round_behind, size_t refined_bound);
  // The oracle's arguments (ORACLE_ARGS) besides the node arrays: its thresholds, and the split
  // counts and counters of the round it decides.
  template <typename Kernel>
  void bind_oracle(Kernel& kernel, const DeviceArray<cl_uint>& split_counts, cl_int counters);
  void split_nodes(size_t node_room);
  void evaluate_replacements(size_t refined_bound, size_t nodes_before, size_t node_room);
  void next_round();
  void retreat_round(bool refined_from_links);
  void swap_round_pairs();

  HierarchyDevice& device_;
  Thresholds limits_;
  int replacement_groups_per_unit_;
  long long splits_ = 0;
  // The rounds so far: the one being decided counts on counters_of(round_), h.split_counts and
  // h.refined_links.
  long long round_ = 0;
  // What the last read enqueued behind it: the splits, the replacements.
  bool split_behind_read_ = false, replacements_behind_read_ = false;
  // Whether the next replacements replace links of the iteration's links (its first round) or
  // of the round before's candidates.
  bool refined_from_links_ = true;
  // A bound on the links the iteration's rounds have added, counting those enqueued.
  size_t added_bound_ = 0;
  // The bound of refined links over which the next iteration's first round goes behind its
  // read (at first all links).
  size_t first_round_guess_ = std::numeric_limits<size_t>::max();
};

}  // namespace radiosity
