// The job's processes over MPI, or a job of one process (util/cluster.h; docs/DESIGN.md §13).
#include "metrolux/util/cluster.h"

#include "metrolux/util/error.h"
#include "metrolux/util/log.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#if METROLUX_HAVE_MPI
#include <mpi.h>
#endif

namespace metrolux::cluster {

namespace {

[[maybe_unused]] bool g_started = false;  // start() initialised MPI
int g_rank = 0, g_size = 1;
uint64_t g_bytes_sent = 0;

#if METROLUX_HAVE_MPI
// Elements per collective call: counts are ints, and the root holds size() chunks at once.
constexpr size_t kChunk = size_t{1} << 20;

template <typename T>
void sum_chunks(std::span<T> values, MPI_Datatype type) {
  std::vector<T> all;
  for (size_t at = 0; at < values.size(); at += kChunk) {
    const size_t n = std::min(kChunk, values.size() - at);
    T* v = values.data() + at;
    if (g_rank == 0) all.resize(n * static_cast<size_t>(g_size));
    MPI_Gather(v, static_cast<int>(n), type, g_rank == 0 ? all.data() : nullptr, static_cast<int>(n), type, 0,
               MPI_COMM_WORLD);
    if (g_rank == 0) {
      // Rank 0's own values first, then rank 1's, ...: the same order for every element.
      for (size_t i = 0; i < n; ++i) {
        T s = all[i];
        for (int r = 1; r < g_size; ++r) s += all[static_cast<size_t>(r) * n + i];
        v[i] = s;
      }
      g_bytes_sent += n * sizeof(T) * static_cast<uint64_t>(g_size - 1);
    } else {
      g_bytes_sent += n * sizeof(T);
    }
    MPI_Bcast(v, static_cast<int>(n), type, 0, MPI_COMM_WORLD);
  }
}
#endif

}  // namespace

bool built_with_mpi() {
#if METROLUX_HAVE_MPI
  return true;
#else
  return false;
#endif
}

bool launched_by_mpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(name)) return true;
  return false;
}

void start(int* argc, char*** argv) {
#if METROLUX_HAVE_MPI
  if (g_started || !launched_by_mpi()) return;
  int provided = 0;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS)
    fail("MPI_Init_thread failed (the MPI launcher's environment is set but MPI could not start)");
  g_started = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
#else
  (void)argc;
  (void)argv;
  if (launched_by_mpi())
    log::warn(
        "started by an MPI launcher, but this metrolux was built without MPI: every process runs the whole "
        "job alone (rebuild with libopenmpi-dev installed)");
#endif
}

void finish() {
#if METROLUX_HAVE_MPI
  if (!g_started) return;
  g_started = false;
  MPI_Finalize();
  g_rank = 0;
  g_size = 1;
#endif
}

int rank() { return g_rank; }
int size() { return g_size; }

void sum_in_rank_order(std::span<double> values) {
#if METROLUX_HAVE_MPI
  if (g_size > 1) sum_chunks(values, MPI_DOUBLE);
#else
  (void)values;
#endif
}

void sum_in_rank_order(std::span<float> values) {
#if METROLUX_HAVE_MPI
  if (g_size > 1) sum_chunks(values, MPI_FLOAT);
#else
  (void)values;
#endif
}

int max_over_ranks(int value) {
#if METROLUX_HAVE_MPI
  if (g_size > 1) {
    int out = value;
    MPI_Allreduce(&value, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    g_bytes_sent += sizeof(int);
    return out;
  }
#endif
  return value;
}

double from_root(double value) {
#if METROLUX_HAVE_MPI
  if (g_size > 1) {
    MPI_Bcast(&value, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    if (g_rank == 0) g_bytes_sent += sizeof(double) * static_cast<uint64_t>(g_size - 1);
  }
#endif
  return value;
}

#if METROLUX_HAVE_MPI
namespace {
// Displacements and the total of the blobs' sizes; fails if they do not fit MPI's int counts.
std::vector<int> displacements(const std::vector<int>& sizes, size_t& total) {
  std::vector<int> displ(sizes.size());
  total = 0;
  for (size_t r = 0; r < sizes.size(); ++r) {
    if (total > static_cast<size_t>(INT32_MAX) - static_cast<size_t>(sizes[r]))
      fail("cluster: the gathered blobs exceed 2 GiB");
    displ[r] = static_cast<int>(total);
    total += static_cast<size_t>(sizes[r]);
  }
  return displ;
}
std::vector<std::string> split(const std::string& all, const std::vector<int>& sizes, const std::vector<int>& displ) {
  std::vector<std::string> out(sizes.size());
  for (size_t r = 0; r < sizes.size(); ++r)
    out[r] = all.substr(static_cast<size_t>(displ[r]), static_cast<size_t>(sizes[r]));
  return out;
}
int blob_size(std::string_view blob) {
  if (blob.size() > static_cast<size_t>(INT32_MAX)) fail("cluster: a blob of {} bytes exceeds 2 GiB", blob.size());
  return static_cast<int>(blob.size());
}
}  // namespace
#endif

std::vector<std::string> gather_to_root(std::string_view blob) {
#if METROLUX_HAVE_MPI
  if (g_size > 1) {
    int n = blob_size(blob);
    std::vector<int> sizes(static_cast<size_t>(g_size));
    MPI_Gather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    size_t total = 0;
    std::vector<int> displ;
    std::string all;
    if (g_rank == 0) {
      displ = displacements(sizes, total);
      all.resize(total);
    } else {
      g_bytes_sent += blob.size() + sizeof(int);
    }
    MPI_Gatherv(blob.data(), n, MPI_BYTE, all.data(), sizes.data(), displ.data(), MPI_BYTE, 0, MPI_COMM_WORLD);
    if (g_rank != 0) return {};
    return split(all, sizes, displ);
  }
#endif
  return {std::string(blob)};
}

std::vector<std::string> all_gather(std::string_view blob) {
#if METROLUX_HAVE_MPI
  if (g_size > 1) {
    int n = blob_size(blob);
    std::vector<int> sizes(static_cast<size_t>(g_size));
    MPI_Allgather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, MPI_COMM_WORLD);
    size_t total = 0;
    const std::vector<int> displ = displacements(sizes, total);
    std::string all(total, '\0');
    MPI_Allgatherv(blob.data(), n, MPI_BYTE, all.data(), sizes.data(), displ.data(), MPI_BYTE, MPI_COMM_WORLD);
    g_bytes_sent += (blob.size() + sizeof(int)) * static_cast<uint64_t>(g_size - 1);
    return split(all, sizes, displ);
  }
#endif
  return {std::string(blob)};
}

uint64_t bytes_sent() { return g_bytes_sent; }

void abort_job(std::string_view message, int exit_code) {
  if (g_size > 1)
    std::fprintf(stderr, "metrolux: error: rank %d of %d: %.*s\n", g_rank, g_size, static_cast<int>(message.size()),
                 message.data());
  else
    std::fprintf(stderr, "metrolux: error: %.*s\n", static_cast<int>(message.size()), message.data());
  std::fflush(stderr);
#if METROLUX_HAVE_MPI
  if (g_started && g_size > 1) MPI_Abort(MPI_COMM_WORLD, exit_code);
#endif
  std::_Exit(exit_code);
}

}  // namespace metrolux::cluster
