#pragma once
// Opening a file a user named (a scene, a mesh, a material library, a buffer, a texture, an
// image) without trusting it: only a regular file is read (a FIFO would block open() forever,
// /dev/zero never ends, a directory is not data), its size is checked against a limit before
// anything is read, and reads are capped even if the size the file system reports is wrong.
// Every file checked or read here is noted as an input of this run, so that the command line can
// refuse an output that names one of them (same_file_as_input) before work starts.
// All failures throw metrolux::Error naming the file and saying what is wrong.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace metrolux {

// The file a path names (st_dev, st_ino of stat(), links followed).
struct FileIdentity {
  uint64_t device = 0, inode = 0;
  bool operator==(const FileIdentity&) const = default;
};
std::optional<FileIdentity> file_identity(const std::string& path);

// The default cap of a file read whole: the memory budget (util/memory_budget.h).
uint64_t input_limit_bytes();

// Checks by stat() that `path` is an existing, readable regular file of at most max_bytes and
// returns its size; notes it as an input. Throws Error "<path>: <what> not found (no such file)",
// "... is a directory, not a file", "... is a FIFO (named pipe), not a regular file: refused",
// "... is a character device ...", "... is N bytes, more than the limit of M" and so on. For
// readers that stream the file themselves (libpng, OpenEXR, assimp, the PFM reader), which
// check what its header claims against its size and the memory budget: no size limit by default.
uint64_t check_input_file(const std::string& path, const std::string& what = "file", uint64_t max_bytes = UINT64_MAX);

// The whole file: opened with O_NONBLOCK (a FIFO cannot block), checked as check_input_file
// does on the open descriptor, read in chunks (EINTR retried) up to max_bytes, and refused if it
// turns out longer than it claimed or than max_bytes; stops with Error if SIGINT/SIGTERM arrived
// (util/interrupt.h). A file larger than the memory budget gets require_memory's message ("...
// needs about X GiB of memory ..."), one larger than max_bytes "... more than the limit of M".
std::string read_input_file(const std::string& path, const std::string& what = "file",
                            uint64_t max_bytes = input_limit_bytes());

// The inputs noted so far by this process (check_input_file, read_input_file, note_input_file),
// in order, each once. Thread-safe.
void note_input_file(const std::string& path);
std::vector<std::string> noted_input_files();
// Forgets them (tests; a command starting fresh).
void clear_noted_input_files();
// The noted input that `output` names (the same file by identity), or nullopt (also if `output`
// does not exist yet).
std::optional<std::string> same_file_as_input(const std::string& output);

}  // namespace metrolux
