#pragma once
// The job's processes (docs/DESIGN.md §13, "Running on a cluster"): the one interface through
// which the rest of the code sees MPI. Only util/cluster.cpp includes mpi.h, and only in a build
// with MPI (CMake found it: METROLUX_HAVE_MPI). Without MPI, or in a process that no MPI launcher
// started (no OMPI_COMM_WORLD_SIZE / PMIX_RANK / PMI_RANK in the environment), start() does
// nothing and the functions below are those of a job of one process: rank 0 of 1, every
// reduction the identity, every gather the caller's own blob. So a lone `metrolux` runs exactly
// as it does without MPI.
//
// Every function except rank(), size(), distributed(), root() and abort_job() is COLLECTIVE:
// every rank must call it, in the same order, with the same sizes. Call them from one thread per
// process (the thread that called start(); MPI_THREAD_SERIALIZED).
//
// Determinism: sum_in_rank_order adds the ranks' values in rank order, ((v_0 + v_1) + v_2) ...,
// on rank 0 and sends that result to every rank, so every rank gets the same bits, which depend
// only on the values and the rank count. Callers that need results independent of the rank
// count too give each element to exactly one rank and 0 on the others (x + 0 = x exactly): the
// film's tiles (render/film.h), or exchange blobs (all_gather) and combine them themselves in a
// fixed order (the solver's chains, solver/solver.cpp).
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace metrolux::cluster {

// True if this build can run under MPI (CMake found an MPI).
bool built_with_mpi();
// True if the environment says an MPI launcher (mpirun, srun) started this process.
bool launched_by_mpi();

// Initialises MPI if built_with_mpi() and launched_by_mpi(), else nothing (warning if launched but
// built without MPI). Idempotent. Throws
// metrolux::Error if MPI_Init_thread fails.
void start(int* argc, char*** argv);
// MPI_Finalize if start() initialised MPI (nothing otherwise); idempotent.
void finish();

int rank();  // this process's rank, 0 .. size() - 1 (0 without MPI)
int size();  // the number of processes of the job (1 without MPI)
inline bool distributed() { return size() > 1; }
inline bool root() { return rank() == 0; }

// On every rank: values[i] = sum over ranks r = 0, 1, ... (in that order) of rank r's values[i].
void sum_in_rank_order(std::span<double> values);
void sum_in_rank_order(std::span<float> values);
// On every rank: the largest of the ranks' values (for flags: any rank's 1).
int max_over_ranks(int value);
// On every rank: rank 0's value.
double from_root(double value);

// On rank 0: every rank's blob, index r from rank r; on the other ranks: an empty vector.
std::vector<std::string> gather_to_root(std::string_view blob);
// On every rank: every rank's blob, index r from rank r.
std::vector<std::string> all_gather(std::string_view blob);

// Bytes this process has sent to others through the functions above (payload only), for the
// stats and the scaling table.
uint64_t bytes_sent();

// Ends the whole job: writes "metrolux: error: rank R of N: <message>" to stderr and, when
// distributed, calls MPI_Abort (every rank ends, mpirun exits non-zero); a single process
// exits with exit_code.
[[noreturn]] void abort_job(std::string_view message, int exit_code = 1);

}  // namespace metrolux::cluster
