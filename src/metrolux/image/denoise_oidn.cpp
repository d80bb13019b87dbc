// The "oidn" denoiser (image/denoise.h): Intel Open Image Denoise's RT filter, compiled only where
// CMake found the library (METROLUX_HAVE_OIDN); elsewhere make_oidn_denoiser returns nullptr.
#include "metrolux/image/denoise.h"

#include "metrolux/util/error.h"
#include "metrolux/util/timer.h"

#ifdef METROLUX_HAVE_OIDN
#include <OpenImageDenoise/oidn.hpp>
#endif

namespace metrolux {

std::unique_ptr<Denoiser> make_oidn_denoiser();

#ifdef METROLUX_HAVE_OIDN
namespace {

class OidnDenoiser final : public Denoiser {
 public:
  std::string name() const override { return "oidn"; }
  DenoiseResult denoise(const DenoiseInput& in) const override {
    const auto start = SteadyClock::now();
    if (!in.color) fail("denoise: no image given");
    const Image& color = *in.color;
    for (const Image* g : {in.albedo, in.normal})
      if (g && (g->width != color.width || g->height != color.height))
        fail("denoise: a guide is {}x{}, the image {}x{}", g->width, g->height, color.width, color.height);
    DenoiseResult result;
    result.method = name();
    result.image = Image(color.width, color.height);
    oidn::DeviceRef device = oidn::newDevice();
    device.commit();
    oidn::FilterRef filter = device.newFilter("RT");
    const auto w = static_cast<size_t>(color.width), h = static_cast<size_t>(color.height);
    filter.setImage("color", const_cast<Rgb*>(color.pixels.data()), oidn::Format::Float3, w, h);
    // OIDN takes the normal only together with the albedo.
    if (in.albedo) {
      filter.setImage("albedo", const_cast<Rgb*>(in.albedo->pixels.data()), oidn::Format::Float3, w, h);
      result.guides.push_back("albedo");
      if (in.normal) {
        filter.setImage("normal", const_cast<Rgb*>(in.normal->pixels.data()), oidn::Format::Float3, w, h);
        result.guides.push_back("normal");
      }
    }
    filter.setImage("output", result.image.pixels.data(), oidn::Format::Float3, w, h);
    filter.set("hdr", true);
    filter.commit();
    filter.execute();
    const char* message = nullptr;
    if (device.getError(message) != oidn::Error::None)
      fail("denoise: Open Image Denoise failed: {}", message ? message : "unknown error");
    result.seconds = seconds_since(start);
    return result;
  }
};

}  // namespace

std::unique_ptr<Denoiser> make_oidn_denoiser() { return std::make_unique<OidnDenoiser>(); }
#else
std::unique_ptr<Denoiser> make_oidn_denoiser() { return nullptr; }
#endif

}  // namespace metrolux
