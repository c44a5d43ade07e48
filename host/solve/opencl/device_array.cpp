// DeviceArray: device buffers that grow geometrically (GrowingBuffer, their untyped part).
#include "solve/opencl/device_array.h"

#include <algorithm>
#include <vector>

namespace radiosity {

bool GrowingBuffer::reserve(ClRuntime& runtime, size_t count, size_t keep) {
  return reserve_together(runtime, {{this, count, keep}});
}

size_t GrowingBuffer::claim(size_t count) {
  // The buffer replaced is held beside the new one until the retired buffers are released, as
  // are those of the arrays claimed before in the same growth (pending, not yet retired).
  const size_t old_bytes = capacity_ * element_bytes_;
  const auto needed = [&](size_t capacity) {
    return budget_->in_use + budget_->retired_bytes + budget_->pending_bytes +
           capacity * element_bytes_;
  };
  const size_t doubled = std::max(count, 2 * capacity_);
  if (needed(doubled) > budget_->limit) budget_->release_retired();
  // Just `count` when doubling would break the budget.
  const size_t capacity = needed(doubled) > budget_->limit ? count : doubled;
  if (needed(capacity) > budget_->limit) budget_->refuse(needed(capacity), what_);
  budget_->in_use += capacity * element_bytes_ - old_bytes;
  budget_->pending_bytes += old_bytes;
  return capacity;
}

void GrowingBuffer::adopt(ClRuntime& runtime, const cl::Buffer& grown, size_t capacity,
                          size_t keep) {
  keep = std::min(keep, capacity_);
  if (keep > 0) {
    CL_CHECK(runtime.queue().enqueueCopyBuffer(buffer_, grown, 0, 0, keep * element_bytes_));
  }
  if (capacity_ > 0) {
    budget_->retired.push_back(std::move(buffer_));
    budget_->retired_bytes += capacity_ * element_bytes_;
    budget_->pending_bytes -= capacity_ * element_bytes_;
  }
  buffer_ = grown;
  capacity_ = capacity;
}

bool reserve_together(ClRuntime& runtime, std::initializer_list<ArrayRoom> rooms) {
  // The budget claimed for all first: a refusal allocates nothing.
  std::vector<std::pair<const ArrayRoom*, size_t>> growths;
  for (const ArrayRoom& room : rooms) {
    if (room.count > room.array->capacity_) {
      growths.push_back({&room, room.array->claim(room.count)});
    }
  }
  for (const auto& [room, capacity] : growths) {
    GrowingBuffer& array = *room->array;
    array.adopt(runtime, runtime.allocate(capacity * array.element_bytes_, array.what_), capacity,
                room->keep);
  }
  return !growths.empty();
}

}  // namespace radiosity
