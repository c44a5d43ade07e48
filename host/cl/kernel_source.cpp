// Kernel sources: embedded at build time, or read from RADIOSITY_KERNEL_DIR for quick edits.
#include "cl/kernel_source.h"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "embedded_sources.h"

namespace radiosity {

std::string kernel_file(const std::string& name) {
  const char* directory = std::getenv(kKernelDirectoryVariable);
  if (directory && *directory) {
    std::ifstream in(std::string(directory) + "/" + name);
    if (in) {
      std::ostringstream text;
      text << in.rdbuf();
      return text.str();
    }
  }
  for (const EmbeddedSource& source : kEmbeddedSources) {
    if (name == source.name) return source.text;
  }
  throw std::logic_error("no embedded kernel source named " + name);
}

std::string program_source(const std::string& kernel_file_name) {
  return program_source({kernel_file_name});
}

std::string program_source(std::initializer_list<std::string> kernel_file_names) {
  std::string source;
  for (const char* part :
       {"kernel_args.h", "hierarchy_kernel_args.h", "uniform_kernel_args.h", "formfactor.h", "pair_formfactor.h",
        "sampling.h", "hierarchy_geometry.h", "hierarchical_link.h", "ambient_correction.h",
        "common.cl", "block_scan.cl"}) {
    source += kernel_file(part) + "\n";
  }
  for (const std::string& name : kernel_file_names) source += kernel_file(name) + "\n";
  return source;
}

}  // namespace radiosity
