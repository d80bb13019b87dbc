#include "metrolux/scene/loader_util.h"

#include "metrolux/util/error.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace metrolux {

void require_readable_file(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) fail("{}: {} not found (no such file)", path, what);
  if (fs::is_directory(status)) fail("{}: {} is a directory, not a file", path, what);
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("{}: {} cannot be opened for reading (unreadable)", path, what);
}

std::string read_file_bytes(const std::string& path) {
  require_readable_file(path);
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) fail("{}: read error (unreadable)", path);
  return ss.str();
}

std::string resolve_relative(const std::string& base_file, const std::string& relative) {
  std::filesystem::path rel(relative);
  if (rel.is_absolute()) return relative;
  return (std::filesystem::path(base_file).parent_path() / rel).lexically_normal().string();
}

Material default_material(const std::string& name) {
  Material m;
  m.name = name;
  m.kd = Rgb(kDefaultGrey);
  return m;
}

}  // namespace metrolux
