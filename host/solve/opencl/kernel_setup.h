// What the OpenCL solvers share to build and launch their kernels.
#pragma once

#include <string>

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

// Sets consecutive kernel arguments from `first`; returns the next free index.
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
