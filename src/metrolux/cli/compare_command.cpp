// `metrolux compare TEST REFERENCE [--rect x,y,w,h] [--error-image OUT.png] [--json]`.
#include "metrolux/cli/common.h"
#include "metrolux/image/compare.h"
#include "metrolux/image/image.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <memory>

namespace metrolux::cli {
namespace {

struct CompareArgs {
  std::string test, reference, error_image;
  std::vector<int> rect;  // x,y,w,h or empty
  bool json = false;
};

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
nlohmann::json rgb_json(Rgb c) { return nlohmann::json::array({number(c.r), number(c.g), number(c.b)}); }

int run_compare(const CompareArgs& a) {
  std::optional<PixelRect> region;
  if (!a.rect.empty()) {
    const std::vector<int>& v = a.rect;
    if (v[2] <= 0 || v[3] <= 0) usage_fail("--rect: width and height must be positive (got {}x{})", v[2], v[3]);
    region = PixelRect{v[0], v[1], v[2], v[3]};
  }
  if (!a.error_image.empty()) {
    std::string ext = lower_extension(a.error_image);
    if (ext != ".png" && ext != ".exr" && ext != ".pfm")
      usage_fail("--error-image {}: unknown image extension '{}' (expected .png, .exr or .pfm)", a.error_image, ext);
    require_writable_path(a.error_image, "--error-image");
    refuse_input_as_output(a.error_image, "--error-image", {a.test, a.reference});
  }
  const Image test = read_image(a.test);
  const Image reference = read_image(a.reference);
  const ImageDiff d = compare_images(test, reference, region);
  if (!a.error_image.empty()) write_image(error_image(test, reference), a.error_image);
  if (a.json) {
    nlohmann::json j = {{"test", a.test},
                        {"reference", a.reference},
                        {"width", test.width},
                        {"height", test.height},
                        {"rect", region ? nlohmann::json::array({region->x0, region->y0, region->width, region->height})
                                        : nlohmann::json()},
                        {"pixels", d.pixels},
                        {"rmse", number(d.rmse)},
                        {"rel_mse", number(d.rel_mse)},
                        {"mae", number(d.mae)},
                        {"mean_test", rgb_json(d.mean_a)},
                        {"mean_reference", rgb_json(d.mean_b)},
                        {"nonfinite", d.nonfinite}};
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("test       %s\nreference  %s (%dx%d", a.test.c_str(), a.reference.c_str(), test.width, test.height);
    if (region) std::printf(", rect %d,%d %dx%d", region->x0, region->y0, region->width, region->height);
    std::printf(", %zu pixels)\n", d.pixels);
    std::printf("RMSE       %.6g\nrelMSE     %.6g\nMAE        %.6g\n", d.rmse, d.rel_mse, d.mae);
    std::printf("mean test  %.6g %.6g %.6g\nmean ref   %.6g %.6g %.6g\n", d.mean_a.r, d.mean_a.g, d.mean_a.b,
                d.mean_b.r, d.mean_b.g, d.mean_b.b);
    if (d.nonfinite) std::printf("non-finite %zu pixels of the test image\n", d.nonfinite);
  }
  return 0;
}

}  // namespace

Command add_compare_command(CLI::App& app) {
  auto args = std::make_shared<CompareArgs>();
  CLI::App* sub = app.add_subcommand("compare", "Compare a test image against a reference (RMSE, relMSE, MAE, means)");
  sub->add_option("test", args->test, "Test image (.exr, .pfm or .png; PNG is decoded from sRGB to linear)")
      ->required();
  sub->add_option("reference", args->reference, "Reference image (.exr, .pfm or .png), same size")->required();
  sub->add_option("--rect", args->rect, "Compare only the rectangle x,y,w,h (pixels, (0,0) top-left)")
      ->delimiter(',')
      ->expected(4)
      ->type_name("X,Y,W,H");
  sub->add_option("--error-image", args->error_image,
                  "Write a false-colour relative error map (blue: test too dark, red: too bright)");
  sub->add_flag("--json", args->json, "Print JSON instead of text");
  return {sub, [args] { return run_compare(*args); }};
}

}  // namespace metrolux::cli
