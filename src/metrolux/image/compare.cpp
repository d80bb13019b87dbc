#include "metrolux/image/compare.h"

#include "metrolux/math/vec.h"
#include "metrolux/util/error.h"

#include <cmath>

namespace metrolux {
namespace {

void check_same_size(const Image& test, const Image& reference) {
  if (test.width != reference.width || test.height != reference.height)
    fail("cannot compare images of different sizes: test is {}x{}, reference is {}x{}", test.width, test.height,
         reference.width, reference.height);
}

}  // namespace

ImageDiff compare_images(const Image& test, const Image& reference, std::optional<PixelRect> region) {
  check_same_size(test, reference);
  PixelRect r = region.value_or(PixelRect{0, 0, test.width, test.height});
  if (r.width <= 0 || r.height <= 0 || r.x0 < 0 || r.y0 < 0 || r.x0 > test.width - r.width ||
      r.y0 > test.height - r.height)
    fail("comparison rectangle x0={} y0={} w={} h={} is empty or not inside the {}x{} image", r.x0, r.y0, r.width,
         r.height, test.width, test.height);

  double se = 0, rel = 0, ae = 0;
  Rgbd sum_a, sum_b;
  ImageDiff diff;
  for (int y = r.y0; y < r.y0 + r.height; ++y)
    for (int x = r.x0; x < r.x0 + r.width; ++x) {
      Rgb a = test.at(x, y), b = reference.at(x, y);
      if (!is_finite(a)) ++diff.nonfinite;
      sum_a += a;
      sum_b += b;
      for (int c = 0; c < 3; ++c) {
        double d = double(a[c]) - double(b[c]);
        se += d * d;
        rel += d * d / (double(b[c]) * double(b[c]) + 1e-2);
        ae += std::abs(d);
      }
    }
  diff.pixels = static_cast<size_t>(r.width) * static_cast<size_t>(r.height);
  double n = 3.0 * double(diff.pixels);
  diff.rmse = std::sqrt(se / n);
  diff.rel_mse = rel / n;
  diff.mae = ae / n;
  diff.mean_a = sum_a.to_rgb(1.0 / double(diff.pixels));
  diff.mean_b = sum_b.to_rgb(1.0 / double(diff.pixels));
  return diff;
}

Rgb error_ramp(float e) {
  e = std::clamp(e, -1.0f, 1.0f);
  const Rgb white(1.0f), blue(0.0f, 0.0f, 1.0f), red(1.0f, 0.0f, 0.0f);
  return e < 0 ? white * (1 + e) + blue * (-e) : white * (1 - e) + red * e;
}

Image error_image(const Image& test, const Image& reference) {
  check_same_size(test, reference);
  Image out(test.width, test.height);
  for (size_t i = 0; i < out.pixels.size(); ++i) {
    Rgb a = test.pixels[i], b = reference.pixels[i];
    if (!is_finite(a) || !is_finite(b)) {
      out.pixels[i] = Rgb(0.0f, 1.0f, 0.0f);
      continue;
    }
    float lb = luminance(b);
    out.pixels[i] = error_ramp((luminance(a) - lb) / (std::abs(lb) + 1e-2f));
  }
  return out;
}

}  // namespace metrolux
