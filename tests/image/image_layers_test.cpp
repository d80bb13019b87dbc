// PNG read back (sRGB -> linear), EXR header metadata and multi-layer EXRs (read back by
// OpenEXR itself), and the sidecar files that carry layers for .pfm and .png.
#include "temp_dir.h"

#include "metrolux/image/formats.h"
#include "metrolux/image/image.h"
#include "metrolux/util/error.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace metrolux {
namespace {

using ImageLayers = test::TempDirTest;

Image ramp(int w, int h, float scale) {
  Image im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) im.at(x, y) = Rgb{scale * x / (w - 1), scale * y / (h - 1), scale * 0.25f};
  return im;
}

// The sRGB curve written out independently of the code under test.
float decode_srgb(uint8_t v) {
  const float c = v / 255.0f;
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

// A PNG written by write_png reads back as the linear value of its 8-bit sRGB code.
TEST_F(ImageLayers, PngReadsBackLinear) {
  const Image image = ramp(17, 9, 1.0f);
  write_image(image, path("a.png"));
  const Image back = read_image(path("a.png"));
  ASSERT_EQ(back.width, 17);
  ASSERT_EQ(back.height, 9);
  for (size_t i = 0; i < image.pixels.size(); ++i)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(back.pixels[i][k], decode_srgb(encode_srgb8(image.pixels[i][k])), 1e-6f) << i;
  // Mid grey 0.5 (sRGB code 188) is linear 0.5 within a code step, not 0.73.
  EXPECT_NEAR(back.at(8, 0).r, 0.5f, 0.01f);
}

TEST_F(ImageLayers, ExrCarriesMetadataAndLayers) {
  const Image image = ramp(6, 4, 2.0f), albedo = ramp(6, 4, 0.5f), normal = ramp(6, 4, -1.0f);
  const ImageMetadata meta = {{"seed", "7"}, {"method", "metropolis"}, {"commandLine", "metrolux render x"}};
  write_image(image, path("m.exr"), {}, meta, {{"albedo", albedo}, {"normal", normal}});
  Imf::InputFile file(path("m.exr").c_str());
  for (const auto& [name, value] : meta) {
    const auto* attribute = file.header().findTypedAttribute<Imf::StringAttribute>(name);
    ASSERT_NE(attribute, nullptr) << name;
    EXPECT_EQ(attribute->value(), value);
  }
  for (const char* channel : {"R", "G", "B", "albedo.R", "albedo.G", "albedo.B", "normal.R", "normal.G", "normal.B"})
    EXPECT_NE(file.header().channels().findChannel(channel), nullptr) << channel;
  // The albedo layer's pixels, read by OpenEXR, are the albedo image's.
  std::vector<float> green(6 * 4);
  Imf::FrameBuffer fb;
  fb.insert("albedo.G",
            Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(green.data()), sizeof(float), 6 * sizeof(float)));
  file.setFrameBuffer(fb);
  file.readPixels(0, 3);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 6; ++x) EXPECT_EQ(green[y * 6 + x], albedo.at(x, y).g);
  // The main image is unchanged by the layers.
  const Image back = read_image(path("m.exr"));
  EXPECT_EQ(back.at(5, 3).r, image.at(5, 3).r);
}

TEST_F(ImageLayers, PfmAndPngLayersAreSidecars) {
  const Image image = ramp(4, 4, 1.0f), albedo = ramp(4, 4, 0.5f);
  write_image(image, path("o.pfm"), {}, {}, {{"albedo", albedo}});
  EXPECT_EQ(layer_path(path("o.pfm"), "albedo"), path("o.albedo.pfm"));
  ASSERT_TRUE(std::filesystem::exists(path("o.albedo.pfm")));
  EXPECT_EQ(read_image(path("o.albedo.pfm")).at(3, 3).r, albedo.at(3, 3).r);
  EXPECT_THROW(write_image(image, path("bad.exr"), {}, {}, {{"albedo", ramp(3, 4, 1.0f)}}), Error);
  EXPECT_THROW(write_image(image, path("bad.exr"), {}, {}, {{"al.bedo", albedo}}), Error);
}

}  // namespace
}  // namespace metrolux
