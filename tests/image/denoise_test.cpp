// The à-trous denoiser (image/denoise.h) on synthetic images with a known truth: it lowers the
// error of a noisy image by a large factor, keeps geometric edges (normal, depth), albedo edges
// (texture) and a shadow edge on one flat surface (its luminance weight alone), propagates an
// honest variance, does not depend on the thread count, and refuses bad input by name.
#include "metrolux/image/denoise.h"
#include "metrolux/util/error.h"
#include "metrolux/util/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace metrolux {
namespace {

constexpr int kW = 96, kH = 64;

// A synthetic render: its truth, the noisy image (Gaussian noise of standard deviation
// sigma(truth) per channel, all channels moved together as in a camera sample), its variance
// and the guides.
struct Synthetic {
  Image truth, noisy, variance, stream_difference, albedo, normal, depth;
};

float gaussian(Rng& rng) {
  const float u1 = std::max(rng.uniform(), 1e-7f), u2 = rng.uniform();
  return std::sqrt(-2.0f * std::log(u1)) * std::cos(6.2831853f * u2);
}

// Left of column `edge` a wall facing +x at depth 2 (albedo a_left), right of it one facing +z
// at depth 3 (albedo a_right); the illumination E(x, y) on each, the pixel's value albedo * E.
template <typename Illum, typename Albedo>
Synthetic make_synthetic(Illum illumination, Albedo albedo_at, float relative_sigma, uint64_t seed, int edge = kW / 2) {
  Synthetic s;
  for (Image* im : {&s.truth, &s.noisy, &s.variance, &s.stream_difference, &s.albedo, &s.normal, &s.depth})
    *im = Image(kW, kH);
  Rng rng(seed, 0);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const bool left = x < edge;
      const Rgb a = albedo_at(x, y);
      const Rgb v = a * illumination(x, y);
      // Two streams of equal counts (render/film.h): m0, m1 each of relative deviation
      // sqrt(2) sigma; the pixel mean (m0 + m1) / 2, the half-difference (m0 - m1) / 2.
      const float g0 = gaussian(rng), g1 = gaussian(rng);
      s.truth.at(x, y) = v;
      s.noisy.at(x, y) = v * (1.0f + relative_sigma * (g0 + g1) / std::sqrt(2.0f));
      s.stream_difference.at(x, y) = v * (relative_sigma * (g0 - g1) / std::sqrt(2.0f));
      s.variance.at(x, y) = v * v * (relative_sigma * relative_sigma);
      s.albedo.at(x, y) = a;
      s.normal.at(x, y) = left ? Rgb{1, 0, 0} : Rgb{0, 0, 1};
      s.depth.at(x, y) = Rgb{left ? 2.0f : 3.0f};
    }
  return s;
}

DenoiseInput input_of(const Synthetic& s, bool guides = true) {
  DenoiseInput in;
  in.color = &s.noisy;
  in.variance = &s.variance;
  if (guides) {
    in.albedo = &s.albedo;
    in.normal = &s.normal;
    in.depth = &s.depth;
  }
  return in;
}

// Relative RMSE of the luminance over columns [x0, x1).
double rel_rmse(const Image& image, const Image& truth, int x0 = 0, int x1 = kW) {
  double e = 0, m = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = x0; x < x1; ++x) {
      const double d = luminance(image.at(x, y)) - luminance(truth.at(x, y));
      e += d * d;
      m += luminance(truth.at(x, y));
    }
  const double n = static_cast<double>(kH) * (x1 - x0);
  return std::sqrt(e / n) / (m / n);
}

// Mean relative error (signed) of the luminance in column x: a blur across an edge moves it.
double column_bias(const Image& image, const Image& truth, int x) {
  double a = 0, b = 0;
  for (int y = 0; y < kH; ++y) {
    a += luminance(image.at(x, y));
    b += luminance(truth.at(x, y));
  }
  return a / b - 1.0;
}

