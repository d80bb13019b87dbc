#include "metrolux/cli/common.h"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>

namespace metrolux::cli {

namespace {
std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> parts;
  size_t start = 0;
  while (true) {
    size_t comma = text.find(',', start);
    parts.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return parts;
}
}  // namespace

Vec3 parse_vec3(const std::string& text, const std::string& option) {
  auto parts = split_commas(text);
  if (parts.size() != 3) usage_fail("{}: expected three comma-separated numbers x,y,z (got '{}')", option, text);
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    try {
      size_t used = 0;
      float f = std::stof(parts[i], &used);
      if (used != parts[i].size() || !std::isfinite(f)) throw std::invalid_argument("bad");
      v[i] = f;
    } catch (const std::exception&) {
      usage_fail("{}: '{}' is not a finite number (in '{}')", option, parts[i], text);
    }
  }
  return v;
}

std::vector<int> parse_ints(const std::string& text, size_t count, const std::string& option) {
  auto parts = split_commas(text);
  if (parts.size() != count) usage_fail("{}: expected {} comma-separated integers (got '{}')", option, count, text);
  std::vector<int> out;
  for (const auto& p : parts) {
    int value = 0;
    auto [ptr, ec] = std::from_chars(p.data(), p.data() + p.size(), value);
    if (ec != std::errc() || ptr != p.data() + p.size() || p.empty())
      usage_fail("{}: '{}' is not an integer (in '{}')", option, p, text);
    out.push_back(value);
  }
  return out;
}

std::string extension_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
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

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

long long parse_patches(const std::string& text, const char* option) {
  if (text == "auto") return kAutoPatches;
  long long n = 0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, n);
  if (text.empty() || ec != std::errc{} || ptr != end || n < 0)
    usage_fail("{}: expected 'auto' or a patch count >= 0 (got '{}')", option, text);
  return n;
}

}  // namespace metrolux::cli
