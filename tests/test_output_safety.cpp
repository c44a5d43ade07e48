// Tests of the outputs' safety: an existing output is the old file or the complete new one
// (full disk, signals), temporaries cannot be pre-empted by symlinks, special files and "-"
// are written directly, never replaced.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "child_process.h"
#include "output/output_file.h"
#include "scratch_directory.h"

namespace radiosity {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using test_support::Child;
using test_support::kRunTimeLimit;
using test_support::Outcome;
using test_support::read_file;
using test_support::run_radiosity;

const fs::path kScenes = RADIOSITY_SCENES_DIR;
const std::vector<std::string> kFastSolve = {"--max-edge", "0.25", "--visibility-rays", "2",
                                             "--quiet"};

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// The names in `dir` that look like temporaries (".NAME.partial-XXXXXX", or the old
// "NAME.partial-PID.ext").
std::vector<std::string> temporaries_in(const fs::path& dir) {
  std::vector<std::string> found;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".partial") != std::string::npos) found.push_back(name);
  }
  return found;
}

bool is_link(const fs::path& path) { return fs::is_symlink(fs::symlink_status(path)); }

// Reads a FIFO until its writer closes it or `child` ends without opening it.
std::string read_fifo(const fs::path& fifo, Child& child) {
  const int descriptor = open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  if (descriptor < 0) return "cannot open the FIFO: " + std::string(std::strerror(errno));
  std::string data;
  char buffer[65536];
  // Linux reports no hang-up on a FIFO that no writer has opened yet.
  for (bool open_ended = false; !open_ended;) {
    pollfd wait{descriptor, POLLIN, 0};
    if (poll(&wait, 1, 10) == 0) {
      if (!child.running()) break;
      continue;
    }
    const ssize_t count = read(descriptor, buffer, sizeof buffer);
    if (count > 0) data.append(buffer, static_cast<size_t>(count));
    open_ended = count == 0 || (count < 0 && errno != EAGAIN && errno != EINTR);
  }
  close(descriptor);
  return data;
}

