#include "metrolux/cli/common.h"

#include <unistd.h>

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

CLI::Option* add_vec3_option(CLI::App& app, const std::string& flag, std::vector<float>& values,
                             const std::string& help) {
  return app.add_option(flag, values, help)->delimiter(',')->expected(3)->check(FiniteNumber)->type_name("X,Y,Z");
}

void require_writable_path(const std::string& path, const std::string& option) {
  namespace fs = std::filesystem;
  if (path.empty()) usage_fail("{}: empty output path", option);
  std::error_code ec;
  if (fs::is_directory(path, ec)) usage_fail("{}: {} is a directory, not a file", option, path);
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::exists(dir, ec)) usage_fail("{}: cannot write {}: directory {} does not exist", option, path, dir.string());
  if (!fs::is_directory(dir, ec)) usage_fail("{}: cannot write {}: {} is not a directory", option, path, dir.string());
  if (access(dir.c_str(), W_OK) != 0)
    usage_fail("{}: cannot write {}: directory {} is not writable", option, path, dir.string());
  if (fs::exists(path, ec) && access(path.c_str(), W_OK) != 0)
    usage_fail("{}: cannot write {}: the file exists and is not writable", option, path);
}

}  // namespace metrolux::cli
