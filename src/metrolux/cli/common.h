#pragma once
// Pieces every `metrolux` command shares: the command registry, usage errors, option parsing
// helpers and the checks that reject absurd options before any long work starts.
#include "metrolux/math/vec.h"
#include "metrolux/util/error.h"

#include <CLI/CLI.hpp>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace metrolux::cli {

// The most patches any command tessellates to: far beyond what the solver is for, and about
// 7 GB of solver state; larger requests are absurd options, refused before any work.
inline constexpr long long kMaxPatches = 10'000'000;
// The value of a patch-count option that means "automatic" (solver/auto_patches.h).
inline constexpr long long kAutoPatches = -1;
// "auto" -> kAutoPatches; a whole number -> itself (range checked by the caller); anything
// else is a usage error naming `option`.
long long parse_patches(const std::string& text, const char* option);


// A bad command line (as opposed to bad input files): exit code 2.
class UsageError : public Error {
 public:
  using Error::Error;
};
template <typename... Args>
[[noreturn]] void usage_fail(fmt::format_string<Args...> format, Args&&... args) {
  throw UsageError(fmt::format(format, std::forward<Args>(args)...));
}

// A registered subcommand: its CLI11 app and what runs it after a successful parse.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

// Each command file adds its subcommand(s) to the top-level app.
Command add_render_command(CLI::App& app);
Command add_info_command(CLI::App& app);
Command add_compare_command(CLI::App& app);
Command add_bench_command(CLI::App& app);

// "x,y,z" -> Vec3; throws UsageError naming the option on anything else (or non-finite values).
Vec3 parse_vec3(const std::string& text, const std::string& option);
// "x,y,w,h" (integers) -> 4 values; throws UsageError naming the option.
std::vector<int> parse_ints(const std::string& text, size_t count, const std::string& option);

// Lower-case extension with the dot (".exr"), "" if none.
std::string extension_of(const std::string& path);
// Throws UsageError naming the option and path if the file cannot be created: its directory
// does not exist, is not a directory or is not writable, or the path is a directory.
void require_writable_path(const std::string& path, const std::string& option);

// Seconds since `start` (steady clock).
double seconds_since(std::chrono::steady_clock::time_point start);

}  // namespace metrolux::cli
