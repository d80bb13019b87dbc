#pragma once
// `metrolux bench image [SCENE...]` (benchcli/bench_image_command.cpp), registered under the `bench`
// command by add_bench_command.
#include "metrolux/cli/common.h"

namespace metrolux::cli {

// Adds the `image` subcommand to `bench`; Command::run runs it.
Command add_bench_image_command(CLI::App& bench);

}  // namespace metrolux::cli
