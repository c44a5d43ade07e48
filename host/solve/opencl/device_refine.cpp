// DeviceRefine: an iteration's refine rounds on the device, each read once, the next behind it.
#include "solve/opencl/device_refine.h"

#include <algorithm>
#include <string>
#include <utility>

#include "shared/hierarchy_geometry.h"
#include "solve/opencl/hierarchy_device.h"
#include "util/input_error.h"

namespace radiosity {

namespace {

// Up to this many blocks of split counts, split_nodes sums those before its block itself;
// beyond, their prefix sum comes first (a launch more per round).
constexpr size_t kSplitSummedBlocks = 2048;
static_assert(DeviceHierarchy::kSplitBlock * HR_CHILD_COUNT == kGroupSize,
              "a block of split counts is the nodes of one split_nodes group");
// The least guess of an iteration's first round (hierarchy_links.cl launches over it).
constexpr size_t kFirstRoundGuessFloor = 1024;

}  // namespace

size_t replacements_per_group(size_t bound, int groups_per_unit, unsigned compute_units) {
  size_t per_group = kGroupSize / kRayLanes;
  const size_t enough = static_cast<size_t>(groups_per_unit) * std::max(compute_units, 1u);
  while (groups_per_unit > 0 && per_group < static_cast<size_t>(kGroupSize) &&
         bound / (2 * per_group) >= enough) {
    per_group *= 2;
  }
  return per_group;
}

DeviceRefine::DeviceRefine(HierarchyDevice& device, const HierarchicalSettings& settings,
                           double total_area)
    : device_(device), replacement_groups_per_unit_(settings.device_replacement_groups_per_unit) {
  // The round's counts and the level lists hold kMaxDepthLimit levels below the roots.
  if (settings.max_depth < 0 || settings.max_depth > kMaxDepthLimit) {
    throw InputError("--max-depth", std::to_string(settings.max_depth) + " is not in 0.." +
                                        std::to_string(kMaxDepthLimit));
  }
  if (settings.device_replacement_groups_per_unit < 0) {
    throw InputError("device_replacement_groups_per_unit",
                     std::to_string(settings.device_replacement_groups_per_unit) +
                         " is negative");
  }
  limits_.eps = static_cast<float>(settings.eps);
  limits_.shadow_eps = static_cast<float>(settings.eps * settings.shadow_eps);
  limits_.min_area = static_cast<float>(settings.min_area * total_area);
  limits_.max_depth = settings.max_depth;
}

template <typename Kernel>
void DeviceRefine::bind_oracle(Kernel& kernel, const DeviceArray<cl_uint>& split_counts,
                               cl_int counters) {
  using Sig = typename Kernel::Signature;
  kernel.template set<Sig::split_counts>(split_counts)
      .template set<Sig::counters>(counters)
      .set_from(limits_);
}

RoundCounts DeviceRefine::decide_all() {
  DeviceHierarchy& h = device_.h;
  const size_t l = h.link_count;
  auto& decide = device_.kernels.decide_links;
  decide.set<DecideLinks::link_count>(cl_int(l)).set_from(h.links);
  bind_oracle(decide, h.split_counts, RoundCountsReader::counters_of(round_));
  device_.launch(decide, DeviceScan::blocks(l) * kGroupSize);
  // The first round goes behind the read over a guess of what it refines: twice what the
  // iteration before's first round refined. If the iteration has converged, discard_splits
  // takes back the children it made.
  refined_from_links_ = true;
  added_bound_ = 0;
  const RoundCounts counts = read_round_counts(true, std::min(l, first_round_guess_));
  first_round_guess_ = std::max(kFirstRoundGuessFloor, 2 * counts.refined);
  return counts;
}

RoundCounts DeviceRefine::read_change() { return read_round_counts(false, 0); }

DeviceRefine::LinkChanges DeviceRefine::rounds(IterationStats& stats, RoundCounts counts) {
  DeviceHierarchy& h = device_.h;
  LinkChanges result;
  result.replaced = counts.refined;
  if (result.replaced == 0) return result;
  while (counts.refined > 0) {
    const size_t n = h.node_count;
    const size_t refined = counts.refined, splits = counts.splits;
    ++stats.refine_rounds;

    // Rounds that refine only links of nodes split before make no children.
    const size_t nodes = n + HR_CHILD_COUNT * splits;
    if (splits > 0 && !split_behind_read_) {
      device_.grow([&] { return h.reserve_nodes(device_.runtime, nodes); });
      split_nodes(h.node_room());
    }
    h.node_count = nodes;
    splits_ += static_cast<long long>(splits);

    if (!replacements_behind_read_) {
      const size_t bound = HR_CHILD_COUNT * refined;
      check_link_index(added_bound_ + bound, "a refine round's candidates",
                       kCoarserHierarchyAdvice);
      device_.grow([&] { return h.reserve_candidates(device_.runtime, bound); });
      device_.grow(
          [&] { return h.reserve_added(device_.runtime, added_bound_ + bound, added_bound_); });
      evaluate_replacements(refined, n, h.node_room());
      added_bound_ += bound;
    }
    // The next round refines at most four per link this one refined.
    counts = read_round_counts(true, HR_CHILD_COUNT * refined);
    // The links that survived the round: those added, and those it refined again.
    stats.links_added += static_cast<long long>(counts.added - result.added + counts.refined);
    result.added = counts.added;
  }
  return result;
}

void DeviceRefine::discard_splits(const RoundCounts& counts) {
  if (!split_behind_read_ || counts.splits == 0) return;
  DeviceHierarchy& h = device_.h;
  device_.kernels.undo_splits.set<UndoSplits::node_count>(cl_int(h.node_count));
  device_.launch(device_.kernels.undo_splits, h.node_count);
}

void DeviceRefine::restart(const std::vector<size_t>& level_sizes) {
  DeviceHierarchy& h = device_.h;
  device_.fill(h.split_wanted, cl_uint(0), h.node_count);
  device_.fill(h.arrivals, cl_uint(0), h.node_count);
  device_.fill(h.split_counts, cl_uint(0), h.split_counts.capacity());
  device_.fill(h.next_split_counts, cl_uint(0), h.next_split_counts.capacity());
  device_.round_reader.restart(level_sizes);
  split_behind_read_ = replacements_behind_read_ = false;
  refined_from_links_ = true;
  added_bound_ = 0;
}

// What a read enqueues behind it, for the device to run while the host takes in the counts:
// nothing, or the whole next round (the splits, the replacements evaluated and decided) over a
// bound of refined links, where the candidate and added arrays have room for what the bound
// could need. The kernels check on the device that the round fits the bound and the node
// arrays' room; what did not fit the host does after the read, and a round that refines
// nothing leaves them without effect.
RoundCounts DeviceRefine::read_round_counts(bool round_behind, size_t refined_bound) {
  DeviceHierarchy& h = device_.h;
  // The pair the last oracle counted on (the next round behind the read counts on the one
  // after it).
  const cl_int counters = RoundCountsReader::counters_of(round_);
  const size_t n = h.node_count;
  const bool from_links = refined_from_links_;
  device_.round_reader.start();
  bool splits_launched = false, replacements_launched = false;
  size_t node_room = 0;
  if (round_behind) {
    const size_t bound = HR_CHILD_COUNT * refined_bound;
    // As the kernels see it (clamped), so that the host's test below is theirs.
    node_room = static_cast<size_t>(clamped(h.node_room()));
    split_nodes(node_room);
    splits_launched = true;
    if (bound <= h.candidate_room() && added_bound_ + bound <= h.added_room()) {
      evaluate_replacements(refined_bound, n, node_room);
      replacements_launched = true;
    }
  }
  host_timed(device_.runtime, "flush", [&] { CL_CHECK(device_.runtime.queue().flush()); });
  const RoundCounts counts = device_.round_reader.finish(counters);
  // What the kernels behind the read did: the tests of splits_fit and candidate_count.
  const bool children_made =
      counts.splits == 0 || n + HR_CHILD_COUNT * counts.splits <= node_room;
  split_behind_read_ = splits_launched && children_made;
  replacements_behind_read_ =
      replacements_launched && children_made && counts.refined <= refined_bound;
  if (replacements_launched && !replacements_behind_read_) retreat_round(from_links);
  added_bound_ = counts.added + (replacements_behind_read_ ? HR_CHILD_COUNT * counts.refined : 0);
  return counts;
}

// The children of the leaves the round's oracle flagged (at node_count + 4 slot), numbered from
// the flags' counts per block (the counts' prefix sum first when the blocks are more than
// split_nodes sums itself); nothing when the round's counters count no leaf to split or the
// children would not fit `node_room`.
void DeviceRefine::split_nodes(size_t node_room) {
  DeviceHierarchy& h = device_.h;
  const size_t n = h.node_count;
  // One group per block that holds a node of [0, n): ceil(n / kSplitBlock). (The counts'
  // arrays are sized by split_blocks(), which covers node n as well.)
  const size_t groups = groups_for(HR_CHILD_COUNT * n) / kGroupSize;
  const bool offsets_given = groups > kSplitSummedBlocks;
  if (offsets_given) device_.scan(h.split_counts, h.split_offsets, groups);
  using Split = SplitNodes;
  auto& split = device_.kernels.split_nodes;
  split.set<Split::node_count>(cl_int(n))
      .set<Split::node_room>(clamped(node_room))
      .set<Split::counters>(RoundCountsReader::counters_of(round_))
      .set<Split::offsets_given>(cl_int(offsets_given));
  device_.launch(split, HR_CHILD_COUNT * n);
}

// The four replacements of each link the round refined (the kernel reads how many from the
// round's counts, and does nothing if more than `refined_bound` or if the round's children did
// not fit `node_room` beside the `nodes_before`), their pairs, F and V, and the oracle on those
// that survive: kept ones join the iteration's added links, refined ones make the next round,
// counted on the next pair of counters and split counts. The refined links are the iteration's
// links in its first round, the round before's candidates later. The candidate and added arrays
// must have room for four per link of the bound. The host's state moves on to the next round
// (retreat_round takes it back when the kernel did nothing).
void DeviceRefine::evaluate_replacements(size_t refined_bound, size_t nodes_before,
                                         size_t node_room) {
  DeviceHierarchy& h = device_.h;
  const size_t bound = HR_CHILD_COUNT * refined_bound;
  const DeviceLinks& refined = refined_from_links_ ? h.links : h.refined_candidates;
  const DeviceLinks& candidates = h.candidates;
  const size_t per_group = replacements_per_group(bound, replacement_groups_per_unit_,
                                                  device_.runtime.device().compute_units);
  using Replace = ReplaceLinks;
  auto& replace = device_.kernels.replace_links;
  replace.set<Replace::bound>(cl_int(bound))
      .set<Replace::per_group>(cl_int(per_group))
      .set<Replace::refined_at>(RoundCountsReader::counters_of(round_))
      .set<Replace::node_count>(cl_int(nodes_before))
      .set<Replace::node_room>(clamped(node_room))
      .set<Replace::spent_counters>(RoundCountsReader::counters_of(round_ + 2))
      .set<Replace::spent_split_counts>(h.split_counts)
      .set<Replace::refined_decisions>(refined.decisions)
      .set<Replace::refined_slots>(h.refined_links)
      .set<Replace::decisions>(candidates.decisions)
      // The next round's: those the oracle refines, the leaves they split.
      .set<Replace::refined_links>(h.next_refined_links)
      .set_from(refined)
      .set_from(AsCandidates(candidates));
  bind_oracle(replace, h.next_split_counts, RoundCountsReader::counters_of(round_ + 1));
  const size_t groups = (std::max<size_t>(bound, 1) + per_group - 1) / per_group;
  device_.launch(replace, groups * kGroupSize);
  next_round();
  refined_from_links_ = false;
}

// The round's state handed on: these candidates, the slots that name those refined and the
// split counts of the leaves they split are what the next round works from.
void DeviceRefine::next_round() {
  swap_round_pairs();
  ++round_;
}

// Takes the host's state back to the round before evaluate_replacements, whose kernel found
// that the round did not fit and did nothing.
void DeviceRefine::retreat_round(bool refined_from_links) {
  swap_round_pairs();
  --round_;
  refined_from_links_ = refined_from_links;
}

// The arrays that a round and the next take in turn.
void DeviceRefine::swap_round_pairs() {
  DeviceHierarchy& h = device_.h;
  std::swap(h.candidates, h.refined_candidates);
  std::swap(h.refined_links, h.next_refined_links);
  std::swap(h.split_counts, h.next_split_counts);
}

}  // namespace radiosity
