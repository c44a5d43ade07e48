// Kernel sources: embedded at build time, or read from RADIOSITY_KERNEL_DIR for quick edits.
#pragma once

#include <string>

namespace radiosity {

// A folder whose files replace the embedded ones of the same name (kernels/*.cl and the shared
// headers); unset: the embedded text only.
constexpr const char* kKernelDirectoryVariable = "RADIOSITY_KERNEL_DIR";

// The text of one embedded file ("jacobi.cl", "formfactor.h").
std::string kernel_file(const std::string& name);

// The whole program of one kernel file: the file, each `#include "shared/formfactor.h"` or
// `#include "common.cl"` line replaced by that file (looked up by its name alone) the first
// time the program includes it and dropped after. Throws std::logic_error naming the file and
// line of an include that names no embedded file.
std::string program_source(const std::string& kernel_file_name);

}  // namespace radiosity
