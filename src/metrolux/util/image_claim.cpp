#include "metrolux/util/image_claim.h"

#include "metrolux/util/checked.h"
#include "metrolux/util/error.h"
#include "metrolux/util/memory_budget.h"

#include <stb/stb_image.h>

#include <algorithm>
#include <climits>

namespace metrolux {

void check_image_claim(const ImageClaim& c) {
  if (c.width == 0 || c.height == 0 || c.width > kMaxImageSide || c.height > kMaxImageSide)
    fail("{}: the {} header claims {}x{} pixels: each side must be in [1, {}] (corrupt or hostile header)", c.file,
         c.format, c.width, c.height, kMaxImageSide);
  const std::string what =
      fmt::format("{}: the {} header's {}x{}x{} samples", c.file, c.format, c.width, c.height, c.channels);
  const uint64_t pixels = mul_or_fail(c.width, c.height, what);
  if (c.max_pixels_per_byte > 0) {
    const uint64_t most = add_or_fail(mul_or_fail(c.file_bytes, c.max_pixels_per_byte, what), uint64_t(4096), what);
    if (pixels > most)
      fail(
          "{}: the {} header claims {}x{} pixels but a {}-byte {} file cannot hold that many (at most about {}): "
          "refused (corrupt or hostile header)",
          c.file, c.format, c.width, c.height, c.file_bytes, c.format, most);
  }
  const uint64_t decoded = mul_or_fail(mul_or_fail(pixels, c.channels, what), c.bytes_per_channel, what);
  const uint64_t total = add_or_fail(decoded, mul_or_fail(pixels, c.extra_bytes_per_pixel, what), what);
  require_memory(total, fmt::format("{}: a {}x{} {} image", c.file, c.width, c.height, c.format));
}

void check_encoded_image(const std::string& file, const unsigned char* data, size_t size, int desired_channels,
                         uint64_t extra_bytes_per_pixel) {
  if (size == 0 || size > size_t(INT_MAX)) fail("{}: an image of {} bytes: empty or too large to decode", file, size);
  int w = 0, h = 0, comp = 0;
  if (!stbi_info_from_memory(data, int(size), &w, &h, &comp)) {
    const char* reason = stbi_failure_reason();
    fail("{}: not a readable image (PNG, JPEG, HDR, ...) or a corrupt header: {}", file, reason ? reason : "unknown");
  }
  const bool hdr = stbi_is_hdr_from_memory(data, int(size));
  const bool png = size >= 8 && data[0] == 0x89 && data[1] == 'P' && data[2] == 'N' && data[3] == 'G';
  const bool jpeg = size >= 3 && data[0] == 0xFF && data[1] == 0xD8;
  ImageClaim c;
  c.file = file;
  c.format = png ? "PNG" : jpeg ? "JPEG" : hdr ? "HDR" : "image";
  c.width = static_cast<uint64_t>(std::max(w, 0));
  c.height = static_cast<uint64_t>(std::max(h, 0));
  c.channels = static_cast<uint64_t>(desired_channels > 0 ? desired_channels : std::max(comp, 1));
  c.bytes_per_channel = hdr ? 4 : stbi_is_16_bit_from_memory(data, int(size)) ? 2 : 1;
  c.file_bytes = size;
  c.max_pixels_per_byte = png    ? kPngPixelsPerByte
                          : jpeg ? kJpegPixelsPerByte
                          : hdr  ? kHdrPixelsPerByte
                                 : kOtherPixelsPerByte;
  c.extra_bytes_per_pixel = extra_bytes_per_pixel;
  check_image_claim(c);
}

}  // namespace metrolux
