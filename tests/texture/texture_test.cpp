// Texture filtering, wrap modes, the mip pyramid, the triangle mean against a brute-force
// average, and 8-bit decoding (texture/texture.h, texture_file.h).
#include "metrolux/texture/texture.h"
#include "metrolux/texture/texture_file.h"
#include "metrolux/util/error.h"
#include "metrolux/util/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace metrolux {
namespace {

// A w x h RGB texture with texel (x, y) = value(x, y) in all three channels.
template <class F>
Texture grey_texture(int w, int h, F value) {
  std::vector<float> t;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) t.push_back(value(x, y));
  return Texture("test", w, h, 3, std::move(t));
}

TEST(Texture, BilinearIsExactAtTexelCentresAndLinearBetween) {
  const Texture t = grey_texture(4, 2, [](int x, int y) { return float(x) + 10.0f * float(y); });
  // Texel (x, y) has its centre at ((x + 0.5) / 4, (y + 0.5) / 2).
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x)
      EXPECT_FLOAT_EQ(t.sample({(float(x) + 0.5f) / 4, (float(y) + 0.5f) / 2}, 0, Wrap::clamp, Wrap::clamp).rgb.r,
                      float(x) + 10.0f * float(y));
  // Half-way between texels 1 and 2 of row 0, and a quarter of the way down to row 1.
  EXPECT_NEAR(t.sample({0.5f, 0.25f + 0.125f}, 0, Wrap::clamp, Wrap::clamp).rgb.r, 1.5f + 2.5f, 1e-5f);
}

TEST(Texture, WrapModes) {
  const Texture t = grey_texture(4, 1, [](int x, int) { return float(x); });
  const float c = 0.5f / 4;  // texel 0's centre
  // repeat: u and u + k agree; just left of 0 blends texel 3 and texel 0.
  EXPECT_NEAR(t.sample({c + 3, 0.5f}, 0, Wrap::repeat, Wrap::clamp).rgb.r, 0.0f, 1e-5f);
  EXPECT_NEAR(t.sample({0.0f, 0.5f}, 0, Wrap::repeat, Wrap::clamp).rgb.r, 1.5f, 1e-5f);
  // clamp: the edge texel beyond the edge.
  EXPECT_NEAR(t.sample({-0.7f, 0.5f}, 0, Wrap::clamp, Wrap::clamp).rgb.r, 0.0f, 1e-5f);
  EXPECT_NEAR(t.sample({1.7f, 0.5f}, 0, Wrap::clamp, Wrap::clamp).rgb.r, 3.0f, 1e-5f);
  // mirror: [1, 2) is [0, 1) reversed.
  EXPECT_NEAR(t.sample({1 + c, 0.5f}, 0, Wrap::mirror, Wrap::clamp).rgb.r, 3.0f, 1e-5f);
  EXPECT_NEAR(t.sample({2 - c, 0.5f}, 0, Wrap::mirror, Wrap::clamp).rgb.r, 0.0f, 1e-5f);
  // texel() wraps integer coordinates the same way.
  EXPECT_EQ(t.texel(0, -1, 0, Wrap::repeat, Wrap::repeat).rgb.r, 3.0f);
  EXPECT_EQ(t.texel(0, -1, 0, Wrap::mirror, Wrap::repeat).rgb.r, 0.0f);
  EXPECT_EQ(t.texel(0, 9, 0, Wrap::clamp, Wrap::repeat).rgb.r, 3.0f);
}

TEST(Texture, MipPyramidIsTheBoxFilteredImageAndTheLodBlends) {
  // 4 x 4 with 2 x 2 blocks of 0, 1, 2, 3: level 1 is those block values, level 2 their mean.
  const Texture t = grey_texture(4, 4, [](int x, int y) { return float(x / 2 + 2 * (y / 2)); });
  ASSERT_EQ(t.levels(), 3);
  EXPECT_FLOAT_EQ(t.texel(1, 0, 0, Wrap::clamp, Wrap::clamp).rgb.r, 0.0f);
  EXPECT_FLOAT_EQ(t.texel(1, 1, 0, Wrap::clamp, Wrap::clamp).rgb.r, 1.0f);
  EXPECT_FLOAT_EQ(t.texel(1, 0, 1, Wrap::clamp, Wrap::clamp).rgb.r, 2.0f);
  EXPECT_FLOAT_EQ(t.texel(2, 0, 0, Wrap::clamp, Wrap::clamp).rgb.r, 1.5f);
  EXPECT_FLOAT_EQ(t.mean().rgb.r, 1.5f);
  // At the centre of texel (1, 0) of level 1 (u = 0.75, v = 0.25): level 0 there blends texels
  // 2..3 x 0..1 (all 1), level 1 gives 1, level 2 gives 1.5; lod 1.5 is half-way.
  const Vec2 uv{0.75f, 0.25f};
  EXPECT_NEAR(t.sample(uv, 1.0f, Wrap::clamp, Wrap::clamp).rgb.r, 1.0f, 1e-5f);
  EXPECT_NEAR(t.sample(uv, 1.5f, Wrap::clamp, Wrap::clamp).rgb.r, 1.25f, 1e-5f);
  EXPECT_NEAR(t.sample(uv, 9.0f, Wrap::clamp, Wrap::clamp).rgb.r, 1.5f, 1e-5f);  // clamped to the top
  EXPECT_FLOAT_EQ(Texture::lod_of_footprint(8.0f), 3.0f);
  EXPECT_FLOAT_EQ(Texture::lod_of_footprint(0.5f), 0.0f);
}

