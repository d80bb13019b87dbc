// metrolux: command-line entry point. All commands live in src/metrolux/cli.
#include "metrolux/cli/cli.h"

int main(int argc, char** argv) { return metrolux::cli::run(argc, argv); }
