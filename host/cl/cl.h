// The OpenCL C++ bindings as this project uses them, and the error check that every call goes
// through.
#pragma once

#define CL_HPP_TARGET_OPENCL_VERSION 120
#define CL_HPP_MINIMUM_OPENCL_VERSION 120
#define CL_HPP_CL_1_2_DEFAULT_BUILD
#include <CL/opencl.hpp>
#include <stdexcept>
#include <string>

namespace radiosity {

// The symbolic name of an OpenCL error code ("CL_OUT_OF_RESOURCES").
const char* cl_error_name(cl_int code);

class ClError : public std::runtime_error {
 public:
  ClError(const std::string& call, cl_int code)
      : std::runtime_error(call + " failed: " + cl_error_name(code) + " (" + std::to_string(code) +
                           ")"),
        code_(code) {}
  cl_int code() const { return code_; }

 private:
  cl_int code_;
};

}  // namespace radiosity

// Throws ClError naming the call's text when it does not return CL_SUCCESS.
#define CL_CHECK(call)                                                                       \
  do {                                                                                       \
    const cl_int cl_check_status_ = (call);                                                  \
    if (cl_check_status_ != CL_SUCCESS) throw ::radiosity::ClError(#call, cl_check_status_); \
  } while (0)
