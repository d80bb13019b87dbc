#pragma once
// What an image file's header claims, checked before any pixel is allocated: every image and
// texture reader (PFM, EXR, PNG, JPEG, HDR, glTF and Tungsten textures) reads the header first
// and calls one of these, so that a 69-byte file claiming 30000x30000 pixels is refused by name
// instead of allocating gigabytes.
#include <cstddef>
#include <cstdint>
#include <string>

namespace metrolux {

// The largest image side any reader accepts, in pixels.
inline constexpr uint64_t kMaxImageSide = 65536;

struct ImageClaim {
  std::string file;               // named in the messages
  const char* format = "image";   // "PNG", "JPEG", "PFM", ...
  uint64_t width = 0, height = 0;
  uint64_t channels = 3;           // channels of the decoded pixels
  uint64_t bytes_per_channel = 1;  // of the decoded pixels (1 for 8-bit, 4 for float)
  uint64_t file_bytes = 0;         // the encoded size
  // The most decoded bytes one encoded byte can give (deflate: 1032; 0: the size is not
  // checked against the file, e.g. for a raw format checked otherwise).
  uint64_t max_expansion = 0;
  // Bytes per pixel the caller keeps besides the decoded buffer (e.g. 12 for an Rgb image).
  uint64_t extra_bytes_per_pixel = 0;
};

// Throws metrolux::Error naming the file if a side is 0 or above kMaxImageSide, the pixel count
// or byte count overflows, the decoded size exceeds file_bytes * max_expansion ("claims WxH
// but a N-byte PNG cannot hold that many pixels"), or the decoded plus extra bytes exceed the
// memory budget (util/memory_budget.h: "... needs about X GiB ...").
void check_image_claim(const ImageClaim& claim);

// The same for an encoded image in memory (PNG, JPEG, HDR, BMP, TGA, ... ) read through stb's
// header-only info call (stbi_info_from_memory) before stbi_load*: channels as decoded
// (desired_channels, 0 = as stored), 8-bit or (HDR) float samples. Throws Error naming the
// file if stb cannot read the header ("not a PNG/JPEG/HDR image or a corrupt header").
void check_encoded_image(const std::string& file, const unsigned char* data, size_t size, int desired_channels = 0,
                         uint64_t extra_bytes_per_pixel = 0);

}  // namespace metrolux
