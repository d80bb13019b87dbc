#include "temp_dir.h"

#include "metrolux/image/formats.h"
#include "metrolux/image/image.h"
#include "metrolux/util/error.h"
#include "metrolux/util/rng.h"

#include <gtest/gtest.h>
#include <png.h>

#include <bit>
#include <cstring>
#include <fstream>
#include <limits>

namespace metrolux {
namespace {

using ImageIo = test::TempDirTest;

// Float values that stress a lossless round trip: random bits of all magnitudes (finite), plus
// specials. Position-dependent so that flipped or transposed rows are caught.
Image test_pattern(int w, int h, uint64_t seed) {
  Image image(w, h);
  Rng rng(seed);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      Rgb& p = image.at(x, y);
      for (int c = 0; c < 3; ++c) {
        float v;
        do v = std::bit_cast<float>(rng.next_u32());
        while (!std::isfinite(v));
        p[c] = v;
      }
    }
  image.at(0, 0) = Rgb(0.0f, -0.0f, 1.0f);
  image.at(w - 1, 0) = Rgb(std::numeric_limits<float>::denorm_min(), 65504.0f, 1e-30f);
  image.at(0, h - 1) = Rgb(3.0e38f, 0.1f, 1.0f / 3.0f);
  return image;
}

void expect_bit_exact(const Image& a, const Image& b) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  for (size_t i = 0; i < a.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c)
      ASSERT_EQ(std::bit_cast<uint32_t>(a.pixels[i][c]), std::bit_cast<uint32_t>(b.pixels[i][c]))
          << "pixel " << i % a.width << "," << i / a.width << " channel " << c;
}

TEST_F(ImageIo, ExrRoundTripIsBitExact) {
  for (auto [w, h] : {std::pair{1, 1}, {7, 3}, {3, 7}, {64, 64}, {33, 17}}) {
    Image image = test_pattern(w, h, uint64_t(w * 100 + h));
    write_image(image, path("a.exr"));
    expect_bit_exact(image, read_image(path("a.exr")));
  }
}

TEST_F(ImageIo, PfmRoundTripIsBitExact) {
  for (auto [w, h] : {std::pair{1, 1}, {7, 3}, {3, 7}, {64, 64}, {33, 17}}) {
    Image image = test_pattern(w, h, uint64_t(w * 100 + h));
    image.at(1 % w, h / 2) = Rgb(std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), -2);
    write_image(image, path("a.pfm"));
    expect_bit_exact(image, read_image(path("a.pfm")));
  }
}

TEST_F(ImageIo, PfmLayoutFollowsTheSpec) {
  // 2x2 image; PFM stores the bottom row first, little-endian with a negative scale.
  Image image(2, 2);
  image.at(0, 0) = Rgb(1, 2, 3);  // top-left
  image.at(1, 0) = Rgb(4, 5, 6);
  image.at(0, 1) = Rgb(7, 8, 9);  // bottom-left: first in the file
  image.at(1, 1) = Rgb(10, 11, 12);
  write_image(image, path("b.pfm"));
  std::ifstream in(path("b.pfm"), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string header = "PF\n2 2\n-1.0\n";
  ASSERT_EQ(bytes.size(), header.size() + 12 * 4);
  EXPECT_EQ(bytes.substr(0, header.size()), header);
  float data[12];
  std::memcpy(data, bytes.data() + header.size(), sizeof data);  // host is little-endian (x86)
  const float expected[12] = {7, 8, 9, 10, 11, 12, 1, 2, 3, 4, 5, 6};
  for (int i = 0; i < 12; ++i) EXPECT_EQ(data[i], expected[i]) << i;
}

void write_bytes(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

TEST_F(ImageIo, ReadsGreyAndBigEndianPfm) {
  // "Pf" grey, positive scale = big-endian, 2x1: values 1.0 (3f800000) and -2.0 (c0000000).
  write_bytes(path("g.pfm"), std::string("Pf\n2 1\n1.0\n") + std::string("\x3f\x80\x00\x00\xc0\x00\x00\x00", 8));
  Image image = read_image(path("g.pfm"));
  ASSERT_EQ(image.width, 2);
  ASSERT_EQ(image.height, 1);
  EXPECT_EQ(image.at(0, 0), Rgb(1.0f));
  EXPECT_EQ(image.at(1, 0), Rgb(-2.0f));
}

// Returns the message of the metrolux::Error `f` throws (fails the test if it does not throw).
template <typename F>
std::string error_of(F f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no metrolux::Error thrown";
  return "";
}

TEST_F(ImageIo, ErrorsNameThePath) {
  Image image(2, 2);
  std::string p = path("x.bmp");
  EXPECT_NE(error_of([&] { write_image(image, p); }).find(p), std::string::npos);
  EXPECT_NE(error_of([&] { write_image(image, p); }).find("unknown extension"), std::string::npos);
  EXPECT_NE(error_of([&] { read_image(path("x.png")); }).find("x.png"), std::string::npos);
  EXPECT_NE(error_of([&] { read_image(path("noext")); }).find("noext"), std::string::npos);
  for (const char* name : {"missing.pfm", "missing.exr"}) {
    std::string m = error_of([&] { read_image(path(name)); });
    EXPECT_NE(m.find(path(name)), std::string::npos) << m;
  }
  std::string bad_dir = path("no/such/dir/out");
  for (const char* ext : {".pfm", ".exr", ".png"}) {
    std::string m = error_of([&] { write_image(image, bad_dir + ext); });
    EXPECT_NE(m.find(bad_dir + ext), std::string::npos) << m;
  }
  EXPECT_NE(error_of([&] { write_image(Image{}, path("empty.pfm")); }).find("empty.pfm"), std::string::npos);
}

TEST_F(ImageIo, MalformedPfmIsRejected) {
  struct Case {
    const char* name;
    std::string bytes;
    const char* expect;
  };
  const std::string full_row(2 * 3 * 4, '\0');
  const Case cases[] = {
      {"magic.pfm", "P6\n2 1\n-1.0\n" + full_row, "malformed"},
      {"width.pfm", "PF\nx 1\n-1.0\n" + full_row, "width"},
      {"negative.pfm", "PF\n-2 1\n-1.0\n" + full_row, "width"},
      {"zero.pfm", "PF\n0 1\n-1.0\n", "size"},
      {"scale.pfm", "PF\n2 1\nabc\n" + full_row, "scale"},
      {"zeroscale.pfm", "PF\n2 1\n0\n" + full_row, "scale"},
      {"header_only.pfm", "PF\n2 1", "scale"},
      {"empty.pfm", "", "malformed"},
      {"truncated.pfm", "PF\n2 1\n-1.0\n" + full_row.substr(0, 20), "truncated"},
      {"huge.pfm", "PF\n100000 100000\n-1.0\n", "size"},
  };
  for (const Case& c : cases) {
    write_bytes(path(c.name), c.bytes);
    std::string m = error_of([&] { read_image(path(c.name)); });
    EXPECT_NE(m.find(path(c.name)), std::string::npos) << m;
    EXPECT_NE(m.find(c.expect), std::string::npos) << c.name << ": " << m;
  }
  write_bytes(path("ok.pfm"), "PF\n2 1\n-1.0\n" + full_row);
  EXPECT_NO_THROW(read_image(path("ok.pfm")));
}

TEST_F(ImageIo, CorruptExrIsRejected) {
  write_bytes(path("bad.exr"), "this is not an EXR file at all, just text");
  std::string m = error_of([&] { read_image(path("bad.exr")); });
  EXPECT_NE(m.find(path("bad.exr")), std::string::npos) << m;
}

// Reads an 8-bit RGB PNG with libpng's simplified API.
std::vector<uint8_t> read_png_rgb8(const std::string& path, int& w, int& h) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) {
    ADD_FAILURE() << png.message;
    return {};
  }
  png.format = PNG_FORMAT_RGB;
  std::vector<uint8_t> bytes(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, bytes.data(), 0, nullptr)) ADD_FAILURE() << png.message;
  w = static_cast<int>(png.width);
  h = static_cast<int>(png.height);
  return bytes;
}

