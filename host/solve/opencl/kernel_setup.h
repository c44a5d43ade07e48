// What the OpenCL solvers share to build and launch their kernels.
#pragma once

#include <array>
#include <cstring>
#include <string>
#include <type_traits>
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

// A kernel that sets an argument only when it differs from the one it holds: a driver may
// re-validate every argument set since the last launch at the next launch. Buffers it holds
// stay retained, so that a handle it compares with is never that of a newer buffer; forget()
// lets them go (their memory with them) and has every argument set again.
class ArgumentKeepingKernel : public cl::Kernel {
 public:
  ArgumentKeepingKernel() = default;
  explicit ArgumentKeepingKernel(cl::Kernel kernel) : cl::Kernel(std::move(kernel)) {}

  cl_int setArg(cl_uint index, const cl::Buffer& buffer) {
    Held& held = slot(index);
    if (held.is_buffer && held.buffer() == buffer()) return CL_SUCCESS;
    const cl_int status = cl::Kernel::setArg(index, buffer);
    // What the kernel holds after a failed set is unknown: the next set goes through.
    held = Held{};
    if (status == CL_SUCCESS) {
      held.is_buffer = true;
      held.buffer = buffer;
    }
    return status;
  }

  void forget() { held_.clear(); }

  template <typename T>
  cl_int setArg(cl_uint index, const T& value) {
    static_assert(std::is_trivially_copyable_v<T> && sizeof(T) <= sizeof(Held::bytes));
    Held& held = slot(index);
    if (!held.is_buffer && held.size == sizeof(T) &&
        std::memcmp(held.bytes.data(), &value, sizeof(T)) == 0) {
      return CL_SUCCESS;
    }
    const cl_int status = cl::Kernel::setArg(index, value);
    held = Held{};
    if (status == CL_SUCCESS) {
      held.size = sizeof(T);
      std::memcpy(held.bytes.data(), &value, sizeof(T));
    }
    return status;
  }

 private:
  struct Held {
    bool is_buffer = false;
    cl::Buffer buffer;
    size_t size = 0;  // of a value's bytes; 0 until one is set
    std::array<unsigned char, 16> bytes{};
  };

  Held& slot(cl_uint index) {
    if (held_.size() <= index) held_.resize(index + 1);
    return held_[index];
  }

  std::vector<Held> held_;
};

}  // namespace radiosity