const auto kGrey = [](int, int) { return Rgb{0.5f}; };
const auto kTwoAlbedos = [](int x, int) { return x < kW / 2 ? Rgb{0.7f, 0.3f, 0.3f} : Rgb{0.3f, 0.3f, 0.7f}; };

TEST(Denoise, LowersTheErrorOfANoisyImageAndKeepsTheGeometricEdge) {
  // A smooth illumination on each wall, 4x brighter on the right: a blur across the edge
  // would move the columns beside it by tens of percent.
  auto illum = [](int x, int y) { return (x < kW / 2 ? 1.0f : 4.0f) * (1.0f + 0.3f * std::sin(0.05f * (x + y))); };
  const Synthetic s = make_synthetic(illum, kTwoAlbedos, 0.2f, 1);
  const DenoiseResult r = make_denoiser("atrous")->denoise(input_of(s));
  const double before = rel_rmse(s.noisy, s.truth), after = rel_rmse(r.image, s.truth);
  std::printf("relative RMSE %.4f -> %.4f (%.1fx); columns at the edge: %+.4f %+.4f\n", before, after, before / after,
              column_bias(r.image, s.truth, kW / 2 - 1), column_bias(r.image, s.truth, kW / 2));
  EXPECT_LT(after, before / 4);
  // A blur across the edge moves these columns by tens of percent (the test below); a kernel cut
  // at the edge averages the sloped light on one side only (~2% here).
  EXPECT_NEAR(column_bias(r.image, s.truth, kW / 2 - 1), 0.0, 0.05);
  EXPECT_NEAR(column_bias(r.image, s.truth, kW / 2), 0.0, 0.05);
  EXPECT_EQ(r.method, "atrous");
  EXPECT_EQ(r.guides, (std::vector<std::string>{"variance", "albedo", "normal", "depth"}));
}

TEST(Denoise, WithoutGuidesTheSameEdgeBlurs) {
  // The test above can fail: the same filter blind to the guides (and to the variance, which
  // then comes from the image) mixes the two walls.
  auto illum = [](int x, int) { return x < kW / 2 ? 1.0f : 4.0f; };
  const Synthetic s = make_synthetic(illum, kGrey, 0.2f, 2);
  DenoiseInput in = input_of(s, false);
  DenoiseOptions o;
  o.sigma_luminance = 1e3f;  // and the luminance weight off
  const DenoiseResult r = make_denoiser("atrous", o)->denoise(in);
  EXPECT_GT(column_bias(r.image, s.truth, kW / 2 - 1), 0.2);
}

TEST(Denoise, KeepsTextureThroughTheAlbedo) {
  // A checkerboard albedo of 1-pixel... 3-pixel squares under a constant light: demodulated, the
  // illumination is flat and the texture comes back exactly.
  auto checker = [](int x, int y) { return ((x / 3 + y / 3) % 2) ? Rgb{0.9f} : Rgb{0.1f, 0.2f, 0.3f}; };
  auto illum = [](int, int) { return 2.0f; };
  const Synthetic s = make_synthetic(illum, checker, 0.2f, 3, kW);  // one wall
  const DenoiseResult r = make_denoiser("atrous")->denoise(input_of(s));
  const double before = rel_rmse(s.noisy, s.truth), after = rel_rmse(r.image, s.truth);
  std::printf("checkerboard: relative RMSE %.4f -> %.4f\n", before, after);
  EXPECT_LT(after, before / 4);
}

TEST(Denoise, KeepsAShadowEdgeOnOneSurfaceByItsLuminance) {
  // One flat wall, no guide tells the lit part from the shadow (the light falls 5x at x = 48):
  // only the luminance weight, in units of the pixels' standard deviation, stops the filter.
  auto illum = [](int x, int) { return x < kW / 2 ? 1.0f : 0.2f; };
  const Synthetic s = make_synthetic(illum, kGrey, 0.1f, 4, kW);
  const DenoiseResult r = make_denoiser("atrous")->denoise(input_of(s));
  const double lit = column_bias(r.image, s.truth, kW / 2 - 1), dark = column_bias(r.image, s.truth, kW / 2);
  std::printf("shadow edge: columns beside it %+.4f %+.4f; relative RMSE %.4f -> %.4f\n", lit, dark,
              rel_rmse(s.noisy, s.truth), rel_rmse(r.image, s.truth));
  EXPECT_NEAR(lit, 0.0, 0.03);
  EXPECT_NEAR(dark, 0.0, 0.10);  // the shadow side: 5x darker, so a little light bleeds in relatively
  EXPECT_LT(rel_rmse(r.image, s.truth), rel_rmse(s.noisy, s.truth) / 2);
}

