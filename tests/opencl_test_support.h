// What the OpenCL tests share: the device runtime, seeded random numbers, buffers in and out.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "cl/device.h"
#include "cl/kernel_source.h"
#include "cl/runtime.h"
#include "solve/opencl/kernel_setup.h"

namespace radiosity::test_support {

namespace fs = std::filesystem;

// The build options and work-group sizes of opencl_solver.cpp, which the kernels require.
inline const std::string kGroupOptions = group_options();
constexpr size_t kFormFactorGroupWidth = 64;
constexpr size_t kShootGroupSize = 64;

constexpr const char* kMemoryLimitVariable = "RADIOSITY_DEVICE_MEMORY_LIMIT";
// Variables that change what every test here sees; each test starts with them unset.
inline const char* const kRuntimeVariables[] = {kMemoryLimitVariable, kKernelDirectoryVariable,
                                                kProgramCacheVariable};

inline const float kPoison = std::numeric_limits<float>::quiet_NaN();
constexpr cl_int kIntPoison = -123456789;

// Sets (or, with nullopt, removes) an environment variable and restores it when destroyed.
class ScopedEnvironment {
 public:
  ScopedEnvironment(const char* name, const std::optional<std::string>& value) : name_(name) {
    if (const char* old = std::getenv(name)) previous_ = old;
    if (value) {
      setenv(name, value->c_str(), 1);
    } else {
      unsetenv(name);
    }
  }
  ~ScopedEnvironment() {
    if (previous_) {
      setenv(name_.c_str(), previous_->c_str(), 1);
    } else {
      unsetenv(name_.c_str());
    }
  }
  ScopedEnvironment(const ScopedEnvironment&) = delete;
  ScopedEnvironment& operator=(const ScopedEnvironment&) = delete;

 private:
  std::string name_;
  std::optional<std::string> previous_;
};

// A fresh directory, removed with its contents when destroyed.
class TemporaryDirectory {
 public:
  TemporaryDirectory() {
    std::string pattern = (fs::temp_directory_path() / "radiosity-opencl-XXXXXX").string();
    if (mkdtemp(pattern.data())) path_ = pattern;
  }
  ~TemporaryDirectory() {
    std::error_code ignored;
    if (!path_.empty()) fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Uniform numbers from mt19937's exactly specified output (the standard distributions differ
// between libraries), so a seed gives the same inputs everywhere.
class Random {
 public:
  explicit Random(uint32_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 8) * (1.0 / 16777216.0); }
  double uniform(double low, double high) { return low + (high - low) * uniform(); }
  size_t below(size_t n) { return static_cast<size_t>(uniform() * static_cast<double>(n)); }
  glm::dvec3 direction() {
    while (true) {
      const glm::dvec3 v(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
      const double length = glm::length(v);
      if (length > 0.1 && length <= 1.0) return v / length;
    }
  }

 private:
  std::mt19937 engine_;
};

// Never destroyed: OpenCL drivers may already be unloading when static destructors run.
inline ClRuntime& shared_runtime() {
  static ClRuntime* runtime = new ClRuntime(choose_device(""));
  return *runtime;
}

// Every test skips without a device and runs with the runtime's environment variables unset.
class OpenClTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (list_devices().empty()) GTEST_SKIP() << "no OpenCL device";
    for (const char* name : kRuntimeVariables) {
      cleared_.push_back(std::make_unique<ScopedEnvironment>(name, std::nullopt));
    }
  }

 private:
  std::vector<std::unique_ptr<ScopedEnvironment>> cleared_;
};

inline cl::Program build_program(ClRuntime& runtime, const std::string& file) {
  const std::string name = file.substr(0, file.find('.'));
  return runtime.build(name, program_source(file), kGroupOptions);
}

template <typename T>
cl::Buffer upload(ClRuntime& runtime, const std::vector<T>& values) {
  cl::Buffer buffer = runtime.allocate(values.size() * sizeof(T), "test input");
  CL_CHECK(runtime.queue().enqueueWriteBuffer(buffer, CL_TRUE, 0, values.size() * sizeof(T),
                                              values.data()));
  return buffer;
}

template <typename T>
std::vector<T> download(ClRuntime& runtime, const cl::Buffer& buffer, size_t count) {
  std::vector<T> values(count);
  CL_CHECK(runtime.queue().enqueueReadBuffer(buffer, CL_TRUE, 0, count * sizeof(T), values.data()));
  return values;
}

// A buffer of `count` values of T, every one `poison`.
template <typename T>
cl::Buffer poisoned(ClRuntime& runtime, size_t count, T poison) {
  cl::Buffer buffer = runtime.allocate(count * sizeof(T), "test output");
  CL_CHECK(runtime.queue().enqueueFillBuffer(buffer, poison, 0, count * sizeof(T)));
  return buffer;
}

inline cl_float4 float4_of(const glm::dvec3& v, double w = 0.0) {
  return {{static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z),
           static_cast<float>(w)}};
}

inline bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

inline bool same_bits4(const cl_float4& a, const cl_float4& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace radiosity::test_support
