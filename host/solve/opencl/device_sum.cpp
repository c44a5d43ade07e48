// DeviceSum: deterministic sums of float arrays on the device (reduce.cl's fixed tree).
#include "solve/opencl/device_sum.h"

#include <algorithm>
#include <stdexcept>

#include "cl/kernel_source.h"
#include "solve/opencl/kernel_setup.h"

namespace radiosity {

namespace {

// Each group of the reduction adds 2 * kGroupSize values.
size_t group_count(size_t count) {
  return std::max<size_t>(1, (count + 2 * kGroupSize - 1) / (2 * kGroupSize));
}

}  // namespace

DeviceSum::DeviceSum(ClRuntime& runtime, size_t count, int lanes)
    : runtime_(runtime), lanes_(lanes) {
  if (lanes != 1 && lanes != 4) throw std::logic_error("DeviceSum sums 1 or 4 lanes");
  const cl::Program program = runtime.build("reduce", program_source("reduce.cl"), group_options());
  kernel_ = make_kernel(program, lanes == 1 ? "reduce_sum" : "reduce_sum4");
  reserve(count);
}

void DeviceSum::reserve(size_t count) {
  const size_t groups = group_count(count);
  if (groups <= capacity_) return;
  capacity_ = std::max(groups, 2 * capacity_);
  for (cl::Buffer& scratch : scratch_) {
    scratch = runtime_.allocate(capacity_ * lanes_ * sizeof(float), "reduction scratch");
  }
}

const cl::Buffer& DeviceSum::reduce(const cl::Buffer& values, size_t count) {
  reserve(count);
  const cl::Buffer* input = &values;
  int target = 0;
  do {
    const size_t groups = group_count(count);
    CL_CHECK(kernel_.setArg(0, static_cast<cl_int>(count)));
    CL_CHECK(kernel_.setArg(1, *input));
    CL_CHECK(kernel_.setArg(2, scratch_[target]));
    runtime_.launch(kernel_, lanes_ == 1 ? "reduce_sum" : "reduce_sum4",
                    cl::NDRange(groups * kGroupSize),
                    cl::NDRange(kGroupSize));
    input = &scratch_[target];
    target ^= 1;
    count = groups;
  } while (count > 1);
  return *input;
}

double DeviceSum::operator()(const cl::Buffer& values, size_t count) {
  if (lanes_ != 1) throw std::logic_error("a DeviceSum of 4 lanes sums by lanes()");
  float sum = 0.0f;
  CL_CHECK(runtime_.queue().enqueueReadBuffer(reduce(values, count), CL_TRUE, 0, sizeof sum, &sum));
  return sum;
}

std::array<double, 4> DeviceSum::lanes(const cl::Buffer& values, size_t count) {
  if (lanes_ != 4) throw std::logic_error("a DeviceSum of 1 lane sums by operator()");
  cl_float4 sum;
  CL_CHECK(runtime_.queue().enqueueReadBuffer(reduce(values, count), CL_TRUE, 0, sizeof sum, &sum));
  return {sum.s[0], sum.s[1], sum.s[2], sum.s[3]};
}

}  // namespace radiosity
