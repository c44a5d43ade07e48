// program_source: a kernel file with the files it includes written in, each once, and #line
// directives that keep the compiler's messages on each file's own lines.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <stdexcept>
#include <string>

#include "cl/kernel_source.h"
#include "opencl_test_support.h"

namespace radiosity {
namespace {

using namespace test_support;

size_t occurrences(const std::string& text, const std::string& part) {
  size_t count = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++count;
  return count;
}

class KernelSource : public ::testing::Test {
 protected:
  void write(const std::string& name, const std::string& text) {
    std::ofstream(folder_.path() / name) << text;
  }
  const TemporaryDirectory folder_;
  const ScopedEnvironment directory_{kKernelDirectoryVariable, folder_.path().string()};
};

// Each file once, in the order first included, by its name alone (the folder of the C++ side,
// shared/, does not matter); the lines after an include keep their numbers.
TEST_F(KernelSource, WritesEachIncludedFileOnceWhereItIsFirstIncluded) {
  write("inner_test.h", "int inner_value;\n");
  write("middle_test.cl", "#include \"shared/inner_test.h\"\nint middle_value;\n");
  write("outer_test.cl",
        "// outer\n#include \"middle_test.cl\"\n  #  include \"inner_test.h\"\nint outer_value;\n");
  const std::string source = program_source("outer_test.cl");
  EXPECT_EQ(occurrences(source, "int inner_value;"), 1u) << source;
  EXPECT_EQ(occurrences(source, "#include"), 0u) << source;
  EXPECT_LT(source.find("inner_value"), source.find("middle_value")) << source;
  EXPECT_LT(source.find("middle_value"), source.find("outer_value")) << source;
  EXPECT_NE(source.find("#line 4 \"outer_test.cl\"\nint outer_value;"), std::string::npos)
      << source;
  EXPECT_NE(source.find("#line 2 \"middle_test.cl\"\nint middle_value;"), std::string::npos)
      << source;
}

TEST_F(KernelSource, AnIncludeOfNoFileNamesTheFileAndLine) {
  write("middle_test.cl", "int a;\n\n#include \"shared/missing_test.h\"\n");
  write("outer_test.cl", "#include \"middle_test.cl\"\n");
  try {
    program_source("outer_test.cl");
    ADD_FAILURE() << "an include of no file was written in";
  } catch (const std::logic_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("outer_test.cl:1"), std::string::npos) << message;
    EXPECT_NE(message.find("middle_test.cl:3"), std::string::npos) << message;
    EXPECT_NE(message.find("missing_test.h"), std::string::npos) << message;
  }
}

// Every kernel file includes what it uses: each program builds from its own file alone.
TEST_F(KernelSource, EveryKernelFileBuildsFromItsOwnIncludes) {
  for (const char* file :
       {"scan.cl", "reduce.cl", "copy.cl", "formfactor_matrix.cl", "jacobi.cl", "progressive.cl",
        "hierarchy_oracle.cl", "hierarchy_refine.cl", "hierarchy_links.cl", "hierarchy_merge.cl",
        "hierarchy_solve.cl", "hierarchy.cl"}) {
    SCOPED_TRACE(file);
    EXPECT_NO_THROW(shared_runtime().build(std::string("own_") + file, program_source(file),
                                           kGroupOptions));
  }
}

// A compiler's message about an included file names that file and its line.
TEST_F(KernelSource, ABuildErrorNamesTheIncludedFileAndLine) {
  write("broken_test.h", "// fine\nint broken = undeclared_in_included_file;\n");
  write("kernel_test.cl", "#include \"shared/broken_test.h\"\n__kernel void k(void) {}\n");
  std::string message;
  try {
    shared_runtime().build("kernel_test", program_source("kernel_test.cl"), kGroupOptions);
    ADD_FAILURE() << "the broken program built";
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  EXPECT_TRUE(std::regex_search(message, std::regex("broken_test\\.h:2:"))) << message;
}

}  // namespace
}  // namespace radiosity
