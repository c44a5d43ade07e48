// The initial linking of the roots on the device, a slice of receivers at a time.
#include "solve/opencl/device_root_links.h"

#include <algorithm>

#include "solve/opencl/hierarchy_device.h"

namespace radiosity {

namespace {

// The least root pairs of a slice unless asked otherwise (or than the share of the device's
// memory the arrays start from holds): the slices' reads and launches stay few beside their work
// where the candidate arrays start small.
constexpr size_t kLeastRootSlicePairs = size_t(1) << 20;

// F and V of the root pairs [0, count) in the candidate arrays.
void evaluate_root_pairs(HierarchyDevice& device, size_t count) {
  const DeviceLinks& candidates = device.h.candidates;
  auto& form_factors = device.kernels.candidate_form_factors;
  form_factors.set<CandidateFormFactors::count>(cl_int(count))
      .set_from(AsCandidates(candidates))
      .set_from(candidates);
  device.launch(form_factors, count);
  if (device.rays == 0) return;
  auto& visibility = device.kernels.candidate_visibility;
  visibility.set<CandidateVisibility::count>(cl_int(count))
      .set<CandidateVisibility::rays>(device.rays)
      .set_from(AsCandidates(candidates))
      .set_from(candidates);
  // kRayLanes work-items cast each candidate's rays.
  device.launch(visibility, count * kRayLanes);
}

// The links of receivers [first, first + receivers) with every root, after those of the slices
// before; one read (their number, to make room for them).
void link_root_slice(HierarchyDevice& device, size_t first, size_t receivers) {
  DeviceHierarchy& h = device.h;
  HierarchyKernels& k = device.kernels;
  const AsCandidates candidates(h.candidates);
  const size_t pairs = receivers * static_cast<size_t>(device.root_count);
  device.grow([&] { return h.reserve_root_pairs(device.runtime, pairs); });
  k.make_root_pairs.set<MakeRootPairs::first_receiver>(cl_int(first))
      .set<MakeRootPairs::receiver_count>(cl_int(receivers))
      .set_from(candidates);
  device.launch(k.make_root_pairs, pairs);
  evaluate_root_pairs(device, pairs);
  k.flag_surviving.set<FlagSurviving::count>(cl_int(pairs))
      .set<FlagSurviving::flags>(h.candidate_flags)
      .set_from(candidates);
  device.launch(k.flag_surviving, pairs);
  device.scan(h.candidate_flags, h.candidate_slots, pairs);
  cl_uint links = 0;
  CL_CHECK(device.runtime.queue().enqueueReadBuffer(h.candidate_slots, CL_TRUE,
                                                    pairs * sizeof(cl_uint), sizeof links, &links));
  device.transferred += sizeof links;
  const size_t base = h.link_count;
  check_link_index(base + links, "the roots' links",
                   "the scene has too many polygons that see each other");
  device.grow([&] { return h.reserve_links(device.runtime, base + links); });
  k.compact_root_links.set<CompactRootLinks::count>(cl_int(pairs))
      .set<CompactRootLinks::link_base>(cl_int(base))
      .set<CompactRootLinks::slots>(h.candidate_slots)
      .set_from(candidates)
      .set_from(AsLinks(h.links));
  device.launch(k.compact_root_links, pairs);
  k.place_root_segments.set<PlaceRootSegments::first_receiver>(cl_int(first))
      .set<PlaceRootSegments::receiver_count>(cl_int(receivers))
      .set<PlaceRootSegments::link_base>(cl_int(base))
      .set<PlaceRootSegments::slots>(h.candidate_slots);
  device.launch(k.place_root_segments, receivers + 1);
  h.link_count = base + links;
}

}  // namespace

long long link_roots(HierarchyDevice& device, size_t slice_pairs) {
  DeviceHierarchy& h = device.h;
  const size_t root_count = static_cast<size_t>(device.root_count);
  const size_t least_pairs =
      std::min(kLeastRootSlicePairs,
               device.runtime.device().global_memory / kStartingMemoryShare / h.root_pair_bytes());
  const size_t pairs = slice_pairs > 0 ? slice_pairs : std::max(h.candidate_room(), least_pairs);
  const size_t receivers_per_slice = std::max<size_t>(1, pairs / std::max<size_t>(root_count, 1));
  h.link_count = 0;
  for (size_t first = 0; first < root_count; first += receivers_per_slice) {
    link_root_slice(device, first, std::min(receivers_per_slice, root_count - first));
  }
  return static_cast<long long>(h.link_count);
}

}  // namespace radiosity
