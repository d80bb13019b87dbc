#pragma once
// `metrolux bench raycast|solver|compare|statue|image|scale|noise`: the benchmark commands, a layer
// of their own beside cli/ (they use cli/common.h and the one binding table, cli/settings.h);
// app/dispatch.cpp registers them with the other commands.
#include "metrolux/cli/common.h"

namespace metrolux::cli {

// Adds the `bench` command and its subcommands to the top-level app; Command::run runs the one parsed.
Command add_bench_command(CLI::App& app);

}  // namespace metrolux::cli