TEST(Denoise, ItsVarianceFromTheStreamsMatchesTheError) {
  // On a flat wall the output's variance (the two streams cross-filtered, their half-difference
  // squared) against its squared error, pooled. Wrong ones: a propagated sum of w^2 Var leaves
  // out the correlation the filter introduces (~70x too low here); the half-difference filtered
  // with the mean's weights misses the error those data-dependent weights add (~6x too low).
  auto illum = [](int, int) { return 1.0f; };
  double predicted = 0, measured = 0;
  DenoiseOptions o;
  o.iterations = 3;  // a reach of +-16 pixels: ~100 independent blobs over the 4 images
  const int seeds = 4;
  for (int seed = 0; seed < seeds; ++seed) {
    const Synthetic s = make_synthetic(illum, kGrey, 0.2f, 100 + seed, kW);
    DenoiseInput in = input_of(s);
    in.stream_difference = &s.stream_difference;
    const DenoiseResult r = make_denoiser("atrous", o)->denoise(in);
    ASSERT_EQ(r.variance.pixels.size(), s.truth.pixels.size());
    for (size_t i = 0; i < s.truth.pixels.size(); ++i) {
      const double d = luminance(r.image.pixels[i]) - luminance(s.truth.pixels[i]);
      measured += d * d;
      predicted += luminance(r.variance.pixels[i]);  // grey: all channels equal
    }
  }
  std::printf("variance from the streams / squared error: %.3f (%.3g / %.3g per pixel)\n", predicted / measured,
              predicted / (seeds * kW * kH), measured / (seeds * kW * kH));
  // 1.00 here, 0.88 over 32 images (5 passes: 0.67, few independent blobs per image).
  EXPECT_GT(predicted / measured, 0.6);
  EXPECT_LT(predicted / measured, 1.5);
  // Without the stream difference no variance is claimed.
  const Synthetic s = make_synthetic(illum, kGrey, 0.2f, 5, kW);
  EXPECT_TRUE(make_denoiser("atrous")->denoise(input_of(s)).variance.pixels.empty());
}

TEST(Denoise, KeepsTheMeanOfTheImage) {
  // The filter redistributes noise, not light: over the whole image (two walls, an edge, two
  // albedos, a sloped light) the mean stays within the noise of the mean (0.2 / sqrt(6144)
  // ~ 0.3%), and so on each wall.
  auto illum = [](int x, int y) { return (x < kW / 2 ? 1.0f : 4.0f) * (1.0f + 0.3f * std::sin(0.05f * (x + y))); };
  const Synthetic s = make_synthetic(illum, kTwoAlbedos, 0.2f, 9);
  const DenoiseResult r = make_denoiser("atrous")->denoise(input_of(s));
  auto mean = [](const Image& im, int x0, int x1) {
    double m = 0;
    for (int y = 0; y < kH; ++y)
      for (int x = x0; x < x1; ++x) m += luminance(im.at(x, y));
    return m;
  };
  for (auto [x0, x1] : {std::pair{0, kW}, std::pair{0, kW / 2}, std::pair{kW / 2, kW}}) {
    const double ratio = mean(r.image, x0, x1) / mean(s.truth, x0, x1),
                 noisy = mean(s.noisy, x0, x1) / mean(s.truth, x0, x1);
    std::printf("mean over columns [%d, %d): denoised / truth %.5f (noisy %.5f)\n", x0, x1, ratio, noisy);
    EXPECT_NEAR(ratio, 1.0, 0.01);
  }
}

