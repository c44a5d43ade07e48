// Running the radiosity binary from a test: exit code and what it printed.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace radiosity {
namespace test_run {

// A run that takes longer than this is killed.
constexpr auto kTimeLimit = std::chrono::seconds(60);

struct Run {
  int exit_code = -1;
  std::string out;
  std::string err;
  double seconds = 0.0;  // from the start to the exit
  bool killed = false;   // ran longer than kTimeLimit
};

inline std::string contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs RADIOSITY_BINARY with `args` and this process's environment plus `extra_environment`
// ("NAME=value"), stdin from /dev/null, stdout and stderr through files in `scratch` (a folder).
inline Run run_radiosity(const std::vector<std::string>& args, const std::string& scratch,
                         std::vector<std::string> extra_environment = {}) {
  const std::string out_path = scratch + "/stdout.txt";
  const std::string err_path = scratch + "/stderr.txt";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> words = {RADIOSITY_BINARY};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (char** variable = environ; *variable; ++variable) envp.push_back(*variable);
  for (std::string& variable : extra_environment) envp.push_back(variable.data());
  envp.push_back(nullptr);

  Run run;
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int spawned =
      posix_spawn(&pid, RADIOSITY_BINARY, &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    run.err = std::string("cannot start " RADIOSITY_BINARY ": ") + std::strerror(spawned);
    return run;
  }
  // A run that hangs (on a FIFO, say) is killed and shows as exit code 128 + SIGKILL.
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() - start > kTimeLimit) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      run.killed = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  run.out = contents(out_path);
  run.err = contents(err_path);
  return run;
}

// The stderr lines that start with `prefix` ("error: ", "warning: ").
inline std::vector<std::string> lines_starting(const std::string& text, const std::string& prefix) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) == 0) lines.push_back(line);
  }
  return lines;
}

}  // namespace test_run
}  // namespace radiosity
