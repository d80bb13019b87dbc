#pragma once
// Denoisers of a rendered image (`metrolux render --denoise`, docs/DESIGN.md §8.7): a filter that
// takes the noisy beauty image, its per-pixel variance and the first-hit guides (albedo, normal,
// depth: render/aov.h) and returns a smoother estimate that keeps the edges the guides show.
//
// One interface, Denoiser, with two implementations behind make_denoiser:
//   "atrous"  (always built) an edge-avoiding à-trous wavelet filter, in the manner of Dammertz
//             et al. 2010 and SVGF (Schied et al. 2017): the image is divided by the albedo (so
//             texture and colour edges are kept exactly and only the illumination is filtered),
//             then `iterations` passes of a 5x5 B3-spline kernel with holes (step 1, 2, 4, ...),
//             each tap weighted by the guides' similarity, w = h(offset) * exp(-E), with
//               E = sigma_normal * -ln(n_p . n_q)                                (normals)
//                 + |z_p - z_q| / (sigma_depth * |grad z_p| * |offset| + 1e-3 z_p) (depth)
//                 + |a_p - a_q|^2 / sigma_albedo^2                                (albedo)
//                 + |L_p - L_q| / (sigma_luminance * sd(L_p))                     (luminance)
//             (a pixel whose camera ray missed and one that hit never mix; a pixel that sees an
//             emitter is kept as it is and mixes with none), and the result multiplied by the
//             albedo again. sd comes from the per-pixel variance (render/film.h
//             variance_of_mean), first averaged over the 5x5 neighbours the guides call the same
//             surface (a pixel's own has one degree of freedom); a pixel whose variance is 0
//             (fewer than 2 samples) takes its 3x3 neighbours' spread instead.
//             With the stream half-difference (DenoiseInput::stream_difference, cross_streams):
//             the film's two stream means m0 = mean + d and m1 = mean - d are each filtered with
//             the other's luminance weights (cross-filtering, Rousselle et al. 2012), so each
//             filter is linear in the stream it filters; the image is their mean and the
//             variance their half-difference squared (honest: the correlation the filter
//             introduces included), which also sets the next pass's luminance weights. Without
//             it: the mean alone, the next pass's sd from the propagated sum w^2 Var / (sum w)^2
//             (which ignores that correlation, so is no output variance: none is returned).
//             Deterministic (a function of the inputs only, for any thread count).
//   "oidn"    Intel Open Image Denoise's "RT" filter (hdr, with albedo and normal), only where
//             the build found the library (CMake find_package(OpenImageDenoise); it is not in
//             Debian 12): available_denoisers() says whether it is there.
//
// The filter is biased (it trades variance for a blur where the guides cannot tell surfaces
// apart, e.g. a shadow edge across one flat wall, which only the luminance weight keeps); the
// undenoised image is the unbiased estimate (`--aov noisy` writes it beside the denoised one).
#include "metrolux/image/image.h"

#include <memory>
#include <string>
#include <vector>

namespace metrolux {

// The inputs of a denoiser; every image given has the size of `color`. Guides may be absent
// (nullptr): the filter then does without that edge-stopping term.
struct DenoiseInput {
  const Image* color = nullptr;     // the noisy linear image (required)
  const Image* variance = nullptr;  // per pixel and channel the variance of color's estimate;
                                    // absent: estimated from the image itself (the spread of
                                    // each pixel's 3x3 neighbours)
  // Optional: the film's signed stream half-difference (render/film.h stream_difference, whose
  // square is the variance). With it the filter applies its weights to it too, and the result's
  // variance is honest (the correlation the filter introduces between pixels included).
  const Image* stream_difference = nullptr;
  const Image* albedo = nullptr;  // first-hit reflectance in [0, 1]; 0 where the ray missed
  const Image* normal = nullptr;  // first-hit unit normal; 0 where the ray missed
  const Image* depth = nullptr;   // first-hit distance in its r channel; 0 where the ray missed
  // First-hit emitted radiance (render/aov.h emission): a pixel where it is > 0 (a lamp seen
  // directly, or its rim) is left as it is and lends nothing to its neighbours. Its value is
  // noise-free and often most of the image's light: filtered, it would leak into the ceiling
  // around it (3-7% of the light of the Cornell box's lamp moved, measured).
  const Image* emission = nullptr;
};

struct DenoiseOptions {
  int iterations = 5;            // à-trous passes: the kernel reaches 2^(iterations+1) pixels
  float sigma_luminance = 4.0f;  // in standard deviations of the pixel's luminance
  float sigma_normal = 128.0f;   // exponent of the normals' cosine
  float sigma_depth = 1.0f;      // in units of the depth's gradient times the tap's offset
  float sigma_albedo = 0.1f;     // albedo difference (per channel, Euclidean) that halves ~e
  // With a stream_difference input: filter the two streams, each with the other's luminance
  // weights (cross-filtering, Rousselle et al. 2012), their mean the image and their
  // half-difference the honest variance; false: the mean alone (no variance claimed).
  bool cross_streams = true;
  int threads = 0;  // 0: all hardware threads (the result does not depend on it)

  // Throws metrolux::Error "denoise.<field> must be in <range> (got <value>)".
  void validate() const;
};

struct DenoiseResult {
  Image image;                      // the denoised image
  Image variance;                   // per pixel an estimate of the variance of `image` (atrous
                                    // with a stream_difference input: its filtered square; else
                                    // empty), one degree of freedom per pixel like the film's
  std::string method;               // "atrous" or "oidn"
  std::vector<std::string> guides;  // the guides used ("variance", "stream_difference", "albedo",
                                    // "normal", "depth")
  int iterations = 0;
  double seconds = 0;
};

class Denoiser {
 public:
  virtual ~Denoiser() = default;
  virtual std::string name() const = 0;
  // Throws metrolux::Error if color is missing or an image given has another size.
  virtual DenoiseResult denoise(const DenoiseInput& input) const = 0;
};

// "atrous" or "oidn" (see the top of this file). Throws metrolux::Error naming the method on an
// unknown name or one this build lacks.
std::unique_ptr<Denoiser> make_denoiser(const std::string& method, const DenoiseOptions& options = {});
// The methods this build has, "atrous" first.
std::vector<std::string> available_denoisers();

// The estimated relative noise of an image from its per-pixel variance, as film_noise
// (render/film.h) defines it: sqrt(mean over pixels of Var[Lum] / (Lum + 0.1 mean Lum)^2), with
// Var[Lum] from the channels' variances taken as independent.
double relative_noise_of(const Image& image, const Image& variance);

}  // namespace metrolux
