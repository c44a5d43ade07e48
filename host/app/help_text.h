// What `radiosity --help` and `--version` print: option groups, help wrapped to 100 columns,
// examples and the environment variables the program reads.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "app/settings_table.h"

namespace radiosity {

// The --help sections, in the order they are first used.
constexpr const char* kSolverGroup = "Solver";
constexpr const char* kHierarchicalGroup = "Hierarchical radiosity (--method hierarchical)";
constexpr const char* kOpenClGroup = "OpenCL (--backend opencl)";
constexpr const char* kOutputGroup = "Input and output";
constexpr const char* kImageGroup = "Images (--image)";

// "radiosity 0.1.0 (commit 1a2b3c4d5e6f)": the commit the build was made from, or "unknown".
std::string version_line();
// The formatter of --help: option names in a column, their help wrapped beside it.
std::shared_ptr<CLI::Formatter> help_formatter();
// `text` wrapped to fit beside the option names.
std::string wrapped_help(const std::string& text);
// A setting's help with its default, wrapped.
std::string setting_help(const Setting& setting);
// The examples and the environment variables, after the options.
std::string help_footer();

}  // namespace radiosity
