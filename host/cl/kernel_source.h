// Kernel sources: embedded at build time, or read from RADIOSITY_KERNEL_DIR for quick edits.
#pragma once

#include <initializer_list>
#include <string>

namespace radiosity {

// A folder whose files replace the embedded ones of the same name (kernels/*.cl and the shared
// headers); unset: the embedded text only.
constexpr const char* kKernelDirectoryVariable = "RADIOSITY_KERNEL_DIR";

// The text of one embedded file ("jacobi.cl", "formfactor.h").
std::string kernel_file(const std::string& name);

// The whole program for one kernel file: the shared headers, common.cl and block_scan.cl, then
// the file.
std::string program_source(const std::string& kernel_file_name);
// The same with several kernel files, in order (the later may use what the earlier define).
std::string program_source(std::initializer_list<std::string> kernel_file_names);

}  // namespace radiosity
