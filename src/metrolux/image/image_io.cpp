// write_image / read_image: dispatch on the (case-insensitive) file extension.
#include "metrolux/image/formats.h"
#include "metrolux/image/image.h"
#include "metrolux/util/error.h"
#include "metrolux/util/image_claim.h"
#include "metrolux/util/input_file.h"
#include "metrolux/util/path.h"

#include <stb/stb_image.h>

#include <memory>

#include <algorithm>
#include <cctype>

namespace metrolux {
std::string layer_path(const std::string& path, const std::string& layer) {
  const std::string ext = lower_extension(path);
  return path.substr(0, path.size() - ext.size()) + "." + layer + path.substr(path.size() - ext.size());
}

void write_image(const Image& image, const std::string& path, const PngOptions& png, const ImageMetadata& metadata,
                 const std::vector<ImageLayer>& layers) {
  auto check = [&](const Image& im, const std::string& what) {
    if (im.width <= 0 || im.height <= 0 ||
        im.pixels.size() != static_cast<size_t>(im.width) * static_cast<size_t>(im.height))
      fail("cannot write image '{}': invalid {} {}x{} with {} pixels", path, what, im.width, im.height,
           im.pixels.size());
  };
  check(image, "image");
  for (const auto& layer : layers) {
    check(layer.image, "layer '" + layer.name + "'");
    if (layer.image.width != image.width || layer.image.height != image.height)
      fail("cannot write image '{}': layer '{}' is {}x{}, the image {}x{}", path, layer.name, layer.image.width,
           layer.image.height, image.width, image.height);
    if (layer.name.empty() ||
        layer.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") !=
            std::string::npos)
      fail("cannot write image '{}': bad layer name '{}'", path, layer.name);
  }
  std::string ext = lower_extension(path);
  if (ext == ".exr") return write_exr(image, path, metadata, layers);
  if (ext != ".pfm" && ext != ".png")
    fail("cannot write image '{}': unknown extension '{}' (use .exr, .pfm or .png)", path, ext);
  for (const auto& layer : layers) write_image(layer.image, layer_path(path, layer.name), png);
  if (ext == ".pfm") return write_pfm(image, path);
  return write_png(image, path, png);
}

Image read_hdr(const std::string& path) {
  // A FIFO, a device, a directory or a file beyond the input limit is refused by name (util/input_file.h).
  const std::string bytes = read_input_file(path, "image file");
  if (bytes.empty() || bytes.size() > size_t(INT32_MAX)) fail("cannot read image '{}': empty or too large", path);
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const int size = static_cast<int>(bytes.size());
  if (!stbi_is_hdr_from_memory(data, size)) fail("cannot read image '{}': not a Radiance HDR file", path);
  check_encoded_image(path, data, bytes.size(), 3);  // the header's size against the file and the budget
  int w = 0, h = 0, comp = 0;
  float* pixels = stbi_loadf_from_memory(data, size, &w, &h, &comp, 3);
  if (!pixels) fail("cannot read image '{}': {}", path, stbi_failure_reason() ? stbi_failure_reason() : "corrupt data");
  std::unique_ptr<float, void (*)(void*)> hold(pixels, stbi_image_free);
  Image image(w, h);
  for (size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = Rgb{pixels[3 * i], pixels[3 * i + 1], pixels[3 * i + 2]};
  return image;
}

Image read_image(const std::string& path) {
  std::string ext = lower_extension(path);
  if (ext == ".exr") return read_exr(path);
  if (ext == ".pfm") return read_pfm(path);
  if (ext == ".png") return read_png(path);
  if (ext == ".hdr") return read_hdr(path);
  fail("cannot read image '{}': unknown extension '{}' (readable: .exr, .pfm, .png, .hdr)", path, ext);
}

}  // namespace metrolux
