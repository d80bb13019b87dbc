#pragma once
// Reading textures (docs/DESIGN.md §2.8): image files and encoded images (glTF's embedded ones)
// decoded once into a linear-float Texture.
#include "metrolux/texture/texture.h"

#include <functional>
#include <string>

namespace metrolux {

// How 8-bit codes map to values: sRGB-encoded colour (base colour, emission: decoded with the
// sRGB transfer function) or linear data. Alpha is always linear. HDR formats are linear.
enum class TexelEncoding : uint8_t { srgb, linear };

// A function applied to every texel's colour after decoding and before the mip pyramid is built
// (a loader's non-linear map from a file's colour to a material parameter); may be empty.
using TexelMap = std::function<Rgb(Rgb)>;

// Decodes an image file: JPEG, PNG, BMP, TGA, GIF, PSD (8 or 16 bit, through stb_image), Radiance
// .hdr (linear), OpenEXR and PFM (linear, through image/). The alpha channel is kept if the file
// has one and keep_alpha. Throws metrolux::Error naming the file if it cannot be read or
// decoded, or is larger than Texture::kMaxSide / kMaxPixels (checked before decoding).
Texture read_texture(const std::string& path, TexelEncoding encoding, bool keep_alpha = true, const TexelMap& map = {});
// The same from the bytes of an encoded image (e.g. a glTF buffer view); `name` names it in errors.
Texture decode_texture(const std::string& name, const unsigned char* bytes, size_t size, TexelEncoding encoding,
                       bool keep_alpha = true, const TexelMap& map = {});
// From decoded 8-bit or 16-bit pixels (tinygltf's images): width * height * components values
// of `bits` bits each (1 to 4 components: grey, grey + alpha, RGB, RGBA).
Texture texture_from_pixels(const std::string& name, int width, int height, int components, int bits,
                            const unsigned char* pixels, size_t size, TexelEncoding encoding, bool keep_alpha = true,
                            const TexelMap& map = {});

}  // namespace metrolux
