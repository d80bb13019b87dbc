#pragma once
// Pieces every `metrolux` command shares: the command registry, usage errors, option parsing
// helpers and the checks that reject absurd options before any long work starts.
#include "metrolux/math/vec.h"
#include "metrolux/util/error.h"
#include "metrolux/util/path.h"   // lower_extension
#include "metrolux/util/timer.h"  // seconds_since

#include <CLI/CLI.hpp>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace metrolux::cli {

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

// Each command file adds its subcommand(s) to the top-level app (app/dispatch.cpp; `bench` is
// benchcli/bench_command.h's).
Command add_render_command(CLI::App& app);
Command add_info_command(CLI::App& app);
Command add_compare_command(CLI::App& app);
Command add_convert_command(CLI::App& app);
Command add_bake_command(CLI::App& app);

// Comma-separated lists are CLI11 options with ->delimiter(',')->expected(n); these validators
// check each item. FiniteNumber: a finite number. PositiveUpTo(max): a number in (0, max].
extern const CLI::Validator FiniteNumber;
// FiniteFloat: a number finite as the 32-bit float it becomes (1e39 is not).
extern const CLI::Validator FiniteFloat;
// NonEmpty: refuses an empty value (`--stats ""`), which would otherwise mean "not given".
extern const CLI::Validator NonEmpty;
CLI::Validator PositiveUpTo(double max);
// Adds an "x,y,z" option (three numbers finite as floats) bound to `values` (empty if not given).
CLI::Option* add_vec3_option(CLI::App& app, const std::string& flag, std::vector<float>& values,
                             const std::string& help);
inline Vec3 to_vec3(const std::vector<float>& v) { return {v.at(0), v.at(1), v.at(2)}; }
// The output flags every `bench` subcommand with one table has: --json (the results as JSON on
// stdout, the table on stderr) and -q/--quiet.
void add_bench_output_flags(CLI::App& app, bool& json, bool& quiet);

// Throws UsageError naming the option and path if the file cannot be written: its folder does
// not exist or refuses a new file (checked by really creating one there, util/atomic_file.h),
// the path is a folder, or the file exists and is read-only.
void require_writable_path(const std::string& path, const std::string& option);

// Throws UsageError (exit 2) naming both paths if the output `path` (given by `option`) is the
// same file (by identity: another spelling, a symbolic or hard link) as one of `inputs` or as a
// file the loaders have read so far in this command (util/input_file.h: same_file_as_input). An
// output that does not exist yet is no input.
void refuse_input_as_output(const std::string& path, const std::string& option,
                            const std::vector<std::string>& inputs = {});

// The whole command line as typed (arguments joined by spaces, quoted if they hold spaces), set
// by cli::run; for the metadata of the outputs.
void set_command_line(int argc, char** argv);
const std::string& command_line();

}  // namespace metrolux::cli
