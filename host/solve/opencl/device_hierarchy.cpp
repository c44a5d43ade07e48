// DeviceHierarchy: the nodes and links of hierarchical radiosity in device buffers.
#include "solve/opencl/device_hierarchy.h"

#include <algorithm>
#include <initializer_list>
#include <utility>

#include "shared/hierarchy_geometry.h"
#include "solve/opencl/device_scan.h"
#include "solve/opencl/device_upload.h"
#include "util/byte_format.h"
#include "util/input_error.h"
#include "util/memory_budget.h"

namespace radiosity {

namespace {

template <typename T>
void write(ClRuntime& runtime, DeviceArray<T>& array, const std::vector<T>& values,
           size_t& bytes_uploaded) {
  const size_t bytes = values.size() * sizeof(T);
  if (bytes == 0) return;
  CL_CHECK(runtime.queue().enqueueWriteBuffer(array.buffer(), CL_TRUE, 0, bytes, values.data()));
  bytes_uploaded += bytes;
}

// The bytes an element takes in all of `arrays`.
size_t element_bytes(std::initializer_list<const GrowingBuffer*> arrays) {
  size_t bytes = 0;
  for (const GrowingBuffer* array : arrays) bytes += array->element_bytes();
  return bytes;
}

}  // namespace

DeviceLinks::DeviceLinks(const std::string& what, DeviceMemoryBudget& budget)
    : receivers(what + " receivers", budget),
      senders(what + " senders", budget),
      form_factors(what + " form factors", budget),
      visibilities(what + " visibilities", budget),
      decisions(what + " decisions", budget) {}

DeviceHierarchy::DeviceHierarchy(ClRuntime& runtime)
    : corners("node corners", budget, 4),
      corner_counts("node corner counts", budget),
      normals("node normals", budget),
      centroids("node centroids", budget),
      areas("node areas", budget),
      surfaces("node surfaces", budget),
      reflectance("node reflectance", budget),
      emission("node emission", budget),
      radiosity("node radiosity", budget),
      gathered("node gathered radiosity", budget),
      parents("node parents", budget),
      first_child("node children", budget),
      levels("node levels", budget),
      scene_form_factors("node scene form factors", budget),
      linked_form_factors("node linked form factors", budget),
      ambient_gains("node ambient gains", budget),
      sent("node sent radiosity", budget),
      sent_gains("node sent ambient gains", budget),
      column_sums("node column sums", budget),
      link_begin("node link segments", budget),
      link_count_of("node link segments", budget),
      next_begin("node link segments", budget),
      next_count("node link segments", budget),
      segment_scan("node link segments", budget),
      split_wanted("split flags", budget),
      arrivals("arrivals per node", budget),
      level_nodes("level lists", budget),
      change_sums("per-node change", budget),
      split_counts("split counts", budget),
      next_split_counts("split counts", budget),
      split_offsets("split counts", budget),
      links("link", budget),
      next_links("link", budget),
      refined_links("refined links", budget),
      next_refined_links("refined links", budget),
      kept_scan("kept links", budget),
      kept_totals("kept links", budget),
      merge_order("merge order", budget),
      candidates("candidate link", budget),
      refined_candidates("candidate link", budget),
      candidate_flags("candidate links", budget),
      candidate_slots("candidate links", budget),
      added_receivers("added links", budget),
      added_senders("added links", budget),
      added_form_factors("added links", budget),
      added_visibilities("added links", budget),
      arrival_numbers("added links", budget) {
  const DeviceEntry& device = runtime.device();
  budget.limit = device.global_memory;
  budget.refuse = [this, name = device.name, total = device.global_memory](
                      size_t needed, const std::string& what) {
    const std::string has = ", but " + name + " has " + format_bytes(static_cast<double>(total));
    const std::string bytes = format_bytes(static_cast<double>(needed));
    if (node_count == 0) {
      throw InputError("opencl", "the hierarchy's starting arrays need " + bytes +
                                     " of device memory for its " + what + has);
    }
    throw InputError("opencl", "the hierarchy of " + std::to_string(node_count) + " nodes and " +
                                   std::to_string(link_count) + " links needs " + bytes +
                                   " of device memory to grow its " + what + has + "; " +
                                   kCoarserHierarchyAdvice);
  };
}

void DeviceHierarchy::upload_roots(ClRuntime& runtime, const Hierarchy& roots) {
  const size_t n = roots.size();
  reserve_nodes(runtime, n);
  std::vector<cl_float4> corner_values, normal_values, centroid_values, rho, e, b, gains, sends,
      sent_gain_values;
  std::vector<cl_uint> column_values(n, 0u);
  std::vector<cl_int> count_values, surface_values, parent_values, child_values, level_values;
  std::vector<cl_float> area_values, scene_values;
  for (size_t i = 0; i < n; ++i) {
    const int count = roots.corner_count[i];
    for (int k = 0; k < 4; ++k)
      corner_values.push_back(float4_of(roots.corners[i][std::min(k, count - 1)]));
    count_values.push_back(count);
    normal_values.push_back(float4_of(roots.normal[i]));
    centroid_values.push_back(float4_of(roots.centroid[i]));
    area_values.push_back(static_cast<float>(roots.area[i]));
    scene_values.push_back(static_cast<float>(roots.scene_form_factor[i]));
    surface_values.push_back(roots.surface[i]);
    rho.push_back(float4_of(roots.reflectance[i]));
    e.push_back(float4_of(roots.emission[i]));
    b.push_back(float4_of(roots.radiosity[i]));
    // The roots' row, own and column scales start at 1, their ambient gains at 0.
    gains.push_back({{0.0f, 0.0f, 0.0f, static_cast<float>(roots.row_scale[i])}});
    cl_float4 sends_value = float4_of(roots.sent[i]);
    sends_value.s[3] = static_cast<float>(roots.sent_scale[i]);
    sends.push_back(sends_value);
    cl_float4 sent_gain_value = float4_of(roots.sent_gain[i]);
    sent_gain_value.s[3] = static_cast<float>(roots.own_scale[i]);
    sent_gain_values.push_back(sent_gain_value);
    parent_values.push_back(roots.parent[i]);
    child_values.push_back(roots.first_child[i]);
    level_values.push_back(roots.level[i]);
  }
  size_t& bytes = bytes_uploaded;
  write(runtime, corners, corner_values, bytes);
  write(runtime, corner_counts, count_values, bytes);
  write(runtime, normals, normal_values, bytes);
  write(runtime, centroids, centroid_values, bytes);
  write(runtime, areas, area_values, bytes);
  write(runtime, surfaces, surface_values, bytes);
  write(runtime, reflectance, rho, bytes);
  write(runtime, emission, e, bytes);
  write(runtime, radiosity, b, bytes);
  write(runtime, parents, parent_values, bytes);
  write(runtime, first_child, child_values, bytes);
  write(runtime, levels, level_values, bytes);
  write(runtime, scene_form_factors, scene_values, bytes);
  write(runtime, ambient_gains, gains, bytes);
  write(runtime, sent, sends, bytes);
  write(runtime, sent_gains, sent_gain_values, bytes);
  write(runtime, column_sums, column_values, bytes);
  node_count = n;
}

size_t DeviceHierarchy::upload_root_materials(ClRuntime& runtime, const Hierarchy& roots) {
  std::vector<cl_float4> rho, e;
  for (int r = 0; r < roots.root_count; ++r) {
    rho.push_back(float4_of(roots.reflectance[r]));
    e.push_back(float4_of(roots.emission[r]));
  }
  size_t bytes = 0;
  write(runtime, reflectance, rho, bytes);
  write(runtime, emission, e, bytes);
  return bytes;
}

size_t DeviceHierarchy::split_blocks(size_t nodes) { return nodes / kSplitBlock + 1; }

bool DeviceHierarchy::reserve_nodes(ClRuntime& runtime, size_t count) {
  const size_t n = node_count;
  // Growth comes between the round's decisions and its splits: the split counts are kept, and
  // the blocks beyond them start at zero (the oracle only adds to them). The two arrays may
  // differ in capacity (growth near the budget claims only what is needed).
  DeviceArray<cl_uint>* const counts[] = {&split_counts, &next_split_counts};
  const size_t counted_blocks[] = {split_counts.capacity(), next_split_counts.capacity()};
  const bool moved =
      reserve_together(runtime, {{&corners, count, n},
                                 {&corner_counts, count, n},
                                 {&normals, count, n},
                                 {&centroids, count, n},
                                 {&areas, count, n},
                                 {&surfaces, count, n},
                                 {&reflectance, count, n},
                                 {&emission, count, n},
                                 {&radiosity, count, n},
                                 {&gathered, count, n},
                                 {&parents, count, n},
                                 {&first_child, count, n},
                                 {&levels, count, n},
                                 {&scene_form_factors, count, n},
                                 {&linked_form_factors, count, n},
                                 {&ambient_gains, count, n},
                                 {&sent, count, n},
                                 {&sent_gains, count, n},
                                 {&column_sums, count, n},
                                 {&link_count_of, count, n},
                                 {&split_wanted, count, n},
                                 {&arrivals, count, n},
                                 {&link_begin, count + 1, n},
                                 {&next_count, count, 0},
                                 {&level_nodes, count, 0},
                                 {&change_sums, count, 0},
                                 {&next_begin, count + 1, 0},
                                 {&segment_scan, count + 1, 0},
                                 {&split_counts, split_blocks(count), counted_blocks[0]},
                                 {&next_split_counts, split_blocks(count), counted_blocks[1]},
                                 {&split_offsets, split_blocks(count) + 1, 0}});
  for (int k = 0; k < 2; ++k) {
    const size_t blocks = counts[k]->capacity();
    if (blocks > counted_blocks[k]) {
      CL_CHECK(runtime.queue().enqueueFillBuffer(counts[k]->buffer(), cl_uint(0),
                                                 counted_blocks[k] * sizeof(cl_uint),
                                                 (blocks - counted_blocks[k]) * sizeof(cl_uint)));
    }
  }
  return moved;
}

std::array<const GrowingBuffer*, 25> DeviceHierarchy::per_node_arrays() const {
  return {&corners,       &corner_counts,      &normals,             &centroids,
          &areas,         &surfaces,           &reflectance,         &emission,
          &radiosity,     &gathered,           &parents,             &first_child,
          &levels,        &scene_form_factors, &linked_form_factors, &ambient_gains,
          &sent,          &sent_gains,         &column_sums,         &link_count_of,
          &split_wanted,  &arrivals,           &next_count,          &level_nodes,
          &change_sums};
}

std::array<const GrowingBuffer*, 3> DeviceHierarchy::per_node_plus_one_arrays() const {
  return {&link_begin, &next_begin, &segment_scan};
}

size_t DeviceHierarchy::node_room() const {
  size_t room = corners.capacity();
  for (const GrowingBuffer* array : per_node_arrays()) room = std::min(room, array->capacity());
  for (const GrowingBuffer* array : per_node_plus_one_arrays()) {
    room = std::min(room, array->capacity() - 1);
  }
  // The split counts cover blocks [0, room / kSplitBlock], and their offsets one more.
  const size_t blocks = std::min(
      {split_counts.capacity(), next_split_counts.capacity(), split_offsets.capacity() - 1});
  return std::min(room, blocks * kSplitBlock - 1);
}

size_t DeviceHierarchy::node_bytes() const {
  size_t bytes = 0;
  for (const GrowingBuffer* array : per_node_arrays()) bytes += array->element_bytes();
  for (const GrowingBuffer* array : per_node_plus_one_arrays()) bytes += array->element_bytes();
  return bytes;  // the split counts, one per kSplitBlock nodes, left out
}

size_t DeviceHierarchy::link_bytes() const {
  size_t bytes = 0;
  for (const DeviceLinks* set : {&links, &next_links}) {
    bytes += element_bytes({&set->receivers, &set->senders, &set->form_factors,
                            &set->visibilities, &set->decisions});
  }
  // A round's candidates keep no F and V (only the root pairs do).
  for (const DeviceLinks* set : {&candidates, &refined_candidates}) {
    bytes += element_bytes({&set->receivers, &set->senders, &set->decisions});
  }
  return bytes + element_bytes({&refined_links, &next_refined_links, &kept_scan, &merge_order,
                                &added_receivers, &added_senders, &added_form_factors,
                                &added_visibilities, &arrival_numbers});
}

size_t DeviceHierarchy::root_pair_bytes() const {
  return element_bytes({&candidates.receivers, &candidates.senders, &candidates.decisions,
                        &refined_links, &next_refined_links, &candidates.form_factors,
                        &candidates.visibilities, &candidate_flags, &candidate_slots});
}

bool DeviceHierarchy::reserve_links(ClRuntime& runtime, size_t count) {
  const size_t l = link_count;
  return reserve_together(runtime, {{&links.receivers, count, l},
                                    {&links.senders, count, l},
                                    {&links.form_factors, count, l},
                                    {&links.visibilities, count, l},
                                    {&links.decisions, count, l},
                                    {&refined_links, count, 0},
                                    {&next_refined_links, count, 0},
                                    {&kept_scan, count + 1, 0},
                                    {&kept_totals, DeviceScan::blocks(count), 0}});
}

bool DeviceHierarchy::reserve_next_links(ClRuntime& runtime, size_t count) {
  return reserve_together(runtime, {{&next_links.receivers, count, 0},
                                    {&next_links.senders, count, 0},
                                    {&next_links.form_factors, count, 0},
                                    {&next_links.visibilities, count, 0},
                                    {&next_links.decisions, count, 0},
                                    {&merge_order, count, 0}});
}

bool DeviceHierarchy::reserve_candidates(ClRuntime& runtime, size_t count) {
  // The refined links of the round, at most one per four candidates, name their sources.
  const size_t refined = count / HR_CHILD_COUNT;
  return reserve_together(runtime, {{&candidates.receivers, count, 0},
                                    {&candidates.senders, count, 0},
                                    {&candidates.decisions, count, 0},
                                    {&refined_links, count, refined},
                                    {&next_refined_links, count, 0}});
}

bool DeviceHierarchy::reserve_candidate_sets(ClRuntime& runtime, size_t count) {
  bool moved = reserve_candidates(runtime, count);
  std::swap(candidates, refined_candidates);
  moved |= reserve_candidates(runtime, count);
  std::swap(candidates, refined_candidates);
  return moved;
}

bool DeviceHierarchy::reserve_root_pairs(ClRuntime& runtime, size_t count) {
  const bool moved = reserve_candidates(runtime, count);
  return reserve_together(runtime, {{&candidates.form_factors, count, 0},
                                    {&candidates.visibilities, count, 0},
                                    {&candidate_flags, count, 0},
                                    {&candidate_slots, count + 1, 0}}) ||
         moved;
}

size_t DeviceHierarchy::candidate_room() const {
  return std::min({candidates.receivers.capacity(), candidates.senders.capacity(),
                   candidates.decisions.capacity(), refined_links.capacity(),
                   next_refined_links.capacity()});
}

bool DeviceHierarchy::reserve_added(ClRuntime& runtime, size_t count, size_t keep) {
  return reserve_together(runtime, {{&added_receivers, count, keep},
                                    {&added_senders, count, keep},
                                    {&added_form_factors, count, keep},
                                    {&added_visibilities, count, keep},
                                    {&arrival_numbers, count, keep}});
}

size_t DeviceHierarchy::added_room() const {
  return std::min({added_receivers.capacity(), added_senders.capacity(),
                   added_form_factors.capacity(), added_visibilities.capacity(),
                   arrival_numbers.capacity()});
}

}  // namespace radiosity
