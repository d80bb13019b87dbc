// metrolux: command-line entry point. All commands live in src/metrolux/cli.
#include "metrolux/cli/cli.h"
#include "metrolux/util/check.h"

int main(int argc, char** argv) {
  metrolux::set_reproduction_command(argc, argv);  // printed by a failed CHECK (util/check.h)
  return metrolux::cli::run(argc, argv);
}
