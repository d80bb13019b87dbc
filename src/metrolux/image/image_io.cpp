// write_image / read_image: dispatch on the (case-insensitive) file extension.
#include "metrolux/image/formats.h"
#include "metrolux/image/image.h"
#include "metrolux/util/error.h"
#include "metrolux/util/path.h"

#include <algorithm>
#include <cctype>

namespace metrolux {
void write_image(const Image& image, const std::string& path, const PngOptions& png) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<size_t>(image.width) * static_cast<size_t>(image.height))
    fail("cannot write image '{}': invalid image {}x{} with {} pixels", path, image.width, image.height,
         image.pixels.size());
  std::string ext = lower_extension(path);
  if (ext == ".exr") return write_exr(image, path);
  if (ext == ".pfm") return write_pfm(image, path);
  if (ext == ".png") return write_png(image, path, png);
  fail("cannot write image '{}': unknown extension '{}' (use .exr, .pfm or .png)", path, ext);
}

Image read_image(const std::string& path) {
  std::string ext = lower_extension(path);
  if (ext == ".exr") return read_exr(path);
  if (ext == ".pfm") return read_pfm(path);
  fail("cannot read image '{}': unknown extension '{}' (readable: .exr, .pfm)", path, ext);
}

}  // namespace metrolux
