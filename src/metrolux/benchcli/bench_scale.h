#pragma once
// `metrolux bench scale` (benchcli/bench_scale_command.cpp), a subcommand of `metrolux bench`.
#include "metrolux/cli/common.h"

namespace metrolux::cli {

Command add_bench_scale_command(CLI::App& bench);

}  // namespace metrolux::cli
