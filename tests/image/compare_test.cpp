#include "metrolux/image/compare.h"
#include "metrolux/util/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace metrolux {
namespace {

Image gradient(int w, int h) {
  Image image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) image.at(x, y) = Rgb(0.1f * x, 0.05f * y, 0.5f);
  return image;
}

TEST(CompareImages, IdenticalImagesHaveZeroError) {
  Image a = gradient(9, 5);
  ImageDiff d = compare_images(a, a);
  EXPECT_EQ(d.rmse, 0);
  EXPECT_EQ(d.rel_mse, 0);
  EXPECT_EQ(d.mae, 0);
  EXPECT_EQ(d.pixels, 45u);
  EXPECT_EQ(d.nonfinite, 0u);
  EXPECT_NEAR(d.mean_a.r, 0.1 * 4, 1e-6);  // mean x = 4
  EXPECT_NEAR(d.mean_a.g, 0.05 * 2, 1e-6);
  EXPECT_EQ(d.mean_a, d.mean_b);
}

TEST(CompareImages, ConstantOffset) {
  // a = b + 0.25 everywhere: rmse = mae = 0.25; rel_mse = mean 0.0625 / (b^2 + 0.01).
  Image b(4, 3, Rgb(0.5f, 1.0f, 0.0f)), a = b;
  for (Rgb& p : a.pixels) p += Rgb(0.25f);
  ImageDiff d = compare_images(a, b);
  EXPECT_NEAR(d.rmse, 0.25, 1e-7);
  EXPECT_NEAR(d.mae, 0.25, 1e-7);
  double expected_rel = (0.0625 / 0.26 + 0.0625 / 1.01 + 0.0625 / 0.01) / 3.0;
  EXPECT_NEAR(d.rel_mse, expected_rel, 1e-9);
  EXPECT_NEAR(d.mean_a.r - d.mean_b.r, 0.25, 1e-6);
}

TEST(CompareImages, RmseWeighsLargeErrorsMoreThanMae) {
  // One pixel of 12 differs by 1 in all channels: mae = 1/12, rmse = sqrt(1/12).
  Image b(4, 3, Rgb(0.0f)), a = b;
  a.at(2, 1) = Rgb(1.0f);
  ImageDiff d = compare_images(a, b);
  EXPECT_NEAR(d.mae, 1.0 / 12, 1e-9);
  EXPECT_NEAR(d.rmse, std::sqrt(1.0 / 12), 1e-9);
}

TEST(CompareImages, RectangleRestrictsTheRegion) {
  Image b = gradient(10, 8), a = b;
  // Differ only inside x in [2, 5), y in [3, 7).
  for (int y = 3; y < 7; ++y)
    for (int x = 2; x < 5; ++x) a.at(x, y) += Rgb(0.5f);
  ImageDiff inside = compare_images(a, b, PixelRect{2, 3, 3, 4});
  EXPECT_EQ(inside.pixels, 12u);
  EXPECT_NEAR(inside.rmse, 0.5, 1e-7);
  ImageDiff outside = compare_images(a, b, PixelRect{5, 0, 5, 8});
  EXPECT_EQ(outside.rmse, 0);
  ImageDiff whole = compare_images(a, b);
  EXPECT_NEAR(whole.rmse, 0.5 * std::sqrt(12.0 / 80.0), 1e-7);
  // A rectangle covering the whole image equals no rectangle.
  EXPECT_EQ(compare_images(a, b, PixelRect{0, 0, 10, 8}).rmse, whole.rmse);
}

TEST(CompareImages, RejectsBadSizesAndRectangles) {
  Image a(4, 3), b(3, 4);
  try {
    compare_images(a, b);
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("4x3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("3x4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(compare_images(a, a, PixelRect{0, 0, 0, 1}), Error);
  EXPECT_THROW(compare_images(a, a, PixelRect{-1, 0, 2, 2}), Error);
  EXPECT_THROW(compare_images(a, a, PixelRect{3, 0, 2, 2}), Error);
  EXPECT_THROW(compare_images(a, a, PixelRect{0, 2, 1, 2}), Error);
  EXPECT_THROW(error_image(a, b), Error);
}

TEST(CompareImages, NonFiniteTestPixelsAreCountedAndPropagate) {
  Image b(2, 2, Rgb(1.0f)), a = b;
  a.at(1, 1).g = std::numeric_limits<float>::quiet_NaN();
  ImageDiff d = compare_images(a, b);
  EXPECT_EQ(d.nonfinite, 1u);
  EXPECT_TRUE(std::isnan(d.rmse));
}

TEST(ErrorImage, RampColours) {
  EXPECT_EQ(error_ramp(0.0f), Rgb(1.0f));
  EXPECT_EQ(error_ramp(-1.0f), Rgb(0, 0, 1));
  EXPECT_EQ(error_ramp(1.0f), Rgb(1, 0, 0));
  EXPECT_EQ(error_ramp(5.0f), Rgb(1, 0, 0));
  Image b(3, 1, Rgb(1.0f)), a = b;
  a.at(0, 0) = Rgb(0.0f);  // too dark: e = -1 / 1.01 -> nearly blue
  a.at(2, 0) = Rgb(3.0f);  // too bright: e = 2 / 1.01 -> clamped red
  Image e = error_image(a, b);
  EXPECT_NEAR(e.at(0, 0).b, 1.0f, 1e-6f);
  EXPECT_NEAR(e.at(0, 0).r, 0.0099f, 1e-3f);
  EXPECT_EQ(e.at(1, 0), Rgb(1.0f));
  EXPECT_EQ(e.at(2, 0), Rgb(1, 0, 0));
  a.at(1, 0).r = std::numeric_limits<float>::infinity();
  EXPECT_EQ(error_image(a, b).at(1, 0), Rgb(0, 1, 0));
}

}  // namespace
}  // namespace metrolux
