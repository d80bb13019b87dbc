#include "metrolux/util/input_file.h"

#include "metrolux/util/error.h"
#include "metrolux/util/interrupt.h"
#include "metrolux/util/memory_budget.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <mutex>

namespace metrolux {
namespace {

std::mutex g_inputs_mutex;
std::vector<std::pair<std::string, FileIdentity>> g_inputs;

FileIdentity identity_of(const struct stat& st) {
  return {static_cast<uint64_t>(st.st_dev), static_cast<uint64_t>(st.st_ino)};
}

void note(const std::string& path, const struct stat& st) {
  const FileIdentity id = identity_of(st);
  std::lock_guard lock(g_inputs_mutex);
  for (const auto& [p, i] : g_inputs)
    if (i == id && p == path) return;
  g_inputs.emplace_back(path, id);
}

// Throws unless st describes a regular file (a FIFO would block, a device never end).
void require_regular_type(const std::string& path, const std::string& what, const struct stat& st) {
  const mode_t m = st.st_mode;
  if (S_ISDIR(m)) fail("{}: {} is a directory, not a file", path, what);
  if (S_ISFIFO(m))
    fail("{}: {} is a FIFO (named pipe), not a regular file: refused (it could block forever)", path, what);
  if (S_ISCHR(m)) fail("{}: {} is a character device, not a regular file: refused (it could be endless)", path, what);
  if (S_ISBLK(m)) fail("{}: {} is a block device, not a regular file: refused", path, what);
  if (S_ISSOCK(m)) fail("{}: {} is a socket, not a regular file: refused", path, what);
  if (!S_ISREG(m)) fail("{}: {} is not a regular file: refused", path, what);
}

// Throws unless st describes a regular file of at most max_bytes.
void require_regular(const std::string& path, const std::string& what, const struct stat& st, uint64_t max_bytes) {
  require_regular_type(path, what, st);
  const auto size = static_cast<uint64_t>(st.st_size);
  if (size > max_bytes)
    fail("{}: {} is {} bytes ({}), more than the limit of {} for it: refused", path, what, size, format_bytes(size),
         format_bytes(max_bytes));
}

[[noreturn]] void fail_stat(const std::string& path, const std::string& what, int err) {
  if (err == ENOENT || err == ENOTDIR) fail("{}: {} not found (no such file)", path, what);
  if (err == EACCES) fail("{}: {} cannot be opened for reading (unreadable: permission denied)", path, what);
  fail("{}: {} cannot be opened for reading (unreadable: {})", path, what, std::strerror(err));
}

}  // namespace

std::optional<FileIdentity> file_identity(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return identity_of(st);
}

uint64_t input_limit_bytes() { return memory_budget_bytes(); }

uint64_t check_input_file(const std::string& path, const std::string& what, uint64_t max_bytes) {
  if (path.empty()) fail("{} name is empty", what);
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) fail_stat(path, what, errno);
  require_regular(path, what, st, max_bytes);
  if (::access(path.c_str(), R_OK) != 0) fail_stat(path, what, errno);
  note(path, st);
  return static_cast<uint64_t>(st.st_size);
}

std::string read_input_file(const std::string& path, const std::string& what, uint64_t max_bytes) {
  if (path.empty()) fail("{} name is empty", what);
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) fail_stat(path, what, errno);
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st;
  if (::fstat(fd, &st) != 0) fail_stat(path, what, errno);
  // A cap of the caller's below the memory budget (a glTF buffer's byteLength) is named as
  // such; the budget itself with require_memory's message.
  const auto size = static_cast<uint64_t>(st.st_size);
  if (max_bytes < memory_budget_bytes()) require_regular(path, what, st, max_bytes);
  require_regular_type(path, what, st);
  require_memory(size, fmt::format("{}: reading {} ({} bytes)", path, what, size));
  require_regular(path, what, st, max_bytes);
  note(path, st);
  std::string bytes;
  bytes.resize(static_cast<size_t>(size));
  uint64_t have = 0;
  // One byte more than the file claims is asked for: a file that grows or lies about its size
  // (/proc) is read in steps, never beyond max_bytes.
  for (;;) {
    if (interrupt_requested()) fail("{}: interrupted while reading {}", path, what);
    if (have == bytes.size()) {
      if (have >= max_bytes) {
        char probe;
        const ssize_t n = ::read(fd, &probe, 1);
        if (n == 0) break;
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) fail("{}: read error in {} ({})", path, what, std::strerror(errno));
        fail("{}: {} is longer than the limit of {}: refused", path, what, format_bytes(max_bytes));
      }
      const uint64_t grow = std::min<uint64_t>(max_bytes - have, std::max<uint64_t>(have, 1u << 16));
      bytes.resize(static_cast<size_t>(have + grow));
    }
    const ssize_t n = ::read(fd, bytes.data() + have, bytes.size() - have);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN) fail("{}: {} would block (not a regular file?): refused", path, what);
      fail("{}: read error in {} ({})", path, what, std::strerror(errno));
    }
    have += static_cast<uint64_t>(n);
  }
  bytes.resize(static_cast<size_t>(have));
  return bytes;
}

void note_input_file(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) == 0) note(path, st);
}

std::vector<std::string> noted_input_files() {
  std::lock_guard lock(g_inputs_mutex);
  std::vector<std::string> out;
  for (const auto& [p, id] : g_inputs) out.push_back(p);
  return out;
}

void clear_noted_input_files() {
  std::lock_guard lock(g_inputs_mutex);
  g_inputs.clear();
}

std::optional<std::string> same_file_as_input(const std::string& output) {
  const auto id = file_identity(output);
  if (!id) return std::nullopt;
  std::lock_guard lock(g_inputs_mutex);
  for (const auto& [p, i] : g_inputs)
    if (i == *id) return p;
  return std::nullopt;
}

}  // namespace metrolux