TEST(Denoise, AnAlbedoEdgeAloneStopsTheFilter) {
  // One flat wall (one normal, one depth), two paints meeting at x = 48 under light that also
  // changes there 3x, so strong noise that the luminance weight cannot tell the sides apart:
  // only the albedo weight keeps the paints' illumination apart. With it off the columns beside
  // the edge take light from the other side.
  auto illum = [](int x, int) { return x < kW / 2 ? 1.0f : 3.0f; };
  const Synthetic s = make_synthetic(illum, kTwoAlbedos, 0.5f, 10, kW);
  DenoiseOptions no_lum;
  no_lum.sigma_luminance = 1e4f;
  DenoiseOptions no_albedo = no_lum;
  no_albedo.sigma_albedo = 1e4f;
  const DenoiseResult kept = make_denoiser("atrous", no_lum)->denoise(input_of(s));
  const DenoiseResult blurred = make_denoiser("atrous", no_albedo)->denoise(input_of(s));
  const double k0 = column_bias(kept.image, s.truth, kW / 2 - 1), k1 = column_bias(kept.image, s.truth, kW / 2);
  const double b0 = column_bias(blurred.image, s.truth, kW / 2 - 1), b1 = column_bias(blurred.image, s.truth, kW / 2);
  std::printf("albedo edge: columns beside it %+.4f %+.4f (albedo weight off: %+.4f %+.4f)\n", k0, k1, b0, b1);
  EXPECT_NEAR(k0, 0.0, 0.05);
  EXPECT_NEAR(k1, 0.0, 0.05);
  EXPECT_GT(b0, 0.2);
  EXPECT_LT(b1, -0.1);
}

TEST(Denoise, DoesNotDependOnTheThreadCount) {
  auto illum = [](int x, int y) { return 1.0f + 0.01f * static_cast<float>(x * y % 17); };
  const Synthetic s = make_synthetic(illum, kTwoAlbedos, 0.3f, 6);
  DenoiseOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const Image a = make_denoiser("atrous", one)->denoise(input_of(s)).image;
  const Image b = make_denoiser("atrous", two)->denoise(input_of(s)).image;
  EXPECT_EQ(a.pixels, b.pixels);
}

TEST(Denoise, WithoutAVarianceItEstimatesOneFromTheImage) {
  auto illum = [](int x, int) { return x < kW / 2 ? 1.0f : 3.0f; };
  const Synthetic s = make_synthetic(illum, kTwoAlbedos, 0.2f, 7);
  DenoiseInput in = input_of(s);
  in.variance = nullptr;
  const DenoiseResult r = make_denoiser("atrous")->denoise(in);
  EXPECT_LT(rel_rmse(r.image, s.truth), rel_rmse(s.noisy, s.truth) / 2);
  EXPECT_EQ(r.guides, (std::vector<std::string>{"albedo", "normal", "depth"}));
}

TEST(Denoise, BadInputIsRefusedByName) {
  const Synthetic s = make_synthetic([](int, int) { return 1.0f; }, kGrey, 0.1f, 8);
  DenoiseInput in = input_of(s);
  const Image small(4, 4);
  in.normal = &small;
  try {
    make_denoiser("atrous")->denoise(in);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("normal"), std::string::npos) << e.what();
  }
  EXPECT_THROW(make_denoiser("atrous")->denoise(DenoiseInput{}), Error);
  EXPECT_THROW(make_denoiser("bilateral"), Error);
  DenoiseOptions bad;
  bad.iterations = 0;
  EXPECT_THROW(make_denoiser("atrous", bad), Error);
  const std::vector<std::string> methods = available_denoisers();
  ASSERT_FALSE(methods.empty());
  EXPECT_EQ(methods.front(), "atrous");
  if (methods.size() == 1) {
    try {
      make_denoiser("oidn");
      FAIL() << "no error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("Open Image Denoise"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace metrolux
