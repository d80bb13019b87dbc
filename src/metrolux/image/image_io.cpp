// write_image / read_image: dispatch on the (case-insensitive) file extension.
#include "metrolux/image/formats.h"
#include "metrolux/image/image.h"
#include "metrolux/util/error.h"

#include <algorithm>
#include <cctype>

namespace metrolux {
namespace {

// Lower-case extension with the dot (".exr"), or "" if the file name has none.
std::string extension_of(const std::string& path) {
  size_t slash = path.find_last_of("/\\");
  size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

}  // namespace

void write_image(const Image& image, const std::string& path, const PngOptions& png) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<size_t>(image.width) * static_cast<size_t>(image.height))
    fail("cannot write image '{}': invalid image {}x{} with {} pixels", path, image.width, image.height,
         image.pixels.size());
  std::string ext = extension_of(path);
  if (ext == ".exr") return write_exr(image, path);
  if (ext == ".pfm") return write_pfm(image, path);
  if (ext == ".png") return write_png(image, path, png);
  fail("cannot write image '{}': unknown extension '{}' (use .exr, .pfm or .png)", path, ext);
}

Image read_image(const std::string& path) {
  std::string ext = extension_of(path);
  if (ext == ".exr") return read_exr(path);
  if (ext == ".pfm") return read_pfm(path);
  fail("cannot read image '{}': unknown extension '{}' (readable: .exr, .pfm)", path, ext);
}

}  // namespace metrolux
