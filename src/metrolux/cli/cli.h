#pragma once
// The metrolux command line: `metrolux <command> [options]`; returns the process exit code.
// Errors (metrolux::Error and option errors) are printed to stderr and give a non-zero code.
namespace metrolux::cli {
int run(int argc, char** argv);
}
