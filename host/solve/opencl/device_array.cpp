// DeviceArray: device buffers that grow geometrically, the arrays growing at once in shared
// allocations.
#include "solve/opencl/device_array.h"

#include <algorithm>
#include <vector>

namespace radiosity {

bool DeviceArray::reserve(ClRuntime& runtime, size_t count, size_t keep) {
  return reserve_together(runtime, {{this, count, keep}});
}

size_t DeviceArray::claim(size_t count) {
  // The buffer replaced is held beside the new one until the retired buffers are released.
  const size_t doubled = std::max(count, 2 * capacity_);
  if (budget_->in_use + budget_->retired_bytes + doubled * element_bytes_ > budget_->limit) {
    budget_->release_retired();
  }
  const size_t others = budget_->in_use - capacity_ * element_bytes_;
  size_t capacity = doubled;
  if (others + capacity * element_bytes_ > budget_->limit) capacity = count;
  if (others + capacity * element_bytes_ > budget_->limit) {
    budget_->refuse(others + capacity * element_bytes_, what_);
  }
  budget_->in_use = others + capacity * element_bytes_;
  return capacity;
}

void DeviceArray::adopt(ClRuntime& runtime, const cl::Buffer& grown, size_t capacity, size_t keep) {
  keep = std::min(keep, capacity_);
  if (keep > 0) {
    CL_CHECK(runtime.queue().enqueueCopyBuffer(buffer_, grown, 0, 0, keep * element_bytes_));
  }
  if (capacity_ > 0) {
    budget_->retired.push_back(std::move(buffer_));
    budget_->retired_bytes += capacity_ * element_bytes_;
  }
  buffer_ = grown;
  capacity_ = capacity;
}

bool reserve_together(ClRuntime& runtime, std::initializer_list<ArrayRoom> rooms) {
  struct Growth {
    const ArrayRoom* room;
    size_t capacity, bytes, offset;
  };
  std::vector<Growth> growths;
  for (const ArrayRoom& room : rooms) {
    if (room.count <= room.array->capacity_) continue;
    const size_t capacity = room.array->claim(room.count);
    growths.push_back({&room, capacity, capacity * room.array->element_bytes_, 0});
  }
  const DeviceEntry& device = runtime.device();
  const size_t alignment = std::max<size_t>(device.base_alignment, 1);
  for (size_t first = 0, last = 0; first < growths.size(); first = last) {
    // The growths from `first` that fit one allocation, each starting where the device allows
    // a sub-buffer to start.
    size_t bytes = 0;
    for (last = first; last < growths.size(); ++last) {
      const size_t offset = (bytes + alignment - 1) / alignment * alignment;
      if (last > first && offset + growths[last].bytes > device.max_allocation) break;
      growths[last].offset = offset;
      bytes = offset + growths[last].bytes;
    }
    const DeviceArray& named = *growths[first].room->array;
    const size_t others = last - first - 1;
    const std::string what =
        others == 0 ? named.what_ : named.what_ + " and " + std::to_string(others) + " more arrays";
    cl::Buffer block = runtime.allocate(bytes, what);
    for (size_t i = first; i < last; ++i) {
      const Growth& growth = growths[i];
      cl::Buffer part = block;
      if (others > 0) {
        const cl_buffer_region region{growth.offset, growth.bytes};
        cl_int status = CL_SUCCESS;
        part = block.createSubBuffer(CL_MEM_READ_WRITE, CL_BUFFER_CREATE_TYPE_REGION, &region,
                                     &status);
        CL_CHECK(status);
      }
      growth.room->array->adopt(runtime, part, growth.capacity, growth.room->keep);
    }
  }
  return !growths.empty();
}

}  // namespace radiosity