class OutputSafety : public ScratchDirectoryTest<> {
 protected:
  void TearDown() override {
    if (mounted_) umount2(disk().c_str(), MNT_DETACH);
    ScratchDirectoryTest::TearDown();
  }
  std::vector<std::string> fast_run(std::vector<std::string> outputs) const {
    std::vector<std::string> args = {(kScenes / "facing-plates.json").string()};
    args.insert(args.end(), kFastSolve.begin(), kFastSolve.end());
    args.insert(args.end(), outputs.begin(), outputs.end());
    return args;
  }
  // Mounts a 64 KiB tmpfs on disk() in a mount namespace of this test's own (so nothing
  // outside it sees the mount), which the children inherit. False where that is not allowed.
  bool mount_small_disk() {
    fs::create_directory(disk());
    if (unshare(CLONE_NEWNS) != 0) return false;
    if (mount("none", "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) return false;
    if (mount("tmpfs", disk().c_str(), "tmpfs", 0, "size=64k") != 0) return false;
    mounted_ = true;
    return true;
  }
  fs::path disk() const { return dir_ / "disk"; }
  // Writes a filler file until the disk refuses more.
  void fill_disk() {
    const int descriptor = open((disk() / "filler").c_str(), O_WRONLY | O_CREAT, 0644);
    ASSERT_GE(descriptor, 0);
    const std::string block(4096, 'x');
    while (::write(descriptor, block.data(), block.size()) > 0) {
    }
    EXPECT_EQ(errno, ENOSPC);
    for (char byte = 'x'; ::write(descriptor, &byte, 1) == 1;) {
    }
    close(descriptor);
  }

  bool mounted_ = false;
};

TEST_F(OutputSafety, TheOldFileStaysUntilTheNewOneIsComplete) {
  const fs::path target = dir_ / "report.json";
  write_file(target, "old");
  {
    OutputFile file(target.string());
    EXPECT_TRUE(file.replaces_path());
    file.write("new ");
    file.write("report");
    EXPECT_EQ(read_file(target), "old");
    const std::vector<std::string> temporaries = temporaries_in(dir_);
    ASSERT_EQ(temporaries.size(), 1u);
    EXPECT_EQ(temporaries[0].rfind(".report.json.partial-", 0), 0u) << temporaries[0];
    EXPECT_EQ(temporaries[0].find(std::to_string(getpid())), std::string::npos)
        << "the temporary's name holds the process id: " << temporaries[0];
    commit_output(file);
  }
  EXPECT_EQ(read_file(target), "new report");
  EXPECT_TRUE(temporaries_in(dir_).empty());

  {
    OutputFile abandoned(target.string());
    abandoned.write("never committed");
  }
  EXPECT_EQ(read_file(target), "new report");
  EXPECT_TRUE(temporaries_in(dir_).empty());
}

TEST_F(OutputSafety, TemporaryNamesDifferAndPreCreatedSymlinksAreNotFollowed) {
  const fs::path victim = dir_ / "victim.txt";
  write_file(victim, "victim");
  // The names the old writer used (NAME.partial-PID.ext), pointing at the victim.
  const std::string pid = std::to_string(getpid());
  const std::vector<fs::path> traps = {dir_ / ("report.partial-" + pid + ".json"),
                                       dir_ / (".report.json.partial-" + pid)};
  for (const fs::path& trap : traps) fs::create_symlink(victim, trap);

  const fs::path target = dir_ / "report.json";
  OutputFile first(target.string());
  OutputFile second(target.string());
  first.write("first");
  second.write("second");
  std::vector<std::string> names = temporaries_in(dir_);
  EXPECT_EQ(names.size(), traps.size() + 2);
  commit_output(first);
  commit_output(second);
  EXPECT_EQ(read_file(target), "second");
  EXPECT_EQ(read_file(victim), "victim");
  for (const fs::path& trap : traps) EXPECT_TRUE(is_link(trap)) << trap;
  EXPECT_EQ(temporaries_in(dir_).size(), traps.size());
}

// The documented choice: a symlink at an output's path is replaced by the new file; the file
// it pointed to is never written.
TEST_F(OutputSafety, ASymlinkAtThePathIsReplacedNotWrittenThrough) {
  const fs::path victim = dir_ / "victim.csv";
  write_file(victim, "victim");
  const fs::path target = dir_ / "elements.csv";
  fs::create_symlink(victim, target);
  OutputFile file(target.string());
  file.write("new");
  commit_output(file);
  EXPECT_FALSE(is_link(target));
  EXPECT_EQ(read_file(target), "new");
  EXPECT_EQ(read_file(victim), "victim");
}

TEST_F(OutputSafety, TheReplacedFileKeepsItsPermissions) {
  const fs::path target = dir_ / "report.json";
  write_file(target, "old");
  fs::permissions(target, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  OutputFile file(target.string());
  file.write("new");
  commit_output(file);
  EXPECT_EQ(fs::status(target).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);

  const mode_t mask = umask(022);
  const fs::path fresh = dir_ / "fresh.json";
  OutputFile new_file(fresh.string());
  commit_output(new_file);
  umask(mask);
  EXPECT_EQ(fs::status(fresh).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                fs::perms::others_read);
}

TEST_F(OutputSafety, AFifoIsWrittenDirectlyAndStaysAFifo) {
  const fs::path fifo = dir_ / "elements.fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const fs::path link = dir_ / "elements.csv";
  fs::create_symlink(fifo, link);
  Child child(fast_run({"--elements", link.string()}), dir_);
  const std::string received = read_fifo(fifo, child);
  const Outcome outcome = child.finish();
  EXPECT_EQ(outcome.exit_code, 0) << outcome.err;
  EXPECT_EQ(received.rfind("surface,x,y,z,area,r,g,b\n", 0), 0u) << received.substr(0, 200);
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  EXPECT_TRUE(is_link(link));
  EXPECT_TRUE(temporaries_in(dir_).empty());
}

TEST_F(OutputSafety, DashWritesToStandardOutput) {
  const Outcome outcome = run_radiosity(fast_run({"--report", "-"}), dir_);
  EXPECT_EQ(outcome.exit_code, 0) << outcome.err;
  EXPECT_FALSE(fs::exists(dir_ / "-"));
  EXPECT_EQ(outcome.out.rfind("{", 0), 0u) << outcome.out;
  EXPECT_NE(outcome.out.find("\"method\": \"jacobi\""), std::string::npos) << outcome.out;
}

TEST_F(OutputSafety, DevStdoutIsWrittenNotReplaced) {
  struct stat before {};
  ASSERT_EQ(lstat("/dev/stdout", &before), 0);
  // Without --quiet: the summary goes to stderr, out of the way of the data.
  const Outcome outcome =
      run_radiosity({(kScenes / "facing-plates.json").string(), "--max-edge", "0.25",
                     "--visibility-rays", "2", "--elements", "/dev/stdout"},
                    dir_);
  EXPECT_EQ(outcome.exit_code, 0) << outcome.err;
  EXPECT_EQ(outcome.out.rfind("surface,x,y,z,area,r,g,b\n", 0), 0u) << outcome.out.substr(0, 200);
  EXPECT_EQ(outcome.out.find("converged"), std::string::npos) << "the summary is in the data";
  EXPECT_NE(outcome.err.find("converged"), std::string::npos) << outcome.err;
  struct stat after {};
  ASSERT_EQ(lstat("/dev/stdout", &after), 0);
  EXPECT_EQ(after.st_ino, before.st_ino);
  if (S_ISLNK(before.st_mode) && !S_ISLNK(after.st_mode)) {
    // What the old writer did as root: put the machine's symlink back.
    ADD_FAILURE() << "/dev/stdout was replaced by a regular file; restoring the symlink";
    unlink("/dev/stdout");
    EXPECT_EQ(symlink("/proc/self/fd/1", "/dev/stdout"), 0);
  }
  EXPECT_TRUE(temporaries_in("/dev").empty());
}

// Each kind of output on a full disk: exit code 1, one error naming the file and the cause,
// the old file intact and no temporary left.
TEST_F(OutputSafety, AFullDiskKeepsTheOldFile) {
  if (!mount_small_disk()) {
    GTEST_SKIP() << "cannot mount a small tmpfs here (needs root and mount namespaces): "
                 << std::strerror(errno);
  }
  std::vector<std::string> names = {"elements.csv", "report.json", "mesh.glb", "mesh.ply"};
#if RADIOSITY_HAVE_IMAGES
  names.insert(names.end(), {"image.png", "image.exr"});
#endif
  for (const std::string& name : names) write_file(disk() / name, "old " + name);
  fill_disk();
  for (const std::string& name : names) {
    const std::string flag = name == "elements.csv"  ? "--elements"
                             : name == "report.json" ? "--report"
                             : name.rfind("mesh", 0) == 0 ? "--export"
                                                     : "--image";
    const fs::path target = disk() / name;
    const Outcome outcome = run_radiosity(fast_run({flag, target.string()}), dir_);
    EXPECT_EQ(outcome.exit_code, 1) << name << ": " << outcome.err;
    EXPECT_NE(outcome.err.find("error: " + target.string()), std::string::npos) << outcome.err;
    EXPECT_NE(outcome.err.find("No space left on device"), std::string::npos) << outcome.err;
    EXPECT_EQ(read_file(target), "old " + name);
    EXPECT_EQ(temporaries_in(disk()), std::vector<std::string>()) << name;
  }
}

// The child writes its report to a temporary, then blocks opening a FIFO that nobody reads:
// a signal then always comes mid-output.
class OutputSafetySignal : public OutputSafety, public ::testing::WithParamInterface<int> {};

TEST_P(OutputSafetySignal, LeavesNoTemporaryAndTheOldFile) {
  const int signal = GetParam();
  const fs::path report = dir_ / "report.json";
  write_file(report, "old");
  const fs::path fifo = dir_ / "nobody-reads";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  Child child(fast_run({"--elements", fifo.string(), "--report", report.string()}), dir_);
  const auto start = Clock::now();
  while (temporaries_in(dir_).empty() && child.running() && Clock::now() - start < kRunTimeLimit) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_FALSE(temporaries_in(dir_).empty()) << "the report's temporary never appeared";
  kill(child.pid(), signal);
  const Outcome outcome = child.finish();
  EXPECT_EQ(outcome.exit_code, 128 + signal) << outcome.err;
  EXPECT_EQ(temporaries_in(dir_), std::vector<std::string>());
  EXPECT_EQ(read_file(report), "old");
}

INSTANTIATE_TEST_SUITE_P(Signals, OutputSafetySignal, ::testing::Values(SIGTERM, SIGINT, SIGHUP),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return std::string(sigabbrev_np(info.param));
                         });

}  // namespace
}  // namespace radiosity
