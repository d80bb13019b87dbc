#pragma once
// Paths the tests use: the repository, ../shared/scenes beside it, and the built CLI binary.
#include <string>

namespace metrolux::test {
inline std::string scenes_dir() { return METROLUX_SCENES_DIR; }
inline std::string scene_path(const std::string& relative) { return scenes_dir() + "/" + relative; }
inline std::string source_dir() { return METROLUX_SOURCE_DIR; }
inline std::string metrolux_binary() { return METROLUX_BINARY; }
}  // namespace metrolux::test
