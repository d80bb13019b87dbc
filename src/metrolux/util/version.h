#pragma once
// The program version (`metrolux --version`, the stats JSON). Keep equal to project(VERSION) in
// the root CMakeLists.txt (tests/cli checks that they agree).
namespace metrolux {
inline constexpr const char* kVersion = "0.1.0";
}
