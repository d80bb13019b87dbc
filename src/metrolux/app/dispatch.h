#pragma once
// The metrolux command line: `metrolux <command> [options]`; returns the process exit code.
// Errors (metrolux::Error and option errors) are printed to stderr and give a non-zero code.
// The layer on top: it registers the commands of cli/ (render, info, compare, convert, bake) and
// of benchcli/ (bench and its subcommands), which sit beside each other below it.
namespace metrolux::cli {
int run(int argc, char** argv);
}
