// A fresh directory for the files of one test, removed afterwards: the fixture of the tests
// that write scenes and outputs.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace radiosity {

template <typename TestBase = ::testing::Test>
class ScratchDirectoryTest : public TestBase {
 protected:
  void SetUp() override {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "radiosity-test-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  // Writes `text` to `name` in the directory, byte for byte; returns its path.
  std::filesystem::path write(const std::string& name, const std::string& text) {
    const std::filesystem::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  // Writes every (name, text) of `files`; returns the path of the first.
  std::filesystem::path write_files(const std::vector<std::pair<std::string, std::string>>& files) {
    for (const auto& [name, text] : files) write(name, text);
    return dir_ / files.front().first;
  }

  std::filesystem::path dir_;
};

}  // namespace radiosity
