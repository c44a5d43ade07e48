// OpenCL devices: listing every device of every platform, and choosing one by index or name.
#pragma once

#include <string>
#include <vector>

#include "cl/cl.h"

namespace radiosity {

struct DeviceEntry {
  int index = 0;  // position in list_devices(), what --device N names
  cl::Platform platform;
  cl::Device device;
  std::string platform_name;
  std::string name;
  std::string version;         // CL_DEVICE_VERSION
  std::string driver_version;  // CL_DRIVER_VERSION
  bool is_gpu = false;
  cl_ulong global_memory = 0;
  cl_ulong max_allocation = 0;
  cl_uint compute_units = 0;
  bool has_double = false;

  // "NVIDIA H100 (NVIDIA CUDA, OpenCL 3.0 CUDA, driver 550.54)"
  std::string description() const;
};

// Every device of every platform; empty (not an error) when no OpenCL driver is installed.
std::vector<DeviceEntry> list_devices();

// The environment variable that selects a device when no --device is given.
constexpr const char* kDeviceEnvironmentVariable = "RADIOSITY_DEVICE";

// `selector`: a device index, or a case-insensitive part of "platform name device name"; empty
// uses RADIOSITY_DEVICE, and without it the first GPU, else the first device. Throws InputError
// that lists the devices when nothing matches.
DeviceEntry choose_device(const std::string& selector);

}  // namespace radiosity
