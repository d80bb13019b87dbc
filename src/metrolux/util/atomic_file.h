#pragma once
// Output files that are never seen half-written. Every writer of the project (images, the
// --write-every rewrites, bakes, stats and bench JSON) produces its bytes in memory and hands
// them to write_file_atomically(), which
//   1. resolves symbolic links (a link to a file is written through, the link kept);
//   2. if the target exists and is not a regular file (/dev/null, /dev/full, a FIFO), writes to
//      it directly, every write() and the close() checked;
//   3. otherwise writes a uniquely named temporary file in the target's own folder
//      (".NAME.tmp.XXXXXX", mkstemp), checks every write(), fsync() and close(), then rename()s
//      it over the target (atomic on POSIX: readers and concurrent writers see the old or the
//      new complete file, never a mix). On any failure the temporary file is removed, the old
//      file is left as it was, and metrolux::Error names the file and the system's reason
//      ("No space left on device", ...).
// In a job of several processes (util/cluster.h) only rank 0 writes: on the other ranks
// write_file_atomically returns at once, so every output of the job is written once, by rank 0.
// While the temporary file exists it is registered with util/interrupt.h, so that a second
// Ctrl-C/SIGTERM (which ends the process at once) removes it instead of leaving it behind.
#include <string>
#include <string_view>

namespace metrolux {

// Replaces (or creates) `path` with exactly `bytes`, as described above. The new file gets the
// old file's permission bits, or 0666 minus the umask for a new file. Throws metrolux::Error.
void write_file_atomically(const std::string& path, std::string_view bytes);

// Throws metrolux::Error naming `path` and the reason if write_file_atomically(path, ...) would
// fail for want of a usable folder: it really creates (and removes) a temporary file in the
// target's folder, or opens a non-regular target for writing. `path` itself is not touched.
void check_output_writable(const std::string& path);

}  // namespace metrolux
