// ClRuntime: one device's context and profiling queue, program builds (cached), kernel launches.
#include "cl/runtime.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "util/byte_format.h"
#include "util/input_error.h"
#include "util/memory_budget.h"

namespace radiosity {

namespace {

// FNV-1a: a stable 64-bit digest for cache file names (not for security).
uint64_t digest(const std::string& text) {
  uint64_t hash = 0xcbf29ce484222325ull;
  for (unsigned char c : text) hash = (hash ^ c) * 0x100000001b3ull;
  return hash;
}

std::string cache_path(const DeviceEntry& device, const std::string& name,
                       const std::string& source, const std::string& options) {
  const char* directory = std::getenv(kProgramCacheVariable);
  if (!directory || !*directory) return "";
  const uint64_t key = digest(source + '\1' + options + '\1' + device.platform_name + '\1' +
                              device.name + '\1' + device.version + '\1' + device.driver_version);
  char file[64];
  std::snprintf(file, sizeof file, "-%016llx.bin", static_cast<unsigned long long>(key));
  return std::string(directory) + "/" + name + file;
}

std::string read_binary(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// The device's memory as the allocator sees it, lowered by kDeviceMemoryLimitVariable.
void apply_memory_limit(DeviceEntry& device) {
  const char* limit = std::getenv(kDeviceMemoryLimitVariable);
  if (!limit || !*limit) return;
  char* end = nullptr;
  const unsigned long long total = std::strtoull(limit, &end, 10);
  if (total > 0 && total < device.global_memory) device.global_memory = total;
  if (end && *end == ',') {
    const unsigned long long buffer = std::strtoull(end + 1, nullptr, 10);
    if (buffer > 0 && buffer < device.max_allocation) device.max_allocation = buffer;
  }
  device.max_allocation = std::min(device.max_allocation, device.global_memory);
}

}  // namespace

ClRuntime::ClRuntime(const DeviceEntry& device) : device_(device) {
  cl_int status = CL_SUCCESS;
  context_ = cl::Context(device_.device, nullptr, nullptr, nullptr, &status);
  CL_CHECK(status);
  queue_ = cl::CommandQueue(context_, device_.device, CL_QUEUE_PROFILING_ENABLE, &status);
  CL_CHECK(status);
  plain_queue_ = cl::CommandQueue(context_, device_.device, 0, &status);
  CL_CHECK(status);
  read_queue_ = cl::CommandQueue(context_, device_.device, CL_QUEUE_PROFILING_ENABLE, &status);
  CL_CHECK(status);
  apply_memory_limit(device_);
  // A CPU device (PoCL) allocates from this process's memory and aborts when that fails: its
  // memory is what the process may still take (util/memory_budget.h), so the checks refuse instead.
  if (device_.device.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_CPU) {
    const cl_ulong host = available_memory_bytes();
    if (host > 0 && host < device_.global_memory) device_.global_memory = host;
    device_.max_allocation = std::min(device_.max_allocation, device_.global_memory);
  }
}

void ClRuntime::set_profiling(bool on) {
  if (on == profiling_) return;
  // Commands of two queues are not ordered: the other starts once this one is done.
  CL_CHECK(queue().finish());
  profiling_ = on;
}

cl::Program ClRuntime::build(const std::string& name, const std::string& source,
                             const std::string& options) {
  const std::string key = options + '\1' + source;
  const auto built = built_.find(key);
  if (built != built_.end()) return built->second;
  const auto start = HostClock::now();
  const cl::Program program = build_uncached(name, source, options);
  add_host_time(kBuildPrograms, start, HostClock::now());
  built_[key] = program;
  return program;
}

cl::Program ClRuntime::build_uncached(const std::string& name, const std::string& source,
                                      const std::string& options) {
  const std::string cached = cache_path(device_, name, source, options);
  cl_int status = CL_SUCCESS;
  cl::Program program;
  const std::string binary = cached.empty() ? "" : read_binary(cached);
  if (!binary.empty()) {
    const cl::Program::Binaries binaries{std::vector<unsigned char>(binary.begin(), binary.end())};
    program = cl::Program(context_, {device_.device}, binaries, nullptr, &status);
    if (status == CL_SUCCESS && program.build({device_.device}, options.c_str()) == CL_SUCCESS) {
      return program;
    }
  }
  program = cl::Program(context_, source, false, &status);
  CL_CHECK(status);
  if (program.build({device_.device}, options.c_str()) != CL_SUCCESS) {
    const std::string log = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device_.device);
    throw std::runtime_error("OpenCL program '" + name + "' failed to build for " + device_.name +
                             " with options '" + options + "':\n" + log);
  }
  if (!cached.empty()) {
    const std::vector<std::vector<unsigned char>> binaries = program.getInfo<CL_PROGRAM_BINARIES>();
    std::error_code error;
    std::filesystem::create_directories(std::filesystem::path(cached).parent_path(), error);
    const std::string partial = cached + ".partial";
    std::ofstream out(partial, std::ios::binary);
    if (!binaries.empty() && out.write(reinterpret_cast<const char*>(binaries[0].data()),
                                       static_cast<std::streamsize>(binaries[0].size()))) {
      out.close();
      std::filesystem::rename(partial, cached, error);
    }
    std::filesystem::remove(partial, error);
  }
  return program;
}

void ClRuntime::launch(const cl::Kernel& kernel, const std::string& name, const cl::NDRange& global,
                       const cl::NDRange& local) {
  if (!profiling_) {
    const auto start = HostClock::now();
    CL_CHECK(plain_queue_.enqueueNDRangeKernel(kernel, cl::NullRange, global, local));
    add_host_time(name, start, HostClock::now());
    return;
  }
  cl::Event event;
  CL_CHECK(queue_.enqueueNDRangeKernel(kernel, cl::NullRange, global, local, nullptr, &event));
  profiler_.record(name, event);
}

cl::Event ClRuntime::launch_with_event(const cl::Kernel& kernel, const std::string& name,
                                       const cl::NDRange& global, const cl::NDRange& local) {
  const auto start = HostClock::now();
  cl::Event event;
  CL_CHECK(queue().enqueueNDRangeKernel(kernel, cl::NullRange, global, local, nullptr, &event));
  if (profiling_) {
    profiler_.record(name, event);
  } else {
    add_host_time(name, start, HostClock::now());
  }
  return event;
}

void ClRuntime::add_host_time(const std::string& what, HostClock::time_point begin,
                              HostClock::time_point end) {
  HostTotal& total = host_totals_[what];
  ++total.calls;
  total.seconds += std::chrono::duration<double>(end - begin).count();
  if (host_tracing_) {
    const auto since = [&](HostClock::time_point t) {
      return std::chrono::duration<double>(t - host_trace_start_).count();
    };
    host_trace_.push_back({what, since(begin), since(end)});
  }
}

void ClRuntime::set_host_tracing(bool on) {
  host_tracing_ = on;
  host_trace_start_ = HostClock::now();
}

cl::Buffer ClRuntime::allocate(size_t bytes, const std::string& what, cl_mem_flags flags) {
  if (bytes > device_.max_allocation) {
    throw InputError(
        "opencl", what + " needs " + format_bytes(static_cast<double>(bytes)) +
                      " in one buffer, but " + device_.name + " allows " +
                      format_bytes(static_cast<double>(device_.max_allocation)) + " per buffer (" +
                      format_bytes(static_cast<double>(device_.global_memory)) + " in all)");
  }
  cl_int status = CL_SUCCESS;
  // PoCL allocates a buffer at its first use and aborts if it cannot; with ALLOC_HOST_PTR it
  // allocates here and reports a failure, which is refused below.
  if (device_.device.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_CPU) flags |= CL_MEM_ALLOC_HOST_PTR;
  cl::Buffer buffer(context_, flags, std::max<size_t>(bytes, 16), nullptr, &status);
  if (status == CL_MEM_OBJECT_ALLOCATION_FAILURE || status == CL_OUT_OF_RESOURCES ||
      status == CL_OUT_OF_HOST_MEMORY) {
    throw InputError("opencl", what + " needs " + format_bytes(static_cast<double>(bytes)) +
                                   ", more than " + device_.name + " could allocate");
  }
  CL_CHECK(status);
  return buffer;
}

}  // namespace radiosity
