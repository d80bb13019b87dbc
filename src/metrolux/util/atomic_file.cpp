#include "metrolux/util/atomic_file.h"

#include "metrolux/util/cluster.h"

#include "metrolux/util/error.h"
#include "metrolux/util/interrupt.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <vector>

namespace metrolux {
namespace {
namespace fs = std::filesystem;

std::string reason(int error) { return std::strerror(error); }

// `path` with symbolic links of its last component followed (at most 40, like the kernel).
fs::path resolve_links(const std::string& path) {
  fs::path p = path;
  std::error_code ec;
  for (int i = 0; i < 40 && fs::is_symlink(p, ec); ++i) {
    fs::path target = fs::read_symlink(p, ec);
    if (ec) break;
    p = target.is_absolute() ? target : p.parent_path() / target;
  }
  return p;
}

fs::path folder_of(const fs::path& p) { return p.parent_path().empty() ? fs::path(".") : p.parent_path(); }

// True if `p` exists and is not a regular file (a device, a FIFO, a socket): written in place.
bool is_special(const fs::path& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode);
}

// Writes all of `bytes` to fd; returns 0 or the errno of the failure.
int write_all(int fd, std::string_view bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (n == 0) return EIO;
    done += static_cast<size_t>(n);
  }
  return 0;
}

mode_t new_file_mode(const fs::path& target) {
  struct stat st;
  if (::stat(target.c_str(), &st) == 0) return st.st_mode & 07777;
  const mode_t mask = ::umask(0);
  ::umask(mask);
  return 0666 & ~mask;
}

// A temporary file in `folder`, open for writing; throws Error naming `path` on failure.
struct TempFile {
  std::string name;
  int fd = -1;
  int slot = -1;

  TempFile(const fs::path& folder, const fs::path& target, const std::string& path) {
    std::string leaf = target.filename().string();
    leaf.insert(leaf.begin(), '.');
    leaf.append(".tmp.XXXXXX");
    const std::string pattern = (folder / leaf).string();
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    fd = ::mkostemp(buffer.data(), O_CLOEXEC);
    if (fd < 0) {
      const int e = errno;
      fail("cannot write {}: cannot create a file in {}: {}", path, folder.string(), reason(e));
    }
    name = buffer.data();
    slot = register_temp_file(name.c_str());
  }
  // Removes the file unless kept.
  ~TempFile() {
    if (fd >= 0) ::close(fd);
    if (!name.empty()) ::unlink(name.c_str());
    unregister_temp_file(slot);
  }
  void keep() {
    name.clear();
    unregister_temp_file(slot);
    slot = -1;
  }
};

}  // namespace

void write_file_atomically(const std::string& path, std::string_view bytes) {
  if (path.empty()) fail("cannot write a file with an empty name");
  if (!cluster::root()) return;  // a job's outputs are rank 0's alone (docs/DESIGN.md §13)
  const fs::path target = resolve_links(path);
  std::error_code ec;
  if (fs::is_directory(target, ec)) fail("cannot write {}: it is a directory", path);
  if (is_special(target)) {
    const int fd = ::open(target.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) {
      const int e = errno;
      fail("cannot write {}: {}", path, reason(e));
    }
    int e = write_all(fd, bytes);
    if (::close(fd) != 0 && e == 0) e = errno;
    if (e != 0) fail("cannot write {}: {}", path, reason(e));
    return;
  }
  TempFile temp(folder_of(target), target, path);
  int e = write_all(temp.fd, bytes);
  if (e == 0 && ::fchmod(temp.fd, new_file_mode(target)) != 0) e = errno;
  if (e == 0 && ::fsync(temp.fd) != 0) e = errno;
  struct stat st;
  if (e == 0 && (::fstat(temp.fd, &st) != 0 || static_cast<size_t>(st.st_size) != bytes.size())) e = EIO;
  const int fd = temp.fd;
  temp.fd = -1;
  if (::close(fd) != 0 && e == 0) e = errno;
  if (e != 0) fail("cannot write {}: {} (the previous file, if any, is unchanged)", path, reason(e));
  if (::rename(temp.name.c_str(), target.c_str()) != 0) {
    e = errno;
    fail("cannot write {}: cannot rename the finished file into place: {}", path, reason(e));
  }
  temp.keep();
}

void check_output_writable(const std::string& path) {
  if (path.empty()) fail("empty output path");
  const fs::path target = resolve_links(path);
  std::error_code ec;
  if (fs::is_directory(target, ec)) fail("cannot write {}: it is a directory, not a file", path);
  if (is_special(target)) {
    const int fd = ::open(target.c_str(), O_WRONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) {
      const int e = errno;
      fail("cannot write {}: {}", path, reason(e));
    }
    ::close(fd);
    return;
  }
  if (fs::exists(target, ec) && ::access(target.c_str(), W_OK) != 0)
    fail("cannot write {}: the file exists and is not writable", path);
  const fs::path folder = folder_of(target);
  if (!fs::exists(folder, ec)) fail("cannot write {}: folder {} does not exist", path, folder.string());
  if (!fs::is_directory(folder, ec)) fail("cannot write {}: {} is not a folder", path, folder.string());
  TempFile probe(folder, target, path);  // removed again by its destructor
}

}  // namespace metrolux
