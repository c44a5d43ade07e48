// The radiosity binary as a child process of a test: started in a folder, with an optional
// address-space limit, waited for with a time limit.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace radiosity::test_support {

namespace fs = std::filesystem;

// A run that takes longer than this is killed and fails its test.
constexpr auto kRunTimeLimit = std::chrono::seconds(60);

inline std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

struct Outcome {
  int exit_code = -1;  // 128 + N for a process ended by signal N
  std::string out;
  std::string err;
  double seconds = 0.0;
  double cpu_seconds = 0.0;  // user and system time, which a loaded machine does not stretch
};

// The radiosity binary, started in `dir` with stdout and stderr into files there, and (where
// given) an address-space limit.
class Child {
 public:
  Child(const std::vector<std::string>& args, const fs::path& dir,
        std::optional<rlim_t> address_space = std::nullopt)
      : dir_(dir), start_(std::chrono::steady_clock::now()) {
    std::vector<std::string> words = {RADIOSITY_BINARY};
    words.insert(words.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& word : words) argv.push_back(word.data());
    argv.push_back(nullptr);
    const std::string out = (dir / "stdout.txt").string();
    const std::string err = (dir / "stderr.txt").string();
    pid_ = fork();
    if (pid_ == 0) {
      const int null = open("/dev/null", O_RDONLY);
      const int out_fd = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err_fd = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (null < 0 || out_fd < 0 || err_fd < 0 || dup2(null, 0) < 0 || dup2(out_fd, 1) < 0 ||
          dup2(err_fd, 2) < 0 || chdir(dir.c_str()) != 0) {
        _exit(126);
      }
      if (address_space) {
        const rlimit limit{*address_space, *address_space};
        if (setrlimit(RLIMIT_AS, &limit) != 0) _exit(126);
      }
      execv(argv[0], argv.data());
      _exit(127);
    }
  }
  ~Child() {
    if (pid_ > 0 && !waited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  bool running() {
    int status = 0;
    rusage usage{};
    if (waited_ || wait4(pid_, &status, WNOHANG, &usage) == 0) return !waited_;
    waited_ = true;
    status_ = status;
    cpu_seconds_ = usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
                   1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    return false;
  }
  Outcome finish() {
    while (running()) {
      if (std::chrono::steady_clock::now() - start_ > kRunTimeLimit) {
        kill(pid_, SIGKILL);
        ADD_FAILURE() << "radiosity ran longer than " << kRunTimeLimit.count() << " s; killed";
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    Outcome outcome;
    outcome.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    outcome.cpu_seconds = cpu_seconds_;
    outcome.exit_code = WIFEXITED(status_) ? WEXITSTATUS(status_) : 128 + WTERMSIG(status_);
    outcome.out = read_file(dir_ / "stdout.txt");
    outcome.err = read_file(dir_ / "stderr.txt");
    return outcome;
  }

 private:
  fs::path dir_;
  std::chrono::steady_clock::time_point start_;
  pid_t pid_ = -1;
  bool waited_ = false;
  int status_ = 0;
  double cpu_seconds_ = 0.0;
};

inline Outcome run_radiosity(const std::vector<std::string>& args, const fs::path& dir,
                             std::optional<rlim_t> address_space = std::nullopt) {
  return Child(args, dir, address_space).finish();
}

}  // namespace radiosity::test_support