TEST(Texture, TriangleMeanMatchesABruteForceAverage) {
  // A random texture; the mean over UV triangles of many sizes (a few texels to many times the
  // texture, wrapping) against a dense Monte Carlo average of level-0 bilinear lookups.
  Rng rng(7, 0);
  const Texture t = grey_texture(64, 32, [&](int, int) { return rng.uniform(); });
  for (int trial = 0; trial < 12; ++trial) {
    const float scale = std::pow(2.0f, float(trial % 6) - 3.0f);  // 1/8 to 4 texture widths
    const Vec2 a{rng.uniform() * 2 - 1, rng.uniform() * 2 - 1};
    const Vec2 b = a + Vec2{scale * (0.3f + rng.uniform()), scale * (rng.uniform() - 0.5f)};
    const Vec2 c = a + Vec2{scale * (rng.uniform() - 0.5f), scale * (0.3f + rng.uniform())};
    double sum = 0;
    const int n = 40000;
    for (int i = 0; i < n; ++i) {
      float s = rng.uniform(), r = rng.uniform();
      if (s + r > 1) s = 1 - s, r = 1 - r;
      sum += t.sample(a + (b - a) * s + (c - a) * r, 0, Wrap::repeat, Wrap::repeat).rgb.r;
    }
    const double brute = sum / n;
    const float mean = t.triangle_mean(a, b, c, Wrap::repeat, Wrap::repeat).rgb.r;
    // Brute force: standard error ~0.29 / 200 = 0.0015. The texel noise averaged over a small
    // triangle (a few texels) is what the quadrature approximates: allow 0.02.
    EXPECT_NEAR(mean, brute, 0.02) << "trial " << trial << " scale " << scale;
  }
  // A ramp in u: the mean over any triangle inside one period is the ramp at its centroid.
  const Texture ramp = grey_texture(256, 4, [](int x, int) { return (float(x) + 0.5f) / 256; });
  const Vec2 a{0.1f, 0.2f}, b{0.7f, 0.3f}, c{0.4f, 0.9f};
  EXPECT_NEAR(ramp.triangle_mean(a, b, c, Wrap::repeat, Wrap::repeat).rgb.r, (0.1f + 0.7f + 0.4f) / 3, 2e-3f);
}

TEST(TextureFile, EightBitCodesAreDecodedFromSrgbAndAlphaIsLinear) {
  // 2 x 1 RGBA: (255, 188, 0, 128) and (0, 0, 0, 255).
  const unsigned char px[8] = {255, 188, 0, 128, 0, 0, 0, 255};
  const Texture t = texture_from_pixels("px", 2, 1, 4, 8, px, sizeof(px), TexelEncoding::srgb);
  ASSERT_TRUE(t.has_alpha());
  const Rgba v = t.texel(0, 0, 0, Wrap::clamp, Wrap::clamp);
  EXPECT_FLOAT_EQ(v.rgb.r, 1.0f);
  EXPECT_NEAR(v.rgb.g, 0.5029f, 1e-3f);  // sRGB 188/255 -> 0.503 linear
  EXPECT_EQ(v.rgb.b, 0.0f);
  EXPECT_NEAR(v.a, 128.0f / 255, 1e-6f);
  const Texture lin = texture_from_pixels("px", 2, 1, 4, 8, px, sizeof(px), TexelEncoding::linear, false);
  EXPECT_FALSE(lin.has_alpha());
  EXPECT_NEAR(lin.texel(0, 0, 0, Wrap::clamp, Wrap::clamp).rgb.g, 188.0f / 255, 1e-6f);
}

TEST(TextureFile, BadInputNamesTheFile) {
  const unsigned char junk[16] = {1, 2, 3};
  try {
    decode_texture("junk.png", junk, sizeof(junk), TexelEncoding::srgb);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("junk.png"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_texture("/nonexistent/texture.jpg", TexelEncoding::srgb), Error);
  EXPECT_THROW(Texture("big", 20000, 1, 3, std::vector<float>(60000)), Error);
}

}  // namespace
}  // namespace metrolux
