#pragma once
// `metrolux bench noise [SCENE...]` (benchcli/bench_noise_command.cpp), registered under the `bench`
// command by add_bench_command.
#include "metrolux/cli/common.h"

namespace metrolux::cli {

// Adds the `noise` subcommand to `bench`; Command::run runs it.
Command add_bench_noise_command(CLI::App& bench);

}  // namespace metrolux::cli
