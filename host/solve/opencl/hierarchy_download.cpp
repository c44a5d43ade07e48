// The device hierarchy read back to the host.
#include "solve/opencl/hierarchy_download.h"

#include <algorithm>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "solve/opencl/hierarchy_device.h"

namespace radiosity {

namespace {

glm::dvec3 rgb(const cl_float4& b) { return glm::dvec3(b.s[0], b.s[1], b.s[2]); }

// The first `count` values of `array`, read back.
template <typename T>
std::vector<T> download(HierarchyDevice& device, const DeviceArray<T>& array, size_t count) {
  std::vector<T> values(count);
  CL_CHECK(device.runtime.queue().enqueueReadBuffer(array, CL_TRUE, 0, count * sizeof(T),
                                                    values.data()));
  device.transferred += count * sizeof(T);
  return values;
}

}  // namespace

std::vector<int> download_tree(HierarchyDevice& device) {
  static_assert(std::is_same_v<cl_int, int>, "the tree is read into the host's ints");
  return download(device, device.h.first_child, device.h.node_count);
}

const cl_float4* RadiosityReader::read(HierarchyDevice& device) {
  const size_t bytes = device.h.node_count * sizeof(cl_float4);
  if (!memory_ || memory_->size() < bytes) {
    memory_.reset();
    // Room to grow by half, as the node arrays do, before the next allocation.
    memory_ = std::make_unique<PinnedHostMemory>(device.runtime, bytes + bytes / 2,
                                                 "the nodes' radiosity read back");
  }
  CL_CHECK(device.runtime.queue().enqueueReadBuffer(device.h.radiosity, CL_TRUE, 0, bytes,
                                                    memory_->data()));
  device.transferred += bytes;
  return static_cast<const cl_float4*>(memory_->data());
}

std::vector<glm::dvec3> radiosity_of_leaves(const std::vector<int>& first_child,
                                            const cl_float4* radiosity) {
  std::vector<glm::dvec3> leaf_b;
  leaf_b.reserve(first_child.size());
  for (size_t i = 0; i < first_child.size(); ++i) {
    if (first_child[i] < 0) leaf_b.push_back(rgb(radiosity[i]));
  }
  return leaf_b;
}

Hierarchy replay(HierarchyDevice& device, const Hierarchy& roots,
                 const std::vector<int>& first_child, const cl_float4* radiosity) {
  std::vector<std::pair<int, int>> splits;  // (first child, node)
  for (size_t i = 0; i < first_child.size(); ++i) {
    if (first_child[i] >= 0) splits.emplace_back(first_child[i], static_cast<int>(i));
  }
  std::sort(splits.begin(), splits.end());
  Hierarchy hierarchy = roots;
  hierarchy.reserve(first_child.size());
  for (const auto& [child, node] : splits) {
    hierarchy.split(node);
    if (hierarchy.first_child[node] != child) {
      throw std::logic_error("device children are not numbered in split order");
    }
  }
  if (hierarchy.size() != first_child.size()) {
    throw std::logic_error("the replayed splits do not make the device's nodes");
  }
  for (size_t i = 0; i < first_child.size(); ++i) hierarchy.radiosity[i] = rgb(radiosity[i]);
  const DeviceLinks& links = device.h.links;
  const size_t l = device.h.link_count;
  const std::vector<cl_int> receivers = download(device, links.receivers, l);
  const std::vector<cl_int> senders = download(device, links.senders, l);
  const std::vector<cl_float> form_factors = download(device, links.form_factors, l);
  const std::vector<cl_float> visibilities = download(device, links.visibilities, l);
  for (size_t k = 0; k < l; ++k) {
    hierarchy.links[receivers[k]].push_back({senders[k], visibilities[k], form_factors[k]});
  }
  return hierarchy;
}

}  // namespace radiosity
