// metrolux: command-line entry point. The commands live in src/metrolux/cli and (the bench
// commands) src/metrolux/benchcli; app/dispatch.h runs the one asked for. Under an MPI launcher
// (mpirun, srun) the process is one rank of a job (util/cluster.h; docs/DESIGN.md §13); alone it
// is a job of one process and MPI is never initialised.
#include "metrolux/app/dispatch.h"
#include "metrolux/util/check.h"
#include "metrolux/util/cluster.h"
#include "metrolux/util/interrupt.h"

#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv) {
  metrolux::set_reproduction_command(argc, argv);  // printed by a failed CHECK (util/check.h)
  try {
    metrolux::cluster::start(&argc, &argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "metrolux: error: %s\n", e.what());
    return 1;
  }
  const int code = metrolux::cli::run(argc, argv);
  // A rank that ends with a failure the command reported itself ends the whole job (the other
  // ranks would wait for it in their next collective). An interrupted run (128 + the signal) ended
  // on every rank together, having written what it had: no abort.
  if (code != 0 && metrolux::cluster::distributed() && !metrolux::interrupt_requested())
    metrolux::cluster::abort_job("the command failed (exit code " + std::to_string(code) + ")", code);
  metrolux::cluster::finish();
  return code;
}
