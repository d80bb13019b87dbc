#pragma once
// `metrolux bench compare [SCENE...]` (benchcli/bench_compare_command.cpp), registered under the
// `bench` command by add_bench_command.
#include "metrolux/cli/common.h"

#include <optional>
#include <string>

namespace metrolux::cli {

// Adds the `compare` subcommand to `bench`; Command::run runs it.
Command add_bench_compare_command(CLI::App& bench);

// A public scene by its path under data/scenes (the small scenes copied into the repository, see
// data/scenes/README.md) or under the large-scenes folder (the staircase, kept outside it): the
// first of $METROLUX_LARGE_SCENES/<relative> (if that variable is set), data/scenes/<relative> of
// the working directory, of the source tree this binary was built from, and
// ../shared/scenes/<relative> (the large scenes' default place) that exists, else nullopt.
std::optional<std::string> find_scene_file(const std::string& relative);

}  // namespace metrolux::cli
