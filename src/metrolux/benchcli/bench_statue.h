#pragma once
// `metrolux bench statue [SCENE]` (benchcli/bench_statue_command.cpp), registered under the `bench`
// command by add_bench_command.
#include "metrolux/cli/common.h"

namespace metrolux::cli {

// Adds the `statue` subcommand to `bench`; Command::run runs it.
Command add_bench_statue_command(CLI::App& bench);

}  // namespace metrolux::cli
