#pragma once
// `metrolux bench compare [SCENE...]` (cli/bench_compare_command.cpp), registered under the
// `bench` command by add_bench_command.
#include "metrolux/cli/common.h"

#include <optional>
#include <string>

namespace metrolux::cli {

// Adds the `compare` subcommand to `bench`; Command::run runs it.
Command add_bench_compare_command(CLI::App& bench);

// ../shared/scenes/<relative> (from the repository) or shared/scenes/<relative>, preceded by
// $METROLUX_SCENES/<relative> if that variable is set: the first that exists, else nullopt.
std::optional<std::string> find_shared_scene(const std::string& relative);

}  // namespace metrolux::cli
