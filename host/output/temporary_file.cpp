// TemporaryFile: a new file beside an output, under a name nobody can guess or pre-empt, that
// is removed again if SIGINT, SIGTERM, SIGHUP or SIGPIPE stops the process before it is renamed
// into place.
#include "output/temporary_file.h"

#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace radiosity {

namespace {

constexpr int kCleanedUpSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGPIPE};

// The temporaries that exist now, for the signal handler, which may only read what is already
// in memory: fixed slots, each path written before its slot is marked live.
constexpr int kSlotCount = 256;
enum SlotState : int { kFree, kFilling, kLive };
struct Slot {
  std::atomic<int> state{kFree};
  char path[PATH_MAX];
};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler reads slot states");
Slot registry[kSlotCount];

// Async-signal-safe only: unlink and raise. SA_RESETHAND has restored the default action, so
// the raised signal ends the process, as it would have, once the handler returns.
void remove_temporaries(int signal) {
  const int saved_errno = errno;
  for (Slot& slot : registry) {
    if (slot.state.load() == kLive) unlink(slot.path);
  }
  errno = saved_errno;
  raise(signal);
}

// Signals that someone else handles or ignores (nohup's SIGHUP) are left as they are.
bool install_cleanup_handlers() {
  struct sigaction action {};
  action.sa_handler = remove_temporaries;
  action.sa_flags = SA_RESETHAND;
  sigemptyset(&action.sa_mask);
  for (int signal : kCleanedUpSignals) sigaddset(&action.sa_mask, signal);
  for (int signal : kCleanedUpSignals) {
    struct sigaction previous {};
    if (sigaction(signal, nullptr, &previous) != 0) continue;
    if ((previous.sa_flags & SA_SIGINFO) == 0 && previous.sa_handler == SIG_DFL) {
      sigaction(signal, &action, nullptr);
    }
  }
  return true;
}

// Holds the cleaned-up signals back while a temporary exists but is not yet registered.
class BlockedSignals {
 public:
  BlockedSignals() {
    sigset_t blocked;
    sigemptyset(&blocked);
    for (int signal : kCleanedUpSignals) sigaddset(&blocked, signal);
    pthread_sigmask(SIG_BLOCK, &blocked, &previous_);
  }
  ~BlockedSignals() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }
  BlockedSignals(const BlockedSignals&) = delete;
  BlockedSignals& operator=(const BlockedSignals&) = delete;

 private:
  sigset_t previous_;
};

int claim_slot(const std::string& path) {
  for (int i = 0; i < kSlotCount; ++i) {
    int expected = kFree;
    if (registry[i].state.compare_exchange_strong(expected, kFilling)) {
      std::memcpy(registry[i].path, path.c_str(), path.size() + 1);
      registry[i].state.store(kLive);
      return i;
    }
  }
  return -1;
}

void release_slot(int slot) {
  if (slot >= 0) registry[slot].state.store(kFree);
}

std::runtime_error write_error(const std::string& target, int error) {
  return std::runtime_error(target + ": cannot write: " + std::strerror(error));
}

// Makes a rename survive a crash; the rename is done whatever this reports.
void sync_folder(const std::string& folder) {
  const int descriptor = open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (descriptor < 0) return;
  fsync(descriptor);
  close(descriptor);
}

std::string folder_of(const std::string& path) {
  const std::string folder = std::filesystem::path(path).parent_path().string();
  return folder.empty() ? "." : folder;
}

}  // namespace

TemporaryFile::TemporaryFile(const std::string& target, mode_t mode) : target_(target) {
  static const bool handlers_installed = install_cleanup_handlers();
  (void)handlers_installed;
  const std::string name = std::filesystem::path(target).filename().string();
  std::string pattern = folder_of(target) + "/." + name + ".partial-XXXXXX";
  if (pattern.size() >= PATH_MAX) throw write_error(target, ENAMETOOLONG);

  const BlockedSignals blocked;
  descriptor_ = mkostemp(pattern.data(), O_CLOEXEC | O_NOFOLLOW);
  if (descriptor_ < 0) throw write_error(target, errno);
  path_ = pattern;
  slot_ = claim_slot(path_);
  struct stat info {};
  const bool ok = slot_ >= 0 && fstat(descriptor_, &info) == 0 && fchmod(descriptor_, mode) == 0;
  if (!ok) {
    const int error = slot_ < 0 ? EMFILE : errno;
    close(descriptor_);
    unlink(path_.c_str());
    release_slot(slot_);
    throw write_error(target, error);
  }
  device_ = info.st_dev;
  inode_ = info.st_ino;
}

TemporaryFile::~TemporaryFile() {
  if (descriptor_ >= 0) close(descriptor_);
  if (!path_.empty()) unlink(path_.c_str());
  release_slot(slot_);
}

void TemporaryFile::sync_and_close() {
  const int descriptor = descriptor_;
  descriptor_ = -1;
  if (fsync(descriptor) != 0) {
    const int error = errno;
    close(descriptor);
    throw write_error(target_, error);
  }
  if (close(descriptor) != 0) throw write_error(target_, errno);
}

void TemporaryFile::rename_to(const std::string& target) {
  struct stat info {};
  if (lstat(path_.c_str(), &info) != 0 || info.st_dev != device_ || info.st_ino != inode_) {
    throw std::runtime_error(target + ": cannot write: its temporary file " + path_ +
                             " was removed or replaced by another process");
  }
  if (std::rename(path_.c_str(), target.c_str()) != 0) throw write_error(target, errno);
  path_.clear();
  release_slot(slot_);
  slot_ = -1;
  sync_folder(folder_of(target));
}

}  // namespace radiosity
