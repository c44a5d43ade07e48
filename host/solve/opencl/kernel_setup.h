// What the OpenCL solvers share to build and launch their kernels.
#pragma once

#include <cstring>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "cl/runtime.h"

namespace radiosity {

// Work-group size of the kernels that need one; each kernel file has the same default and takes
// it as -D defines (group_options).
constexpr int kGroupSize = 256;
// Work-items that cast one candidate link's visibility rays together (kernels/hierarchy_links.cl).
constexpr int kRayLanes = 16;
// Work-items that sum one node's links together in the gather (kernels/hierarchy_solve.cl).
constexpr int kGatherLanes = 8;

inline std::string group_options() {
  const std::string g = std::to_string(kGroupSize);
  return "-cl-std=CL1.2 -DSWEEP_GROUP_SIZE=" + g + " -DREDUCE_GROUP_SIZE=" + g +
         " -DSELECT_GROUP_SIZE=" + g + " -DSCAN_GROUP_SIZE=" + g + " -DRAY_GROUP_SIZE=" + g +
         " -DRAY_LANES=" + std::to_string(kRayLanes) + " -DGATHER_GROUP_SIZE=" + g +
         " -DGATHER_LANES=" + std::to_string(kGatherLanes);
}

inline cl::Kernel make_kernel(const cl::Program& program, const char* name) {
  cl_int status = CL_SUCCESS;
  cl::Kernel kernel(program, name, &status);
  CL_CHECK(status);
  return kernel;
}

inline size_t round_up(size_t value, size_t multiple) {
  return (value + multiple - 1) / multiple * multiple;
}

// A kernel that remembers the arguments it was given and sets only those that change: drivers
// charge for every clSetKernelArg (a few hundred nanoseconds on some), and a solver that
// launches the same kernels on the same buffers thousands of times would pay that again and
// again.
class CachedKernel {
 public:
  CachedKernel() = default;
  explicit CachedKernel(cl::Kernel kernel) : kernel_(std::move(kernel)) {}

  // A buffer is set by its handle, anything else by its bytes (as cl::Kernel::setArg does). The
  // kernel keeps a reference to each buffer it was given, so a buffer released elsewhere cannot
  // be followed by a new one with the same handle that would look unchanged.
  template <typename T>
  void set(int index, const T& value) {
    Arg& last = arg(index);
    if constexpr (std::is_base_of_v<cl::Memory, T>) {
      if (last.is_set && last.bytes.empty() && last.memory() == value()) return;
      const cl_mem handle = value();
      CL_CHECK(kernel_.setArg(static_cast<cl_uint>(index), sizeof handle, &handle));
      last.memory = value;
      last.bytes.clear();
      last.is_set = true;
    } else {
      static_assert(std::is_trivially_copyable_v<T>, "kernel arguments are plain values");
      const auto* bytes = reinterpret_cast<const unsigned char*>(&value);
      if (last.is_set && last.memory() == nullptr && last.bytes.size() == sizeof value &&
          std::memcmp(last.bytes.data(), bytes, sizeof value) == 0) {
        return;
      }
      CL_CHECK(kernel_.setArg(static_cast<cl_uint>(index), sizeof value, &value));
      last.memory = cl::Memory();
      last.bytes.assign(bytes, bytes + sizeof value);
      last.is_set = true;
    }
  }

  cl::Kernel& kernel() { return kernel_; }

 private:
  struct Arg {
    bool is_set = false;
    cl::Memory memory;                 // a buffer argument, or none
    std::vector<unsigned char> bytes;  // a value argument, or empty
  };

  Arg& arg(int index) {
    if (args_.size() <= static_cast<size_t>(index)) args_.resize(index + 1);
    return args_[index];
  }

  cl::Kernel kernel_;
  std::vector<Arg> args_;  // as last set, by index
};

// Sets consecutive kernel arguments from `first`; returns the next free index.
template <typename... Args>
int set_args(CachedKernel& kernel, int first, const Args&... args) {
  int index = first;
  (kernel.set(index++, args), ...);
  return index;
}

template <typename... Args>
int set_args(cl::Kernel& kernel, int first, const Args&... args) {
  int index = first;
  const auto set = [&](const auto& value) {
    CL_CHECK(kernel.setArg(index, value));
    ++index;
  };
  (set(args), ...);
  return index;
}

}  // namespace radiosity
