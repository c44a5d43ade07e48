// The CPU this process runs on, as reports and the command line name it.
#pragma once

#include <string>

namespace radiosity {

// "model name" of /proc/cpuinfo, or "unknown CPU".
std::string cpu_model_name();

}  // namespace radiosity
