// The environment light (scene/environment.h, docs/DESIGN.md §2.6): sample() and pdf() agree and
// pdf integrates to 1; the image alone is sampled in proportion to its luminance; the uniform sky
// is the 1x1 image (uniform over the sphere); a sun gives the irradiance E cos(theta) it is
// given; rotation turns the image about +Y; bad suns are refused by name.
#include "metrolux/scene/environment.h"
#include "metrolux/math/frame.h"
#include "metrolux/math/sampling.h"
#include "metrolux/util/error.h"
#include "metrolux/util/rng.h"

#include <gtest/gtest.h>

#include <cmath>

namespace metrolux {
namespace {

Vec3 uniform_sphere(float u1, float u2) {
  const float z = 1.0f - 2.0f * u1, r = std::sqrt(std::max(0.0f, 1.0f - z * z)), phi = 2.0f * kPi * u2;
  return {r * std::cos(phi), z, r * std::sin(phi)};
}

Image test_image() {
  Image img(8, 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) img.at(x, y) = Rgb{0.1f + 0.3f * float((x * 3 + y * 5) % 7), 0.2f, 0.05f * float(x)};
  img.at(5, 1) = Rgb{40.0f, 30.0f, 20.0f};
  return img;
}

TEST(Environment, UniformSkyIsTheOneByOneImage) {
  const Environment env(Rgb{1.0f, 0.5f, 0.25f});
  EXPECT_TRUE(env.uniform());
  EXPECT_EQ(env.mean_radiance().g, 0.5f);
  Rng rng(3);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 d = uniform_sphere(rng.uniform(), rng.uniform());
    EXPECT_EQ(env.radiance(d).r, 1.0f);
    EXPECT_NEAR(env.pdf(d), 1.0f / (4.0f * kPi), 1e-5f);
    float pdf = 0;
    const Vec3 s = env.sample(rng.uniform(), rng.uniform(), pdf);
    EXPECT_NEAR(length(s), 1.0f, 1e-5f);
    EXPECT_NEAR(pdf, 1.0f / (4.0f * kPi), 1e-5f);
  }
}

TEST(Environment, PdfIntegratesToOneAndMatchesSample) {
  Environment env(test_image(), 30.0f, 2.0f);
  env.add_sun({normalize(Vec3{0.3f, 0.8f, -0.2f}), Rgb{5.0f}, 2.0f});
  Rng rng(5);
  // int pdf dw by uniform sphere sampling (the sun's cone is small: it adds p_sun exactly, so it
  // is integrated separately by its own cone below).
  const int n = 400000;
  double integral = 0;
  for (int k = 0; k < n; ++k) integral += env.pdf(uniform_sphere(rng.uniform(), rng.uniform())) * 4.0 * kPi;
  integral /= n;
  EXPECT_NEAR(integral, 1.0, 0.03);
  // sample() reports pdf(d) for the direction it returns; E[L/pdf] = 4 pi mean radiance.
  Rgbd sum;
  for (int k = 0; k < n; ++k) {
    float pdf = 0;
    const Vec3 d = env.sample(rng.uniform(), rng.uniform(), pdf);
    ASSERT_GT(pdf, 0.0f);
    ASSERT_NEAR(pdf, env.pdf(d), 1e-3f * pdf);
    sum += env.radiance(d) / pdf;
  }
  const Rgb mean = sum.to_rgb(1.0 / (4.0 * kPi * n));
  EXPECT_NEAR(mean.r, env.mean_radiance().r, 0.01 * env.mean_radiance().r);
  EXPECT_NEAR(mean.g, env.mean_radiance().g, 0.01 * env.mean_radiance().g);
  EXPECT_NEAR(mean.b, env.mean_radiance().b, 0.01 * env.mean_radiance().b);
}

TEST(Environment, ImageAloneIsSampledByLuminance) {
  const Environment env(test_image(), 0.0f, 1.0f);
  Rng rng(9);
  float ratio = -1;
  for (int k = 0; k < 2000; ++k) {
    float pdf = 0;
    const Vec3 d = env.sample(rng.uniform(), rng.uniform(), pdf);
    const float r = luminance(env.radiance(d)) / pdf;
    if (ratio < 0) ratio = r;
    ASSERT_NEAR(r, ratio, 2e-3f * ratio);
  }
}

// The sun alone: int L(d) max(0, d.n) dw = E cos(theta) for a plane at theta to the sun.
TEST(Environment, SunGivesItsIrradianceTimesCosine) {
  const Vec3 toward = normalize(Vec3{0.2f, 1.0f, 0.1f});
  Environment env;
  env.add_sun({toward, Rgb{3.0f, 2.0f, 1.0f}, 0.53f});
  EXPECT_FALSE(env.black());
  EXPECT_FALSE(env.uniform());
  Rng rng(2);
  for (float theta_deg : {0.0f, 30.0f, 60.0f, 80.0f}) {
    const float t = theta_deg * kPi / 180.0f;
    const Vec3 n = Frame(toward).to_world({std::sin(t), 0.0f, std::cos(t)});
    double sum = 0;
    const int count = 20000;
    for (int k = 0; k < count; ++k) {
      float pdf = 0;
      const Vec3 d = env.sample(rng.uniform(), rng.uniform(), pdf);
      sum += env.radiance(d).g * std::max(0.0f, dot(d, n)) / pdf;
    }
    EXPECT_NEAR(sum / count, 2.0 * std::cos(t), 2e-3) << theta_deg;
  }
}

TEST(Environment, RotationTurnsTheImageAboutY) {
  Image img(4, 2, Rgb{0.0f});
  img.at(2, 0) = Rgb{1.0f};  // columns 2: phi in [0, pi/2): around the direction toward -Z, turning to +X
  const Environment plain(img, 0.0f, 1.0f), turned(img, 90.0f, 1.0f);
  // Row 0 is the upper hemisphere; column 2's centre is phi = pi/4: d_env = (sin t sin pi/4, cos t, -sin t cos pi/4).
  const float s = std::sin(1.0f), c = std::cos(1.0f);
  const Vec3 d_env = normalize(Vec3{s * 0.70710678f, c, -s * 0.70710678f});
  EXPECT_EQ(plain.radiance(d_env).r, 1.0f);
  // Turned by +90 degrees counter-clockwise seen from above (R_y(90): x' = z, z' = -x).
  const Vec3 d_turned{d_env.z, d_env.y, -d_env.x};
  EXPECT_EQ(turned.radiance(d_turned).r, 1.0f);
  EXPECT_EQ(turned.radiance(d_env).r, 0.0f);
}

TEST(Environment, BadSunIsRefusedByName) {
  Environment env(Rgb{1.0f});
  EXPECT_THROW(env.add_sun({Vec3{0, 0, 0}, Rgb{1.0f}, 0.53f}, "--sun"), Error);
  EXPECT_THROW(env.add_sun({Vec3{0, 1, 0}, Rgb{-1.0f}, 0.53f}, "--sun"), Error);
  try {
    env.add_sun({Vec3{0, 1, 0}, Rgb{1.0f}, 0.0f}, "--sun");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--sun"), std::string::npos);
  }
}

}  // namespace
}  // namespace metrolux
