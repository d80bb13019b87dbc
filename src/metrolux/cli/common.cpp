#include "metrolux/cli/common.h"

#include "metrolux/util/atomic_file.h"
#include "metrolux/util/checked.h"
#include "metrolux/util/input_file.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace metrolux::cli {

namespace {
bool to_double(const std::string& text, double& value) {
  size_t used = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == text.size();
}
}  // namespace

const CLI::Validator FiniteNumber(
    [](std::string& text) {
      double v = 0;
      if (!to_double(text, v) || !std::isfinite(v)) return "'" + text + "' is not a finite number";
      return std::string();
    },
    "NUMBER");

const CLI::Validator FiniteFloat(
    [](std::string& text) {
      double v = 0;
      if (!to_double(text, v) || !std::isfinite(v)) return "'" + text + "' is not a finite number";
      if (!finite_as_float(v))
        return "'" + text + "' is not finite as a 32-bit float (overflow: |value| must be at most 3.4e38)";
      return std::string();
    },
    "NUMBER");

const CLI::Validator NonEmpty(
    [](std::string& text) { return text.empty() ? std::string("empty value") : std::string(); }, "");

CLI::Validator PositiveUpTo(double max) {
  return CLI::Validator(
      [max](std::string& text) {
        double v = 0;
        if (!to_double(text, v)) return "'" + text + "' is not a number";
        if (!std::isfinite(v) || !(v > 0) || v > max) return fmt::format("{} is out of range (0, {}]", text, max);
        return std::string();
      },
      fmt::format("(0, {}]", max));
}

void add_bench_output_flags(CLI::App& app, bool& json, bool& quiet) {
  app.add_flag("--json", json, "Print the results as JSON on stdout (the table goes to stderr)");
  app.add_flag("-q,--quiet", quiet, "No log output");
}

CLI::Option* add_vec3_option(CLI::App& app, const std::string& flag, std::vector<float>& values,
                             const std::string& help) {
  return app.add_option(flag, values, help)->delimiter(',')->expected(3)->check(FiniteFloat)->type_name("X,Y,Z");
}

void require_writable_path(const std::string& path, const std::string& option) {
  if (path.empty()) usage_fail("{}: empty output path", option);
  try {
    check_output_writable(path);
  } catch (const Error& e) {
    usage_fail("{}: {}", option, e.what());
  }
}

void refuse_input_as_output(const std::string& path, const std::string& option,
                            const std::vector<std::string>& inputs) {
  const auto output = file_identity(path);
  if (!output) return;
  auto refuse = [&](const std::string& input) {
    usage_fail("{} {}: this is the input {} (the same file): refused, an output never overwrites an input", option,
               path, input);
  };
  for (const std::string& input : inputs)
    if (file_identity(input) == output) refuse(input);
  if (const auto input = same_file_as_input(path)) refuse(*input);
}

namespace {
std::string& command_line_storage() {
  static std::string text;
  return text;
}
}  // namespace

void set_command_line(int argc, char** argv) {
  std::string text;
  for (int i = 0; i < argc; ++i) {
    const std::string arg = argv[i];
    if (!text.empty()) text += ' ';
    text += arg.find_first_of(" \t'\"") == std::string::npos && !arg.empty() ? arg : "'" + arg + "'";
  }
  command_line_storage() = text;
}

const std::string& command_line() { return command_line_storage(); }

}  // namespace metrolux::cli
