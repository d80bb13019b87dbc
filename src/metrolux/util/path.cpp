#include "metrolux/util/path.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace metrolux {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

}  // namespace metrolux
