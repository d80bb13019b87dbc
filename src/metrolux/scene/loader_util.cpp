#include "metrolux/scene/loader_util.h"

#include "metrolux/util/error.h"
#include "metrolux/util/input_file.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace metrolux {

void require_readable_file(const std::string& path, const std::string& what) { check_input_file(path, what); }

std::string read_file_bytes(const std::string& path, const std::string& what) { return read_input_file(path, what); }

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
