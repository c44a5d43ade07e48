// OpenCL devices: listing every device of every platform, and choosing one by index or name.
#include "cl/device.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>

#include "util/input_error.h"

namespace radiosity {

namespace {

std::string lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\0' || std::isspace(static_cast<unsigned char>(s.back())))) {
    s.pop_back();
  }
  return s;
}

std::string device_list_text(const std::vector<DeviceEntry>& devices) {
  if (devices.empty()) return " (no OpenCL device found: is an OpenCL driver (ICD) installed?)";
  std::string text;
  for (const DeviceEntry& d : devices) {
    text += "\n  " + std::to_string(d.index) + ": " + d.description();
  }
  return text;
}

}  // namespace

std::string DeviceEntry::description() const {
  return name + " (" + platform_name + ", " + version + ", driver " + driver_version + ")";
}

std::vector<DeviceEntry> list_devices() {
  std::vector<cl::Platform> platforms;
  if (cl::Platform::get(&platforms) != CL_SUCCESS) return {};
  std::vector<DeviceEntry> devices;
  for (const cl::Platform& platform : platforms) {
    std::vector<cl::Device> platform_devices;
    if (platform.getDevices(CL_DEVICE_TYPE_ALL, &platform_devices) != CL_SUCCESS) continue;
    for (const cl::Device& device : platform_devices) {
      DeviceEntry entry;
      entry.index = static_cast<int>(devices.size());
      entry.platform = platform;
      entry.device = device;
      entry.platform_name = trimmed(platform.getInfo<CL_PLATFORM_NAME>());
      entry.name = trimmed(device.getInfo<CL_DEVICE_NAME>());
      entry.version = trimmed(device.getInfo<CL_DEVICE_VERSION>());
      entry.driver_version = trimmed(device.getInfo<CL_DRIVER_VERSION>());
      entry.is_gpu = (device.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_GPU) != 0;
      entry.global_memory = device.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
      entry.max_allocation = device.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
      entry.compute_units = device.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
      entry.has_double = device.getInfo<CL_DEVICE_DOUBLE_FP_CONFIG>() != 0;
      devices.push_back(entry);
    }
  }
  return devices;
}

DeviceEntry choose_device(const std::string& selector) {
  const std::vector<DeviceEntry> devices = list_devices();
  std::string wanted = selector;
  std::string source = "--device";
  if (wanted.empty()) {
    const char* environment = std::getenv(kDeviceEnvironmentVariable);
    if (environment && *environment) {
      wanted = environment;
      source = kDeviceEnvironmentVariable;
    }
  }
  if (devices.empty()) {
    throw InputError("opencl",
                     "no OpenCL device found: install an OpenCL driver (for example "
                     "pocl-opencl-icd) or use --backend cpu");
  }
  if (wanted.empty()) {
    const auto gpu =
        std::find_if(devices.begin(), devices.end(), [](const DeviceEntry& d) { return d.is_gpu; });
    return gpu != devices.end() ? *gpu : devices.front();
  }
  const bool is_index = std::all_of(wanted.begin(), wanted.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c));
  });
  if (is_index) {
    const long index = std::strtol(wanted.c_str(), nullptr, 10);
    if (index >= 0 && index < static_cast<long>(devices.size())) return devices[index];
    throw InputError(
        source, "there is no device " + wanted + "; the devices are:" + device_list_text(devices));
  }
  for (const DeviceEntry& d : devices) {
    if (lowercase(d.platform_name + " " + d.name).find(lowercase(wanted)) != std::string::npos) {
      return d;
    }
  }
  throw InputError(
      source, "no device matches '" + wanted + "'; the devices are:" + device_list_text(devices));
}

}  // namespace radiosity
