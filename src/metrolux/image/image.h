#pragma once
// Linear RGB float image, row-major, (0,0) top-left.
#include "metrolux/math/vec.h"

#include <string>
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
  float exposure = 0.0f;   // stops: pixel * 2^exposure before the transfer
  bool tonemap = false;    // Reinhard x/(1+x) on luminance before sRGB
};

// Writes by extension: .exr (float RGB, linear), .pfm (linear), .png (8-bit sRGB preview).
// Throws metrolux::Error naming the path on an unknown extension or I/O failure.
void write_image(const Image& image, const std::string& path, const PngOptions& png = {});
// Reads .exr or .pfm back (linear). Throws metrolux::Error naming the path on failure.
Image read_image(const std::string& path);

}  // namespace metrolux
