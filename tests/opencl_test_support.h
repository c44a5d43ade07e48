// What the OpenCL tests share: the device runtime, seeded random numbers, buffers in and out.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdint>
#include <cstdlib>
#include <cmath>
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
#include "scene/scene.h"
#include "solve/opencl/kernel_setup.h"
#include "util/numbers.h"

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

// The materials of the random test scenes, and their indices.
constexpr int kGreyMaterial = 0, kRedMaterial = 1, kLightMaterial = 2, kOccluderMaterial = 3;
inline std::vector<Material> random_scene_materials() {
  return {Material{"grey", glm::dvec3(0.5), glm::dvec3(0.0)},
          Material{"red", glm::dvec3(0.8, 0.3, 0.2), glm::dvec3(0.0)},
          Material{"light", glm::dvec3(0.3), glm::dvec3(5.0, 4.0, 3.0)},
          Material{"occluder", glm::dvec3(0.2), glm::dvec3(0.0)}};
}

// A convex planar polygon with a random normal around `center` (moved by up to `jitter` along
// each axis, drawn after the normal): corners on an ellipse of semi-axes `radius` and a random
// 0.55 to 1 of it at increasing angles, so counter-clockwise about the normal.
inline Polygon random_polygon(Random& random, glm::dvec3 center, int corner_count, double radius,
                              int material, double jitter = 0.0) {
  const glm::dvec3 normal = random.direction();
  const glm::dvec3 helper = std::abs(normal.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 tangent = glm::normalize(glm::cross(normal, helper));
  const glm::dvec3 bitangent = glm::cross(normal, tangent);  // tangent x bitangent = normal
  if (jitter > 0.0) {
    center += glm::dvec3(random.uniform(-jitter, jitter), random.uniform(-jitter, jitter),
                         random.uniform(-jitter, jitter));
  }
  const double axis_a = radius, axis_b = radius * random.uniform(0.55, 1.0);
  const double start = random.uniform(0, 2 * kPi);
  const double step = 2 * kPi / corner_count;
  Polygon polygon;
  polygon.material = material;
  for (int k = 0; k < corner_count; ++k) {
    const double angle = start + step * (k + random.uniform(-0.3, 0.3));
    polygon.vertices.push_back(center + axis_a * std::cos(angle) * tangent +
                               axis_b * std::sin(angle) * bitangent);
  }
  return polygon;
}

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
