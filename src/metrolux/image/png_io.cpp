// 8-bit sRGB PNG preview through libpng's simplified API (png_image, libpng >= 1.6).
#include "metrolux/image/formats.h"
#include "metrolux/util/atomic_file.h"
#include "metrolux/util/error.h"
#include "metrolux/util/image_claim.h"
#include "metrolux/util/input_file.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace metrolux {

Rgb apply_exposure_tonemap(Rgb c, const PngOptions& options) {
  c *= std::exp2(options.exposure);
  if (options.tonemap) {
    float lum = luminance(c);
    if (lum > 0) c *= 1.0f / (1.0f + lum);  // Reinhard on luminance: L -> L / (1 + L), hue kept
  }
  return c;
}

uint8_t encode_srgb8(float linear) {
  if (!(linear > 0)) return 0;  // also NaN
  if (linear >= 1) return 255;
  float v = linear <= 0.0031308f ? 12.92f * linear : 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
  return static_cast<uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

float decode_srgb8(uint8_t code) {
  const double c = code / 255.0;
  return static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

namespace {
// 8-bit samples (sRGB colour, linear alpha if `alpha`), PNG-encoded in memory.
std::string encode_png_samples(const Image& image, const std::vector<float>* alpha, const PngOptions& options) {
  const int channels = alpha ? 4 : 3;
  if (alpha && alpha->size() != image.pixels.size())
    fail("cannot encode PNG: {} alpha values for {} pixels", alpha->size(), image.pixels.size());
  std::vector<uint8_t> bytes(image.pixels.size() * size_t(channels));
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    Rgb c = apply_exposure_tonemap(image.pixels[i], options);
    for (int k = 0; k < 3; ++k) bytes[i * size_t(channels) + size_t(k)] = encode_srgb8(c[k]);
    if (alpha) {
      const float a = std::isfinite((*alpha)[i]) ? std::clamp((*alpha)[i], 0.0f, 1.0f) : 0.0f;
      bytes[i * 4 + 3] = static_cast<uint8_t>(std::lround(a * 255.0f));
    }
  }
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = alpha ? PNG_FORMAT_RGBA : PNG_FORMAT_RGB;  // 8-bit samples, written as given
  png_alloc_size_t size = 0;
  std::string out;
  const png_int_32 stride = channels * image.width;
  // First call: the size needed; second: the encoding.
  bool ok = png_image_write_to_memory(&png, nullptr, &size, 0, bytes.data(), stride, nullptr);
  if (ok) {
    out.resize(size);
    ok = png_image_write_to_memory(&png, out.data(), &size, 0, bytes.data(), stride, nullptr);
    out.resize(size);
  }
  if (!ok) {
    std::string message = png.message;
    png_image_free(&png);
    fail("cannot encode PNG: {}", message);
  }
  return out;
}
}  // namespace

std::string encode_png(const Image& image, const PngOptions& options) {
  return encode_png_samples(image, nullptr, options);
}

std::string encode_png_with_alpha(const Image& image, const std::vector<float>& alpha, const PngOptions& options) {
  return encode_png_samples(image, &alpha, options);
}

void write_png(const Image& image, const std::string& path, const PngOptions& options) {
  write_file_atomically(path, encode_png(image, options));
}

Image read_png(const std::string& path) {
  const uint64_t file_bytes = check_input_file(path, "PNG image");  // never a FIFO or a device
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) {
    std::string message = png.message;
    png_image_free(&png);
    fail("cannot read PNG '{}': {}", path, message);
  }
  // 8-bit RGB codes as stored (libpng reduces 16-bit files to 8 bits and removes alpha), then
  // the exact sRGB decoding (IEC 61966-2-1): libpng's own linear output uses a 2.2 power law.
  png.format = PNG_FORMAT_RGB;
  if (png.width == 0 || png.height == 0 || static_cast<unsigned long long>(png.width) * png.height > (1ull << 31)) {
    png_image_free(&png);
    fail("cannot read PNG '{}': bad size {}x{}", path, png.width, png.height);
  }
  // The header's claim against the file's size and the memory budget before any allocation.
  ImageClaim claim;
  claim.file = path;
  claim.format = "PNG";
  claim.width = png.width;
  claim.height = png.height;
  claim.channels = 3;
  claim.file_bytes = file_bytes;
  claim.max_pixels_per_byte = kPngPixelsPerByte;
  claim.extra_bytes_per_pixel = sizeof(Rgb);
  try {
    check_image_claim(claim);
  } catch (const Error&) {
    png_image_free(&png);
    throw;
  }
  std::vector<uint8_t> data(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, data.data(), 0, nullptr)) {
    std::string message = png.message;
    png_image_free(&png);
    fail("cannot read PNG '{}': {}", path, message);
  }
  float decode[256];
  for (int v = 0; v < 256; ++v) decode[v] = decode_srgb8(static_cast<uint8_t>(v));
  Image image(static_cast<int>(png.width), static_cast<int>(png.height));
  for (size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = Rgb{decode[data[3 * i]], decode[data[3 * i + 1]], decode[data[3 * i + 2]]};
  return image;
}

}  // namespace metrolux
