#pragma once
// What an image file's header claims, checked before any pixel is allocated: every image and
// texture reader (PFM and EXR check their own headers; PNG, JPEG, HDR and the other formats stb
// decodes for glTF and Tungsten textures come here) reads the header first and calls one of
// these, so that a 69-byte file claiming 30000x30000 pixels is refused by name instead of
// allocating gigabytes.
#include <cstddef>
#include <cstdint>
#include <string>

namespace metrolux {

// The largest image side any reader accepts, in pixels.
inline constexpr uint64_t kMaxImageSide = 65536;

// The most pixels one encoded byte can stand for, with room (headers only add bytes):
//   PNG: deflate gives at most 1032 bytes per byte, and a 1-bit pixel is 1/8 byte: 8256;
//   JPEG: each 8x8 block of the full-resolution component costs at least one bit (its DC code),
//         progressive or not: 512;
//   HDR: stb reads flat pixels (4 bytes) or the new RLE (127 samples of one of the 4 components
//        in 2 bytes): about 16;
//   any other format stb decodes (BMP/TGA/PSD RLE, GIF's LZW up to 4096 pixels per 12-bit code): 4096.
inline constexpr uint64_t kPngPixelsPerByte = 8300;
inline constexpr uint64_t kJpegPixelsPerByte = 600;
inline constexpr uint64_t kHdrPixelsPerByte = 64;
inline constexpr uint64_t kOtherPixelsPerByte = 4096;

struct ImageClaim {
  std::string file;              // named in the messages
  const char* format = "image";  // "PNG", "JPEG", "HDR", ...
  uint64_t width = 0, height = 0;
  uint64_t channels = 3;           // channels of the decoded pixels
  uint64_t bytes_per_channel = 1;  // of the decoded pixels (1 for 8-bit, 2 for 16-bit, 4 for float)
  uint64_t file_bytes = 0;         // the encoded size
  // The most pixels one encoded byte can stand for (k*PixelsPerByte above; 0: not checked
  // against the file's size).
  uint64_t max_pixels_per_byte = 0;
  // Bytes per pixel the caller keeps besides the decoded buffer (e.g. 12 for an Rgb image).
  uint64_t extra_bytes_per_pixel = 0;
};

// Throws metrolux::Error naming the file if a side is 0 or above kMaxImageSide, the pixel or
// byte count overflows, the pixels exceed file_bytes * max_pixels_per_byte ("claims WxH pixels
// but a N-byte PNG cannot hold that many"), or the decoded plus extra bytes exceed the memory
// budget (util/memory_budget.h: "... needs about X GiB ...").
void check_image_claim(const ImageClaim& claim);

// The same for an encoded image in memory (PNG, JPEG, HDR, BMP, TGA, ...) read through stb's
// header-only info call (stbi_info_from_memory) before stbi_load*: decoded with
// desired_channels (0 = as stored), at the sample size stb will decode to (8 or 16 bits, float
// for HDR). Throws Error naming the file if stb cannot read the header ("not a readable image
// ... or a corrupt header").
void check_encoded_image(const std::string& file, const unsigned char* data, size_t size, int desired_channels = 0,
                         uint64_t extra_bytes_per_pixel = 0);

}  // namespace metrolux
