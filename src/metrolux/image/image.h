#pragma once
// Linear RGB float image, row-major, (0,0) top-left.
#include "metrolux/math/vec.h"

#include <string>
#include <utility>
#include <vector>

namespace metrolux {

struct Image {
  int width = 0, height = 0;
  std::vector<Rgb> pixels;

  Image() = default;
  Image(int w, int h) : width(w), height(h), pixels(static_cast<size_t>(w) * h) {}
  Image(int w, int h, Rgb fill) : width(w), height(h), pixels(static_cast<size_t>(w) * h, fill) {}
  Rgb& at(int x, int y) { return pixels[static_cast<size_t>(y) * width + x]; }
  const Rgb& at(int x, int y) const { return pixels[static_cast<size_t>(y) * width + x]; }
};

struct PngOptions {
  float exposure = 0.0f;  // stops: pixel * 2^exposure before the transfer
  bool tonemap = false;   // Reinhard x/(1+x) on luminance before sRGB
};

// Header attributes (name, value) stored as string attributes in an EXR header (e.g. "seed",
// "method", "metrolux_version"); PFM and PNG have no place for them and ignore them.
using ImageMetadata = std::vector<std::pair<std::string, std::string>>;

// An extra image of the same size stored with the main one: in an EXR as the channels
// <name>.R, <name>.G, <name>.B next to the main R, G, B (a multi-layer EXR as Blender, Nuke and
// denoisers read it); for .pfm and .png as a sidecar file layer_path(path, name).
struct ImageLayer {
  std::string name;  // [A-Za-z0-9_]+, e.g. "albedo"
  Image image;
};

// Writes by extension: .exr (float RGB, linear, with metadata and layers), .pfm (linear), .png
// (8-bit sRGB preview; layers as sidecars with the same exposure). Throws metrolux::Error naming
// the path on an unknown extension, a layer of another size, or an I/O failure.
void write_image(const Image& image, const std::string& path, const PngOptions& png = {},
                 const ImageMetadata& metadata = {}, const std::vector<ImageLayer>& layers = {});
// Reads .exr, .pfm (linear) or .png (as sRGB, decoded to linear; 16-bit files are read at 8
// bits, alpha is dropped). Throws metrolux::Error naming the path on failure.
Image read_image(const std::string& path);

// "out.exr" + "albedo" -> "out.albedo.exr" (the sidecar name of a layer for .pfm and .png).
std::string layer_path(const std::string& path, const std::string& layer);

}  // namespace metrolux
