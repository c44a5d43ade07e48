// What `radiosity --help` and `--version` print: option groups, help wrapped to 100 columns,
// examples and the environment variables the program reads.
#include "app/help_text.h"

#include <sstream>

#include "cl/device.h"
#include "cl/kernel_source.h"
#include "cl/runtime.h"
#include "git_commit.h"

namespace radiosity {

namespace {

constexpr size_t kHelpColumns = 100;
// Option names and their value type take this many columns; the help text the rest.
constexpr size_t kNameColumns = 30;

}  // namespace

std::string version_line() {
  return std::string("radiosity ") + RADIOSITY_VERSION + " (commit " + kGitCommit + ")";
}

std::shared_ptr<CLI::Formatter> help_formatter() {
  auto formatter = std::make_shared<CLI::Formatter>();
  formatter->column_width(kNameColumns);
  return formatter;
}

std::string wrapped_help(const std::string& text) {
  const size_t width = kHelpColumns - kNameColumns;
  std::istringstream words(text);
  std::string word, wrapped, line;
  while (words >> word) {
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      wrapped += line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  return wrapped + line;
}

std::string setting_help(const Setting& setting) {
  std::string range;
  if (setting.type == SettingType::whole) {
    range = ", " + std::to_string(setting.low) + " to " + std::to_string(setting.high);
  }
  return wrapped_help(std::string(setting.help) + " (default " + setting.default_value + range +
                      "; JSON scene: solver." + setting.key + ")");
}

std::string help_footer() {
  return std::string(
             "\nExamples:\n"
             "  radiosity scenes/cornell-box.json --image box.png\n"
             "      solve the Cornell box (Jacobi, CPU) and write an sRGB image from its camera\n"
             "  radiosity scenes/cornell-box.json --method hierarchical --backend opencl \\\n"
             "      --image box.exr --report report.json\n"
             "      hierarchical radiosity on the first GPU: a linear image and a JSON report\n"
             "  radiosity scenes/furnace-cube.obj --max-edge 0.1 --elements cube.csv --quiet\n"
             "      an OBJ scene (which has no camera): its elements' radiosity as a table\n"
             "  radiosity serve scenes/cornell-box.json\n"
             "      live mode: the viewer at http://127.0.0.1:8080/ changes the light and\n"
             "      shows the box re-converge (radiosity serve --help)\n"
             "  radiosity --list-devices\n"
             "      the OpenCL devices, for --device\n"
             "\nExit codes: 0 converged, 1 failure, 2 bad input (the message names file and "
             "line),\n3 not converged (the outputs hold the estimate so far).\n"
             "\nEnvironment:\n  ") +
         kDeviceEnvironmentVariable +
         "  the OpenCL device when --device is not given (index or part of its name)\n  " +
         kProgramCacheVariable +
         "  a folder where built OpenCL programs are kept between runs\n  " +
         kKernelDirectoryVariable +
         "  a folder whose .cl and shared .h files replace the embedded ones\n  " +
         kDeviceMemoryLimitVariable +
         "=TOTAL[,BUFFER]  bytes: lower the device memory seen, for tests\n";
}

}  // namespace radiosity
