// The counts a refine round keeps on the device for the host (kernels/hierarchy_oracle.cl), and
// the host's one read of them per round.
#pragma once

#include <string>
#include <vector>

#include "cl/pinned_host_memory.h"
#include "cl/runtime.h"
#include "solve/opencl/device_array.h"
#include "solve/opencl/hierarchy_kernels.h"
#include "solve/settings.h"

namespace radiosity {

// What the host reads of a round's counts (the level sizes kept aside), and the change of B the
// iteration before left with them.
struct RoundCounts {
  size_t refined = 0, splits = 0, added = 0;
  double change = 0.0;
};

class RoundCountsReader {
 public:
  // Levels the per-level lists hold: roots and kMaxDepthLimit levels below, rounded up.
  static constexpr int kMaxLevels = 16;
  static_assert(kMaxDepthLimit < kMaxLevels);
  // The layout: the links the iteration's rounds added at 2, the change of B (a float) at 3, the
  // level sizes, and three pairs of counters (links refined, leaves to split) that rounds take
  // in turn, at 0 and after the level sizes.
  static constexpr int kAddedAt = 2;
  static constexpr int kChangeAt = 3;
  static constexpr int kLevelsAt = 4;
  static constexpr int kCounterPairs = 3;
  static constexpr int kCountersAt[kCounterPairs] = {0, kLevelsAt + kMaxLevels,
                                                     kLevelsAt + kMaxLevels + 2};
  static constexpr int kCount = kLevelsAt + kMaxLevels + 4;

  // The -D defines that give the kernels the layout.
  static std::string layout_options();
  // The pair of counters that round `round` counts its refined links and leaves to split on.
  static cl_int counters_of(long long round) { return kCountersAt[round % kCounterPairs]; }

  // Reads `counts` (kCount values), which it starts with the roots' level; with `read_queue`
  // (HierarchicalSettings::device_read_queue) copy_round_counts copies them for each read, which
  // goes on the runtime's read queue. Each read's bytes are added to `transferred`.
  RoundCountsReader(ClRuntime& runtime, const DeviceBuffer<cl_uint>& counts,
                    BoundKernel<CopyRoundCounts>& copy, bool read_queue, size_t root_count,
                    size_t& transferred);
  // The read, if one is in flight, ends before the memory it writes goes.
  ~RoundCountsReader();
  RoundCountsReader(const RoundCountsReader&) = delete;
  RoundCountsReader& operator=(const RoundCountsReader&) = delete;

  // The counts as a solve starts them: no links counted or added, no change, and
  // `level_sizes` (the nodes per level, the roots' first).
  void restart(const std::vector<size_t>& level_sizes);

  // Enqueues the read, flushed at once, so that the device reads as soon as the round's kernels
  // end, not once the host has enqueued what goes behind the read (OpenCL issues commands at a
  // flush). Then the host may enqueue more work before finish().
  void start();
  // Waits for the read: the counts, of the pair at `counters`; keeps the level sizes.
  RoundCounts finish(cl_int counters);
  // The node count of each level from the last read (zero past the deepest).
  const std::vector<cl_uint>& level_sizes() const { return level_sizes_; }

 private:
  ClRuntime& runtime_;
  const DeviceBuffer<cl_uint>& counts_;
  BoundKernel<CopyRoundCounts>& copy_;
  // With the read queue, what its reads read.
  DeviceBuffer<cl_uint> copied_;
  bool read_queue_;
  size_t& transferred_;
  PinnedHostMemory read_memory_;
  cl::Event read_;
  std::vector<cl_uint> level_sizes_;
};

}  // namespace radiosity