TEST_F(ImageIo, PngStoresSrgbValues) {
  // Reference values of the sRGB transfer (IEC 61966-2-1): 0.5 linear -> 0.7354 -> 187.5 -> 188;
  // 0.214 linear -> 0.49996 -> 127.49 -> 127; 0.002 (linear segment) -> 12.92 * 0.002 * 255 =
  // 6.59 -> 7.
  Image image(3, 2);
  image.at(0, 0) = Rgb(0.0f, 1.0f, 0.5f);
  image.at(1, 0) = Rgb(0.214f, 0.002f, 2.0f);  // 2.0 clamps to 255
  image.at(2, 0) = Rgb(std::numeric_limits<float>::quiet_NaN(), -1.0f, std::numeric_limits<float>::infinity());
  image.at(0, 1) = Rgb(0.25f, 0.125f, 0.0f);  // with exposure +1 below: 0.5, 0.25
  write_image(image, path("a.png"));
  int w = 0, h = 0;
  auto px = read_png_rgb8(path("a.png"), w, h);
  ASSERT_EQ(w, 3);
  ASSERT_EQ(h, 2);
  const uint8_t expected_row0[9] = {0, 255, 188, 127, 7, 255, 0, 0, 255};
  for (int i = 0; i < 9; ++i) EXPECT_EQ(px[i], expected_row0[i]) << i;
  EXPECT_EQ(px[9], 137);  // 0.25 -> 0.5371 -> 136.96

  write_image(image, path("b.png"), PngOptions{1.0f, false});
  px = read_png_rgb8(path("b.png"), w, h);
  EXPECT_EQ(px[9], 188);   // 0.25 * 2
  EXPECT_EQ(px[10], 137);  // 0.125 * 2
}

TEST_F(ImageIo, PngTonemapIsReinhardOnLuminance) {
  // Grey 1.0 has luminance 1 -> 1 / (1 + 1) = 0.5 -> 188; grey 3 -> 0.75 -> 224.6 -> 225
  // (1.055 * 0.75^(1/2.4) - 0.055 = 0.8808).
  Image image(2, 1);
  image.at(0, 0) = Rgb(1.0f);
  image.at(1, 0) = Rgb(3.0f);
  write_image(image, path("t.png"), PngOptions{0.0f, true});
  int w = 0, h = 0;
  auto px = read_png_rgb8(path("t.png"), w, h);
  ASSERT_EQ(px.size(), 6u);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(px[c], 188);
    EXPECT_EQ(px[3 + c], 225);
  }
}

TEST(Srgb, EncodeIsMonotoneAndHitsTheEnds) {
  EXPECT_EQ(encode_srgb8(0.0f), 0);
  EXPECT_EQ(encode_srgb8(1.0f), 255);
  int previous = 0;
  for (int i = 0; i <= 1000; ++i) {
    int v = encode_srgb8(float(i) / 1000.0f);
    EXPECT_GE(v, previous);
    previous = v;
  }
}

}  // namespace
}  // namespace metrolux
