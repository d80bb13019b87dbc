#include "metrolux/cli/cli.h"

#include <CLI/CLI.hpp>

namespace metrolux::cli {
int run(int argc, char** argv) {
  CLI::App app{"Metrolux: global illumination by Metropolis iteration"};
  app.require_subcommand(1);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
}  // namespace metrolux::cli
