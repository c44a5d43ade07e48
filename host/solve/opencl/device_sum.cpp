// DeviceSum: deterministic sums of float or float4 arrays on the device (reduce.cl's fixed tree).
#include "solve/opencl/device_sum.h"

#include <algorithm>

#include "cl/kernel_source.h"

namespace radiosity {

namespace {

// Each group of the reduction adds 2 * kGroupSize values.
size_t group_count(size_t count) {
  return std::max<size_t>(1, (count + 2 * kGroupSize - 1) / (2 * kGroupSize));
}

}  // namespace

template <typename T>
DeviceSum<T>::DeviceSum(ClRuntime& runtime, size_t count)
    : runtime_(runtime),
      kernel_(runtime.build("reduce", program_source("reduce.cl"), group_options())) {
  reserve(count);
}

template <typename T>
void DeviceSum<T>::reserve(size_t count) {
  const size_t groups = group_count(count);
  if (groups <= capacity_) return;
  capacity_ = std::max(groups, 2 * capacity_);
  for (DeviceBuffer<T>& scratch : scratch_) {
    scratch = DeviceBuffer<T>(runtime_, capacity_, "reduction scratch");
  }
}

template <typename T>
const DeviceBuffer<T>& DeviceSum<T>::reduce(const DeviceBuffer<T>& values, size_t count) {
  reserve(count);
  const DeviceBuffer<T>* input = &values;
  int target = 0;
  do {
    const size_t groups = group_count(count);
    kernel_.template set<Signature::count>(static_cast<cl_int>(count))
        .template set<Signature::values>(*input)
        .template set<Signature::group_sums>(scratch_[target])
        .launch(runtime_, groups * kGroupSize);
    input = &scratch_[target];
    target ^= 1;
    count = groups;
  } while (count > 1);
  return *input;
}

template <typename T>
typename DeviceSum<T>::Sum DeviceSum<T>::operator()(const DeviceBuffer<T>& values,
                                                     size_t count) {
  T sum;
  CL_CHECK(runtime_.queue().enqueueReadBuffer(reduce(values, count).buffer(), CL_TRUE, 0,
                                              sizeof sum, &sum));
  if constexpr (kFourLanes) {
    return {sum.s[0], sum.s[1], sum.s[2], sum.s[3]};
  } else {
    return sum;
  }
}

template class DeviceSum<cl_float>;
template class DeviceSum<cl_float4>;

}  // namespace radiosity
