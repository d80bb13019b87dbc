#pragma once
// Paths the tests use: the repository, its public scenes (data/scenes), the large optional scenes
// (the staircase, outside the repository) and the built CLI binary.
#include <cstdlib>
#include <filesystem>
#include <string>

namespace metrolux::test {
// data/scenes of the source tree: the small public scenes copied into the repository.
inline std::string scenes_dir() { return METROLUX_SCENES_DIR; }
inline std::string scene_path(const std::string& relative) { return scenes_dir() + "/" + relative; }

// The folder holding the large optional scenes (staircase_bitterli/): $METROLUX_LARGE_SCENES if
// set, else ../shared/scenes beside the repository (where the project's own machines keep it).
inline std::string large_scenes_dir() {
  const char* env = std::getenv("METROLUX_LARGE_SCENES");
  return env && *env ? std::string(env) : std::string(METROLUX_LARGE_SCENES_DEFAULT);
}
inline std::string large_scene_path(const std::string& relative) { return large_scenes_dir() + "/" + relative; }
// The message a test skips with when a large scene is absent.
inline std::string large_scene_missing(const std::string& relative) {
  return large_scene_path(relative) +
         " not found: put the staircase_bitterli folder there or set "
         "METROLUX_LARGE_SCENES to the folder that holds it (data/scenes/README.md)";
}
// Skips the calling test (GoogleTest) when `relative` is not under large_scenes_dir().
#define METROLUX_REQUIRE_LARGE_SCENE(relative)                                  \
  do {                                                                          \
    if (!std::filesystem::exists(::metrolux::test::large_scene_path(relative))) \
      GTEST_SKIP() << ::metrolux::test::large_scene_missing(relative);          \
  } while (0)

inline std::string source_dir() { return METROLUX_SOURCE_DIR; }
// The binary the CLI tests run: METROLUX_TEST_BINARY if set (e.g. an older build, to see which
// tests fail on it), else the one this build made.
inline std::string metrolux_binary() {
  const char* other = std::getenv("METROLUX_TEST_BINARY");
  return other && *other ? other : METROLUX_BINARY;
}
}  // namespace metrolux::test
