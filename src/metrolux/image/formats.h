#pragma once
// The per-format readers and writers behind write_image/read_image (image.h). Each throws
// metrolux::Error naming the path on failure. Writers encode in memory (encode_*) and replace
// the file through util/atomic_file.h (temporary file, checked, renamed: never half-written).
// Readers check the sizes a header claims against the file's length and the memory budget
// (util/memory_budget.h) before allocating.
#include "metrolux/image/image.h"

#include <cstdint>
#include <string>

namespace metrolux {

// Float R, G, B channels, ZIP; each metadata entry as a string attribute; each layer as
// <name>.R/G/B channels. write_exr writes atomically (util/atomic_file.h).
std::string encode_exr(const Image& image, const ImageMetadata& metadata = {},
                       const std::vector<ImageLayer>& layers = {});
std::string encode_pfm(const Image& image);  // "PF", scale -1, rows bottom-up
std::string encode_png(const Image& image, const PngOptions& options);
// The same with an alpha channel: alpha[i] (linear coverage, clamped to [0, 1]) for pixel i,
// stored as 8-bit linear alpha (PNG's alpha is never sRGB-encoded); alpha.size() == pixel count.
std::string encode_png_with_alpha(const Image& image, const std::vector<float>& alpha, const PngOptions& options);
void write_exr(const Image& image, const std::string& path, const ImageMetadata& metadata = {},
               const std::vector<ImageLayer>& layers = {});
Image read_exr(const std::string& path);                      // R, G, B (or Y) as float
void write_pfm(const Image& image, const std::string& path);  // "PF", scale -1, rows bottom-up
Image read_pfm(const std::string& path);                      // "PF" (RGB) or "Pf" (grey), either byte order
void write_png(const Image& image, const std::string& path, const PngOptions& options);
Image read_png(const std::string& path);
Image read_hdr(const std::string& path);  // Radiance RGBE (.hdr) through stb_image, linear float  // 8-bit codes
                                          // (16-bit files reduced) -> decode_srgb8

// The 8-bit value write_png stores for one linear channel value after exposure and tone
// mapping: NaN -> 0, clamped to [0, 1], sRGB transfer (IEC 61966-2-1), rounded to nearest.
uint8_t encode_srgb8(float linear);
// The linear value of an 8-bit sRGB code (the exact IEC 61966-2-1 curve).
float decode_srgb8(uint8_t code);
// Exposure (times 2^stops) then, if tonemap, Reinhard on luminance: c / (1 + L(c)).
Rgb apply_exposure_tonemap(Rgb c, const PngOptions& options);

}  // namespace metrolux
