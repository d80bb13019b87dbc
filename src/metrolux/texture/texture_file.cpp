#include "metrolux/texture/texture_file.h"

#include "metrolux/image/image.h"
#include "metrolux/util/error.h"
#include "metrolux/util/image_claim.h"
#include "metrolux/util/input_file.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

// Our own private copy of stb_image (static functions): no symbols shared with the copy inside
// tinygltf.
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_NO_STDIO
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#endif
#include <stb/stb_image.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace metrolux {
namespace {

float srgb_decode(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

void check_size(const std::string& name, long long w, long long h) {
  if (w <= 0 || h <= 0 || w > Texture::kMaxSide || h > Texture::kMaxSide ||
      uint64_t(w) * uint64_t(h) > Texture::kMaxPixels)
    fail("{}: texture of {} x {} pixels is outside the limits (1 to {} per side, {} pixels)", name, w, h,
         Texture::kMaxSide, Texture::kMaxPixels);
}

// Expands 1-4 components of floats (already decoded to linear where colour) to RGB(A).
Texture make_texture(const std::string& name, int w, int h, int comp, bool keep_alpha, const TexelMap& map,
                     const std::function<float(size_t, int)>& value) {
  const bool alpha = keep_alpha && (comp == 2 || comp == 4);
  const int out = alpha ? 4 : 3;
  const size_t n = size_t(w) * size_t(h);
  std::vector<float> texels(n * size_t(out));
  for (size_t i = 0; i < n; ++i) {
    Rgb c = comp >= 3 ? Rgb{value(i, 0), value(i, 1), value(i, 2)} : Rgb{value(i, 0)};
    if (map) c = map(c);
    float* t = &texels[i * size_t(out)];
    t[0] = c.r;
    t[1] = c.g;
    t[2] = c.b;
    if (alpha) t[3] = value(i, comp - 1);
  }
  return Texture(name, w, h, out, std::move(texels));
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace

Texture texture_from_pixels(const std::string& name, int width, int height, int components, int bits,
                            const unsigned char* pixels, size_t size, TexelEncoding encoding, bool keep_alpha,
                            const TexelMap& map) {
  check_size(name, width, height);
  if (components < 1 || components > 4 || (bits != 8 && bits != 16))
    fail("{}: image with {} components of {} bits is not supported", name, components, bits);
  const size_t bytes = size_t(width) * size_t(height) * size_t(components) * size_t(bits / 8);
  if (size < bytes)
    fail("{}: image data has {} bytes for {} x {} x {} x {} bits", name, size, width, height, components, bits);
  float lut[256];
  for (int i = 0; i < 256; ++i)
    lut[i] = encoding == TexelEncoding::srgb ? srgb_decode(float(i) / 255.0f) : float(i) / 255.0f;
  const bool alpha_channel = components == 2 || components == 4;
  return make_texture(name, width, height, components, keep_alpha, map, [&](size_t i, int c) {
    const size_t k = i * size_t(components) + size_t(c);
    const bool is_alpha = alpha_channel && c == components - 1;
    if (bits == 8) return is_alpha ? float(pixels[k]) / 255.0f : lut[pixels[k]];
    uint16_t v;
    std::memcpy(&v, pixels + 2 * k, 2);
    const float f = float(v) / 65535.0f;
    return is_alpha || encoding == TexelEncoding::linear ? f : srgb_decode(f);
  });
}

Texture decode_texture(const std::string& name, const unsigned char* bytes, size_t size, TexelEncoding encoding,
                       bool keep_alpha, const TexelMap& map) {
  if (size > size_t(INT32_MAX)) fail("{}: image of {} bytes is too large", name, size);
  int w = 0, h = 0, comp = 0;
  if (!stbi_info_from_memory(bytes, int(size), &w, &h, &comp))
    fail("{}: cannot decode image: {}", name, stbi_failure_reason() ? stbi_failure_reason() : "unknown format");
  check_size(name, w, h);
  // What the header claims against the file's size and the memory budget (util/image_claim.h).
  check_encoded_image(name, bytes, size);
  if (stbi_is_hdr_from_memory(bytes, int(size))) {
    float* data = stbi_loadf_from_memory(bytes, int(size), &w, &h, &comp, 0);
    if (!data) fail("{}: cannot decode image: {}", name, stbi_failure_reason());
    std::unique_ptr<float, void (*)(void*)> hold(data, stbi_image_free);
    return make_texture(name, w, h, comp, keep_alpha, map,
                        [&](size_t i, int c) { return data[i * size_t(comp) + size_t(c)]; });
  }
  const bool wide = stbi_is_16_bit_from_memory(bytes, int(size));
  void* data = wide ? static_cast<void*>(stbi_load_16_from_memory(bytes, int(size), &w, &h, &comp, 0))
                    : static_cast<void*>(stbi_load_from_memory(bytes, int(size), &w, &h, &comp, 0));
  if (!data) fail("{}: cannot decode image: {}", name, stbi_failure_reason() ? stbi_failure_reason() : "corrupt data");
  std::unique_ptr<void, void (*)(void*)> hold(data, stbi_image_free);
  const size_t n = size_t(w) * size_t(h) * size_t(comp) * (wide ? 2 : 1);
  return texture_from_pixels(name, w, h, comp, wide ? 16 : 8, static_cast<const unsigned char*>(data), n, encoding,
                             keep_alpha, map);
}

Texture read_texture(const std::string& path, TexelEncoding encoding, bool keep_alpha, const TexelMap& map) {
  const std::string ext = lower_extension(path);
  if (ext == ".exr" || ext == ".pfm") {
    const Image img = read_image(path);
    check_size(path, img.width, img.height);
    return make_texture(path, img.width, img.height, 3, false, map, [&](size_t i, int c) { return img.pixels[i][c]; });
  }
  // A FIFO, a device, a directory or a file beyond the input limit is refused by name, not read
  // (util/input_file.h).
  const std::string bytes = read_input_file(path, "texture file");
  if (bytes.empty()) fail("{}: texture file is empty", path);
  return decode_texture(path, reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), encoding, keep_alpha,
                        map);
}

}  // namespace metrolux
