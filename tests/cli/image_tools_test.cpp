// Image tooling end to end: `render --aov` layers and EXR metadata (read back by OpenEXR),
// `convert` between EXR / PFM / PNG, `compare` reading PNG as sRGB.
#include "run_cli.h"

#include "metrolux/image/formats.h"
#include "metrolux/image/image.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

namespace metrolux {
namespace {

using test::run_metrolux;

// One layer (prefix "" for the main image) of an EXR, read by OpenEXR.
Image read_layer(const std::string& path, const std::string& prefix) {
  Imf::InputFile file(path.c_str());
  const auto dw = file.header().dataWindow();
  Image im(dw.max.x - dw.min.x + 1, dw.max.y - dw.min.y + 1);
  char* base = reinterpret_cast<char*>(im.pixels.data());
  Imf::FrameBuffer fb;
  const size_t xs = sizeof(Rgb), ys = sizeof(Rgb) * static_cast<size_t>(im.width);
  fb.insert(prefix + "R", Imf::Slice(Imf::FLOAT, base + offsetof(Rgb, r), xs, ys));
  fb.insert(prefix + "G", Imf::Slice(Imf::FLOAT, base + offsetof(Rgb, g), xs, ys));
  fb.insert(prefix + "B", Imf::Slice(Imf::FLOAT, base + offsetof(Rgb, b), xs, ys));
  file.setFrameBuffer(fb);
  file.readPixels(dw.min.y, dw.max.y);
  return im;
}

TEST(CliImageTools, AovLayersAndMetadata) {
  auto dir = test::temp_dir_for_test();
  const std::string exr = (dir / "aov.exr").string();
  auto r = run_metrolux({"render", "cornell", "--rays", "30000", "--seed", "9", "--spp", "4", "--width", "20",
                         "--height", "20", "--aov", "albedo,normal,direct,indirect", "-o", exr, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  {
    Imf::InputFile file(exr.c_str());
    for (const char* layer : {"albedo", "normal", "direct", "indirect"})
      for (const char* c : {".R", ".G", ".B"})
        EXPECT_NE(file.header().channels().findChannel(std::string(layer) + c), nullptr) << layer << c;
    auto attribute = [&](const char* name) {
      const auto* a = file.header().findTypedAttribute<Imf::StringAttribute>(name);
      return a ? a->value() : std::string("(missing)");
    };
    EXPECT_EQ(attribute("metrolux_seed"), "9");
    EXPECT_EQ(attribute("metrolux_method"), "metropolis");
    EXPECT_EQ(attribute("metrolux_spp"), "4");
    EXPECT_EQ(attribute("metrolux_rays"), "30000");
    EXPECT_EQ(attribute("software").rfind("metrolux ", 0), 0u);
    EXPECT_NE(attribute("commandLine").find("--aov albedo,normal,direct,indirect"), std::string::npos);
    EXPECT_NE(attribute("metrolux_seconds"), "(missing)");
  }
  const Image beauty = read_layer(exr, ""), albedo = read_layer(exr, "albedo."), normal = read_layer(exr, "normal.");
  const Image direct = read_layer(exr, "direct."), indirect = read_layer(exr, "indirect.");
  double indirect_sum = 0;
  for (size_t i = 0; i < beauty.pixels.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(direct.pixels[i][k] + indirect.pixels[i][k], beauty.pixels[i][k], 1e-5f * (1 + beauty.pixels[i][k]));
      EXPECT_GE(albedo.pixels[i][k], 0.0f);
      EXPECT_LE(albedo.pixels[i][k], 1.0f);
      indirect_sum += indirect.pixels[i][k];
    }
    const Vec3 n{normal.pixels[i].r, normal.pixels[i].g, normal.pixels[i].b};
    EXPECT_LE(length(n), 1.0f + 1e-5f);  // a mean of unit normals
  }
  EXPECT_GT(indirect_sum, 0.0);  // the Cornell box has interreflection
  // The centre pixel sees the back wall, whose normal (on the side seen) points to the camera.
  auto info = run_metrolux({"info", "cornell", "--json"});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const auto cam = nlohmann::json::parse(info.out)["camera"];
  const Vec3 view{cam["target"][0].get<float>() - cam["eye"][0].get<float>(),
                  cam["target"][1].get<float>() - cam["eye"][1].get<float>(),
                  cam["target"][2].get<float>() - cam["eye"][2].get<float>()};
  const Vec3 centre{normal.at(10, 10).r, normal.at(10, 10).g, normal.at(10, 10).b};
  EXPECT_LT(dot(normalize(view), centre), -0.95f);
  auto bad = run_metrolux({"render", "--aov", "noisy", "-o", exr});  // only with --denoise
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("noisy"), std::string::npos);
  bad = run_metrolux({"render", "--method", "path", "--aov", "direct", "-o", exr});
  EXPECT_EQ(bad.exit_code, 2);
}

TEST(CliImageTools, DenoiseWritesTheFilteredAndTheNoisyImageAndSaysWhatItDid) {
  auto dir = test::temp_dir_for_test();
  auto render = [&](const std::string& name, const std::string& threads) {
    const std::string exr = (dir / name).string();
    auto r = run_metrolux({"render",
                           "cornell",
                           "--rays",
                           "30000",
                           "--spp",
                           "4",
                           "--width",
                           "48",
                           "--height",
                           "48",
                           "--denoise",
                           "--aov",
                           "noisy,variance,depth",
                           "--threads",
                           threads,
                           "-o",
                           exr,
                           "--stats",
                           exr + ".json",
                           "-q"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return exr;
  };
  const std::string one = render("one.exr", "1"), two = render("two.exr", "2");
  const Image denoised = read_layer(one, ""), noisy = read_layer(one, "noisy."),
              variance = read_layer(one, "variance.");
  EXPECT_EQ(denoised.pixels, read_layer(two, "").pixels);  // the thread count changes nothing
  double d = 0, n = 0, rough_d = 0, rough_n = 0;
  for (size_t i = 0; i < denoised.pixels.size(); ++i) {
    d += luminance(denoised.pixels[i]);
    n += luminance(noisy.pixels[i]);
    EXPECT_GE(variance.pixels[i].g, 0.0f);
  }
  // The filter keeps the light (the mean) and removes grain (pixel-to-pixel differences, in the
  // lower half: the floor and the blocks, away from the lamp, whose pixels are kept as they are).
  for (int y = denoised.height / 2; y < denoised.height; ++y)
    for (int x = 1; x < denoised.width; ++x) {
      rough_d += std::abs(luminance(denoised.at(x, y)) - luminance(denoised.at(x - 1, y)));
      rough_n += std::abs(luminance(noisy.at(x, y)) - luminance(noisy.at(x - 1, y)));
    }
  EXPECT_NEAR(d / n, 1.0, 0.03);
  EXPECT_LT(rough_d, 0.8 * rough_n);  // 0.69 measured (48x48: the blocks' edges are much of it)
  std::ifstream in(one + ".json");
  const auto stats = nlohmann::json::parse(in)["denoise"];
  EXPECT_EQ(stats["method"], "atrous");
  EXPECT_GT(stats["noise_before"].get<double>(), 2 * stats["noise_after"].get<double>());
  EXPECT_GT(stats["noise_after"].get<double>(), 0.0);
  // Without --denoise the stats say null; an unknown or absent denoiser is refused by name.
  auto plain = run_metrolux({"render", "cornell", "--rays", "30000", "--spp", "1", "--width", "8", "--height", "8",
                             "-o", (dir / "plain.exr").string(), "--stats", (dir / "plain.json").string(), "-q"});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  std::ifstream plain_in(dir / "plain.json");
  EXPECT_TRUE(nlohmann::json::parse(plain_in)["denoise"].is_null());
  auto bad = run_metrolux({"render", "--denoise", "--denoiser", "bilateral", "-o", (dir / "x.exr").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bilateral"), std::string::npos);
}

TEST(CliImageTools, ConvertAndComparePng) {
  auto dir = test::temp_dir_for_test();
  Image image(8, 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) image.at(x, y) = Rgb{x / 8.0f, y / 4.0f, 0.25f};
  const std::string exr = (dir / "a.exr").string(), png = (dir / "a.png").string(), pfm = (dir / "a.pfm").string();
  write_image(image, exr);
  auto r = run_metrolux({"convert", exr, png, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The PNG holds the sRGB codes of the linear values; converted back it decodes to linear.
  r = run_metrolux({"convert", png, pfm, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image back = read_image(pfm);
  for (size_t i = 0; i < image.pixels.size(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(back.pixels[i][k], decode_srgb8(encode_srgb8(image.pixels[i][k])));
  // --exposure 1 doubles an EXR's values; --tonemap is for PNG only.
  const std::string brighter = (dir / "b.exr").string();
  ASSERT_EQ(run_metrolux({"convert", exr, brighter, "--exposure", "1", "-q"}).exit_code, 0);
  EXPECT_FLOAT_EQ(read_image(brighter).at(3, 2).r, 2 * image.at(3, 2).r);
  EXPECT_EQ(run_metrolux({"convert", exr, brighter, "--tonemap"}).exit_code, 2);
  EXPECT_EQ(run_metrolux({"convert", exr, (dir / "x.bmp").string()}).exit_code, 2);
  // compare reads the PNG as linear: against the EXR the error is only the 8-bit quantisation.
  r = run_metrolux({"compare", png, exr, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_LT(j["mae"].get<double>(), 0.004);
  EXPECT_NEAR(j["mean_test"][0].get<double>(), j["mean_reference"][0].get<double>(), 0.004);
}

}  // namespace
}  // namespace metrolux
