// Tests of the memory budget: the limits it reads (rlimits), the hierarchy's estimate, and
// hierarchical settings that cannot fit refused at once with exit code 2.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "child_process.h"
#include "mesh/hierarchy.h"
#include "scene/scene_file.h"
#include "scratch_directory.h"
#include "solve/hierarchy_memory.h"
#include "util/memory_budget.h"

namespace radiosity {
namespace {

namespace fs = std::filesystem;
using test_support::Child;
using test_support::Outcome;
using test_support::run_radiosity;

const fs::path kScenes = RADIOSITY_SCENES_DIR;

// The process's address space now, from /proc/self/status.
rlim_t address_space_in_use() {
  std::ifstream status("/proc/self/status");
  for (std::string key; status >> key;) {
    if (key == "VmSize:") {
      rlim_t kilobytes = 0;
      status >> kilobytes;
      return kilobytes * 1024;
    }
  }
  return 0;
}

TEST(MemoryBudget, ReadsTheAddressSpaceLimit) {
  const MemoryBudget unlimited = memory_budget();
  ASSERT_GT(unlimited.bytes, 0u) << "no MemAvailable in /proc/meminfo";
  // In a child, since the limit cannot be raised again.
  const pid_t child = fork();
  if (child == 0) {
    constexpr rlim_t kHeadroom = rlim_t(64) << 20;
    const rlim_t limit = address_space_in_use() + kHeadroom;
    const rlimit address_space{limit, limit};
    if (setrlimit(RLIMIT_AS, &address_space) != 0) _exit(3);
    const MemoryBudget budget = memory_budget();
    const bool named = budget.limited_by.find("ulimit -v") != std::string::npos;
    _exit(budget.bytes <= kHeadroom + (rlim_t(8) << 20) && budget.bytes > 0 && named ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the budget under RLIMIT_AS is not the headroom below it";
}

HierarchicalSettings settings_of(double eps, double min_area, int max_depth) {
  HierarchicalSettings settings;
  settings.eps = eps;
  settings.min_area = min_area;
  settings.max_depth = max_depth;
  return settings;
}

// The closed unit cube: six faces of area 1, each facing the other five.
TEST(HierarchyEstimate, CountsLeavesAndFacingPairsOfTheCube) {
  const Hierarchy cube(load_obj((kScenes / "furnace-cube.obj").string()));
  // Leaves keep 1e-5 of the area 6: 4^7 = 16384 of area 6.1e-5 per face.
  HierarchyEstimate estimate = estimate_hierarchy(cube, settings_of(1e-300, 1e-5, 9));
  EXPECT_DOUBLE_EQ(estimate.leaves, 6 * 16384.0);
  EXPECT_DOUBLE_EQ(estimate.facing_leaf_pairs, 6 * 5 * 16384.0 * 16384.0);
  EXPECT_DOUBLE_EQ(estimate.links, estimate.facing_leaf_pairs);
  EXPECT_DOUBLE_EQ(estimate.bytes, estimate.links * kHierarchyBytesPerLink);

  // max-depth 3 stops first; eps 1e-4 stops the links first.
  estimate = estimate_hierarchy(cube, settings_of(1e-4, 1e-5, 3));
  EXPECT_DOUBLE_EQ(estimate.leaves, 6 * 64.0);
  EXPECT_DOUBLE_EQ(estimate.facing_leaf_pairs, 6 * 5 * 64.0 * 64.0);
  estimate = estimate_hierarchy(cube, settings_of(1e-4, 1e-5, 9));
  EXPECT_DOUBLE_EQ(estimate.links, kLinksPerInverseEps / 1e-4);
}

// The default settings of every scene in scenes/ stay far inside a small machine.
TEST(HierarchyEstimate, DefaultSettingsNeedLittle) {
  for (const char* scene : {"cornell-box.obj", "thesis-box.obj", "bright-cube.obj", "occluder.obj",
                            "facing-plates.obj"}) {
    const Hierarchy roots(load_obj((kScenes / scene).string()));
    const HierarchyEstimate estimate = estimate_hierarchy(roots, HierarchicalSettings{});
    EXPECT_LT(estimate.bytes, double(64 << 20)) << scene;
    EXPECT_GT(estimate.links, 0.0) << scene;
  }
}

// AddressSanitizer reserves terabytes of address space for its shadow memory: a binary built
// with it cannot start under an address-space limit.
#ifdef __SANITIZE_ADDRESS__
constexpr bool kAddressSpaceLimitsWork = false;
#else
constexpr bool kAddressSpaceLimitsWork = true;
#endif

class MemoryRefusal : public ScratchDirectoryTest<> {
 protected:
  std::vector<std::string> hierarchical(const std::string& eps,
                                        std::vector<std::string> more = {}) const {
    std::vector<std::string> args = {(kScenes / "cornell-box.json").string(),
                                     "--method",
                                     "hierarchical",
                                     "--eps",
                                     eps,
                                     "--quiet",
                                     "--report",
                                     (dir_ / "out/report.json").string()};
    args.insert(args.end(), more.begin(), more.end());
    return args;
  }
  // Exit code 2, one error line that names the settings and what fits, and no output.
  void expect_refusal(const Outcome& outcome, const std::string& eps, const std::string& limit) {
    EXPECT_EQ(outcome.exit_code, 2) << outcome.err;
    EXPECT_EQ(outcome.err.rfind("error: hierarchical radiosity: --eps " + eps, 0), 0u)
        << outcome.err;
    EXPECT_EQ(outcome.err.find('\n'), outcome.err.size() - 1) << outcome.err;
    for (const std::string& word : {std::string("--min-area"), std::string("--max-depth"),
                                    std::string("links surely fit: use --eps"), limit}) {
      EXPECT_NE(outcome.err.find(word), std::string::npos) << word << " in " << outcome.err;
    }
    EXPECT_FALSE(fs::exists(dir_ / "out"));
  }
};

TEST_F(MemoryRefusal, ATinyEpsIsRefusedAtOnce) {
  const Outcome outcome = run_radiosity(hierarchical("1e-300"), dir_);
  expect_refusal(outcome, "1e-300", "of memory is available");
  EXPECT_LT(outcome.cpu_seconds, 1.0);
}

TEST_F(MemoryRefusal, AnAddressSpaceLimitIsRespected) {
  if (!kAddressSpaceLimitsWork) GTEST_SKIP() << "AddressSanitizer cannot run under RLIMIT_AS";
  // 1e-9 makes at least 250 million links (10 GB): refused under a 2 GiB address space, at once.
  const Outcome outcome = run_radiosity(hierarchical("1e-09"), dir_, rlim_t(2) << 30);
  expect_refusal(outcome, "1e-09", "under the address-space limit (ulimit -v)");
  EXPECT_LT(outcome.cpu_seconds, 1.0);
}

// 1e-6 passes the estimate (a few MB) but needs a few hundred MB: the solve stops before the
// refinement round that cannot fit, instead of failing inside an allocation. (The limits here
// count the address space of the libraries the program maps too: it maps no image libraries
// until it writes an image.)
TEST_F(MemoryRefusal, ARefinementRoundThatCannotFitIsRefused) {
  if (!kAddressSpaceLimitsWork) GTEST_SKIP() << "AddressSanitizer cannot run under RLIMIT_AS";
  const Outcome outcome =
      run_radiosity(hierarchical("1e-06", {"--threads", "2"}), dir_, rlim_t(300) << 20);
  EXPECT_EQ(outcome.exit_code, 2) << outcome.err;
  EXPECT_EQ(outcome.err.rfind("error: hierarchical radiosity: refining would add about ", 0), 0u)
      << outcome.err;
  EXPECT_NE(outcome.err.find("under the address-space limit (ulimit -v)"), std::string::npos)
      << outcome.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// PoCL aborted (SIGABRT, an assertion) when a buffer it had accepted could not be allocated at
// its first use; now the allocation is refused cleanly, exit code 2, whichever step meets it.
TEST_F(MemoryRefusal, TheCpuDeviceRefusesInsteadOfAborting) {
  if (!kAddressSpaceLimitsWork) GTEST_SKIP() << "AddressSanitizer cannot run under RLIMIT_AS";
  const Outcome outcome =
      run_radiosity(hierarchical("1e-06", {"--backend", "opencl"}), dir_, rlim_t(700) << 20);
  EXPECT_EQ(outcome.exit_code, 2) << outcome.err;
  EXPECT_EQ(outcome.err.rfind("error: ", 0), 0u) << outcome.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

}  // namespace
}  // namespace radiosity
