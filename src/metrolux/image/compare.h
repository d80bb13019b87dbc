#pragma once
// Image comparison metrics (`metrolux compare`): a test image against a reference, over the
// whole image or a rectangle. All means are over pixels x 3 channels unless noted; non-finite
// values propagate into the metrics (a NaN in the test image makes them NaN) and are counted.
#include "metrolux/image/image.h"

#include <cstddef>
#include <optional>

namespace metrolux {

struct PixelRect {
  int x0 = 0, y0 = 0;  // top-left pixel, (0,0) = top-left of the image
  int width = 0, height = 0;
};

struct ImageDiff {
  double rmse = 0;       // sqrt(mean (a - b)^2)
  double rel_mse = 0;    // mean (a - b)^2 / (b^2 + 1e-2), b = reference
  double mae = 0;        // mean |a - b|
  Rgb mean_a, mean_b;    // per-channel means of test (a) and reference (b) over the region
  size_t pixels = 0;     // pixels compared
  size_t nonfinite = 0;  // pixels of the test image with a NaN or infinite channel
};

// Compares `test` (a) against `reference` (b) over `region` (default: the whole image).
// Throws metrolux::Error if the sizes differ (naming both) or the region is empty or not inside
// the image.
ImageDiff compare_images(const Image& test, const Image& reference, std::optional<PixelRect> region = std::nullopt);

// False-colour map of the signed relative luminance error e = (L(a) - L(b)) / (|L(b)| + 1e-2),
// clamped to [-1, 1]: blue at -1 (test too dark), white at 0, red at +1 (test too bright);
// linear RGB, so write_image(..png) shows these colours. Pixels where either image is non-finite
// are green. Throws metrolux::Error on a size mismatch.
Image error_image(const Image& test, const Image& reference);

// The ramp error_image uses: e in [-1, 1] -> blue-white-red (linear RGB).
Rgb error_ramp(float e);

}  // namespace metrolux
