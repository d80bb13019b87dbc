// `metrolux convert IN OUT [--exposure S] [--tonemap]`: image format conversion (like pbrt's
// `imgtool convert`): EXR / PFM / PNG in, EXR / PFM / PNG out by extension. PNG input is decoded
// from sRGB to linear. Exposure (stops) and the Reinhard tone map are applied to the PNG output
// exactly as `render` applies them (image/formats.h apply_exposure_tonemap); for EXR and PFM
// outputs the exposure scales the linear values and --tonemap is refused (it is a display step).
#include "metrolux/cli/common.h"
#include "metrolux/image/image.h"
#include "metrolux/util/log.h"

#include <cmath>
#include <memory>

namespace metrolux::cli {
namespace {

struct ConvertArgs {
  std::string input, output;
  float exposure = 0;
  bool tonemap = false, quiet = false;
};

int run_convert(const ConvertArgs& a) {
  if (a.quiet) log::set_level(log::Level::quiet);
  const std::string out_ext = lower_extension(a.output);
  if (out_ext != ".exr" && out_ext != ".pfm" && out_ext != ".png")
    usage_fail("{}: unknown output image extension '{}' (expected .exr, .pfm or .png)", a.output, out_ext);
  const std::string in_ext = lower_extension(a.input);
  if (in_ext != ".exr" && in_ext != ".pfm" && in_ext != ".png")
    usage_fail("{}: unknown input image extension '{}' (expected .exr, .pfm or .png)", a.input, in_ext);
  if (!std::isfinite(a.exposure) || std::abs(a.exposure) > 64)
    usage_fail("--exposure must be a number of stops in [-64, 64] (got {})", a.exposure);
  if (a.tonemap && out_ext != ".png")
    usage_fail("--tonemap is a display transform: only for a .png output (got {})", a.output);
  require_writable_path(a.output, "OUT");
  refuse_input_as_output(a.output, "OUT", {a.input});
  Image image = read_image(a.input);
  PngOptions png;
  png.exposure = a.exposure;
  png.tonemap = a.tonemap;
  if (out_ext != ".png" && a.exposure != 0) {
    const float scale = std::exp2(a.exposure);
    for (Rgb& p : image.pixels) p *= scale;
  }
  write_image(image, a.output, png);
  log::info("wrote {} ({}x{}) from {}", a.output, image.width, image.height, a.input);
  return 0;
}

}  // namespace

Command add_convert_command(CLI::App& app) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* sub = app.add_subcommand(
      "convert", "Convert an image between EXR, PFM and PNG (PNG in: sRGB decoded to linear; PNG out: sRGB)");
  sub->add_option("input", args->input, "Input image (.exr, .pfm or .png)")->required();
  sub->add_option("output", args->output, "Output image (.exr, .pfm or .png), format by extension")->required();
  sub->add_option("--exposure", args->exposure, "Exposure in stops: values times 2^S")->capture_default_str();
  sub->add_flag("--tonemap", args->tonemap, "Reinhard tone mapping on luminance (PNG output only)");
  sub->add_flag("-q,--quiet", args->quiet, "No log output (errors only)");
  return {sub, [args] { return run_convert(*args); }};
}

}  // namespace metrolux::cli
