// Uploads of host arrays into new read-only device buffers, counting the bytes.
#pragma once

#include <glm/vec3.hpp>
#include <vector>

#include "cl/runtime.h"

namespace radiosity {

inline cl_float4 float4_of(const glm::dvec3& v, double w = 0.0) {
  return {{static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z),
           static_cast<float>(w)}};
}

// A buffer holding `values` (at least one byte, so empty arrays still bind); adds the bytes
// written to `bytes_uploaded`.
template <typename T>
cl::Buffer upload(ClRuntime& runtime, const std::vector<T>& values, const char* what,
                  size_t& bytes_uploaded, cl_mem_flags flags = CL_MEM_READ_ONLY) {
  const size_t bytes = values.size() * sizeof(T);
  cl::Buffer buffer = runtime.allocate(bytes, what, flags);
  if (bytes > 0) {
    CL_CHECK(runtime.queue().enqueueWriteBuffer(buffer, CL_TRUE, 0, bytes, values.data()));
  }
  bytes_uploaded += bytes;
  return buffer;
}

}  // namespace radiosity
