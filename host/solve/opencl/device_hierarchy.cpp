// DeviceHierarchy: the nodes and links of hierarchical radiosity in device buffers.
#include "solve/opencl/device_hierarchy.h"

#include <initializer_list>

#include "solve/opencl/device_upload.h"

namespace radiosity {

namespace {

constexpr size_t kInt = sizeof(cl_int);
constexpr size_t kFloat = sizeof(cl_float);
constexpr size_t kFloat4 = sizeof(cl_float4);

bool reserve_all(ClRuntime& runtime, std::initializer_list<DeviceArray*> arrays, size_t count,
                 size_t keep) {
  bool moved = false;
  for (DeviceArray* array : arrays) moved |= array->reserve(runtime, count, keep);
  return moved;
}

template <typename T>
void write(ClRuntime& runtime, DeviceArray& array, const std::vector<T>& values,
           size_t& bytes_uploaded) {
  const size_t bytes = values.size() * sizeof(T);
  if (bytes == 0) return;
  CL_CHECK(runtime.queue().enqueueWriteBuffer(array.buffer(), CL_TRUE, 0, bytes, values.data()));
  bytes_uploaded += bytes;
}

}  // namespace

DeviceLinks::DeviceLinks()
    : receivers(kInt, "link receivers"),
      senders(kInt, "link senders"),
      form_factors(kFloat, "link form factors"),
      visibilities(kFloat, "link visibilities"),
      fresh(1, "link flags") {}

DeviceHierarchy::DeviceHierarchy()
    : corners(4 * kFloat4, "node corners"),
      corner_counts(kInt, "node corner counts"),
      normals(kFloat4, "node normals"),
      centroids(kFloat4, "node centroids"),
      areas(kFloat, "node areas"),
      surfaces(kInt, "node surfaces"),
      reflectance(kFloat4, "node reflectance"),
      emission(kFloat4, "node emission"),
      radiosity(kFloat4, "node radiosity"),
      gathered(kFloat4, "node gathered radiosity"),
      parents(kInt, "node parents"),
      first_child(kInt, "node children"),
      levels(kInt, "node levels"),
      link_begin(kInt, "node link segments"),
      link_count_of(kInt, "node link segments"),
      next_begin(kInt, "node link segments"),
      next_count(kInt, "node link segments"),
      split_wanted(kInt, "split flags"),
      split_slots(kInt, "split slots"),
      level_nodes(kInt, "level lists"),
      change(kFloat, "per-node change"),
      decisions(1, "oracle decisions"),
      refined(kInt, "refined flags"),
      refined_slots(kInt, "candidate slots"),
      own_counts(kInt, "link placements"),
      own_slots(kInt, "link placements"),
      child_counts(4 * kInt, "link placements"),
      child_slots(4 * kInt, "link placements"),
      candidate_receivers(kInt, "candidate links"),
      candidate_senders(kInt, "candidate links"),
      candidate_form_factors(kFloat, "candidate links"),
      candidate_visibilities(kFloat, "candidate links"),
      candidate_flags(kInt, "candidate links"),
      candidate_slots(kInt, "candidate links") {}

void DeviceHierarchy::upload_roots(ClRuntime& runtime, const Hierarchy& roots) {
  const size_t n = roots.size();
  reserve_nodes(runtime, n);
  std::vector<cl_float4> corner_values, normal_values, centroid_values, rho, e, b;
  std::vector<cl_int> count_values, surface_values, parent_values, child_values, level_values;
  std::vector<cl_float> area_values;
  for (size_t i = 0; i < n; ++i) {
    const int count = roots.corner_count[i];
    for (int k = 0; k < 4; ++k)
      corner_values.push_back(float4_of(roots.corners[i][std::min(k, count - 1)]));
    count_values.push_back(count);
    normal_values.push_back(float4_of(roots.normal[i]));
    centroid_values.push_back(float4_of(roots.centroid[i]));
    area_values.push_back(static_cast<float>(roots.area[i]));
    surface_values.push_back(roots.surface[i]);
    rho.push_back(float4_of(roots.reflectance[i]));
    e.push_back(float4_of(roots.emission[i]));
    b.push_back(float4_of(roots.radiosity[i]));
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
  node_count = n;
}

bool DeviceHierarchy::reserve_nodes(ClRuntime& runtime, size_t count) {
  bool moved = reserve_all(
      runtime,
      {&corners, &corner_counts, &normals, &centroids, &areas, &surfaces, &reflectance, &emission,
       &radiosity, &gathered, &parents, &first_child, &levels, &link_count_of, &split_wanted},
      count, node_count);
  moved |= link_begin.reserve(runtime, count + 1, node_count);
  moved |= reserve_all(runtime, {&next_count, &level_nodes, &change}, count, 0);
  moved |= next_begin.reserve(runtime, count + 1, 0);
  // Growth comes between the round's prefix sum over the split flags and the splits.
  moved |= split_slots.reserve(runtime, count + 1, node_count + 1);
  return moved;
}

bool DeviceHierarchy::reserve_links(ClRuntime& runtime, size_t count) {
  bool moved = reserve_all(
      runtime,
      {&links.receivers, &links.senders, &links.form_factors, &links.visibilities, &links.fresh},
      count, link_count);
  moved |= reserve_all(runtime, {&decisions, &refined, &own_counts, &child_counts}, count, 0);
  moved |= reserve_all(runtime, {&refined_slots, &own_slots, &child_slots}, count + 1, 0);
  return moved;
}

bool DeviceHierarchy::reserve_next_links(ClRuntime& runtime, size_t count) {
  return reserve_all(runtime,
                     {&next_links.receivers, &next_links.senders, &next_links.form_factors,
                      &next_links.visibilities, &next_links.fresh},
                     count, 0);
}

bool DeviceHierarchy::reserve_candidates(ClRuntime& runtime, size_t count) {
  bool moved = reserve_all(runtime,
                           {&candidate_receivers, &candidate_senders, &candidate_form_factors,
                            &candidate_visibilities, &candidate_flags},
                           count, 0);
  moved |= candidate_slots.reserve(runtime, count + 1, 0);
  return moved;
}

}  // namespace radiosity
