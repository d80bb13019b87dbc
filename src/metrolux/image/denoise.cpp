// The à-trous denoiser and the denoiser factory (image/denoise.h, docs/DESIGN.md §8.7).
#include "metrolux/image/denoise.h"

#include "metrolux/util/bound.h"
#include "metrolux/util/error.h"
#include "metrolux/util/timer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

namespace metrolux {

// Declared in denoise_oidn.cpp: nullptr where the build has no Open Image Denoise.
std::unique_ptr<Denoiser> make_oidn_denoiser();

namespace {

constexpr Bound<int> kIterationsRange{1, 10};
constexpr Bound<float> kSigmaRange{0.0f, 1e6f, /*lo_open=*/true};
constexpr Bound<int> kThreadsRange{0, 4096};

// B3-spline taps of the à-trous kernel (offsets -2..2).
constexpr std::array<float, 5> kB3 = {1.0f / 16, 1.0f / 4, 3.0f / 8, 1.0f / 4, 1.0f / 16};

// Standard deviation of the luminance of a pixel whose channels have variances v, the channels
// taken as fully correlated (the channels of one camera sample move together).
float luminance_sd(Rgb v) {
  return 0.2126f * std::sqrt(std::max(0.0f, v.r)) + 0.7152f * std::sqrt(std::max(0.0f, v.g)) +
         0.0722f * std::sqrt(std::max(0.0f, v.b));
}

Rgb divide(Rgb a, Rgb b) { return {a.r / b.r, a.g / b.g, a.b / b.b}; }

void check_size(const Image* image, const Image& color, const char* what) {
  if (image && (image->width != color.width || image->height != color.height))
    fail("denoise: the {} guide is {}x{}, the image {}x{}", what, image->width, image->height, color.width,
         color.height);
}

// Runs body(y) for every row y in [0, height), on `threads` threads (0: all).
void for_rows(int height, int threads, const std::function<void(int)>& body) {
  auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, height, 4), [&](const tbb::blocked_range<int>& r) {
      for (int y = r.begin(); y < r.end(); ++y) body(y);
    });
  };
  if (threads > 0) {
    tbb::task_arena arena(threads);
    arena.execute(run);
  } else {
    run();
  }
}

// The per-pixel guide data of one image, in flat arrays.
struct GuideData {
  int width = 0, height = 0;
  std::vector<Rgb> albedo;   // the demodulation factor (1 where absent or ~0)
  std::vector<Rgb> normal;   // unit, or 0
  std::vector<float> depth;  // 0 where absent
  std::vector<float> depth_gradient;
  std::vector<uint8_t> hit;   // 1: the camera ray hit a surface (or no guide says otherwise)
  std::vector<uint8_t> keep;  // 1: the pixel sees an emitter (DenoiseInput::emission): not filtered
  bool has_albedo = false, has_normal = false, has_depth = false;
};

GuideData make_guides(const DenoiseInput& in) {
  const Image& c = *in.color;
  const size_t n = c.pixels.size();
  GuideData g;
  g.width = c.width;
  g.height = c.height;
  g.has_albedo = in.albedo != nullptr;
  g.has_normal = in.normal != nullptr;
  g.has_depth = in.depth != nullptr;
  g.albedo.assign(n, Rgb{1.0f});
  g.normal.assign(n, Rgb{0.0f});
  g.depth.assign(n, 0.0f);
  g.depth_gradient.assign(n, 0.0f);
  g.hit.assign(n, 1);
  g.keep.assign(n, 0);
  if (in.emission)
    for (size_t i = 0; i < n; ++i) g.keep[i] = max_component(in.emission->pixels[i]) > 0;
  for (size_t i = 0; i < n; ++i) {
    if (g.has_normal) {
      Rgb nv = in.normal->pixels[i];
      const float len = std::sqrt(nv.r * nv.r + nv.g * nv.g + nv.b * nv.b);
      // A pixel mean of normals across an edge is shorter than 1: renormalised (its weights
      // then favour neither side); a near-zero mean is a miss.
      g.normal[i] = len > 1e-3f ? nv / len : Rgb{0.0f};
      if (!(len > 0.5f)) g.hit[i] = 0;
    }
    if (g.has_depth) {
      g.depth[i] = std::max(0.0f, in.depth->pixels[i].r);
      if (!g.has_normal && !(g.depth[i] > 0)) g.hit[i] = 0;
    }
    if (g.has_albedo) {
      const Rgb a = in.albedo->pixels[i];
      for (int k = 0; k < 3; ++k) g.albedo[i][k] = a[k] > 0.01f ? std::min(a[k], 1.0f) : 1.0f;
    }
  }
  if (g.has_depth) {
    const int w = c.width, h = c.height;
    auto z = [&](int x, int y) { return g.depth[static_cast<size_t>(y) * w + x]; };
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const float zc = z(x, y);
        // Central difference where both neighbours are on a surface, else one-sided.
        auto slope = [&](float a, float b, bool ha, bool hb) {
          if (ha && hb) return 0.5f * std::abs(b - a);
          if (ha) return std::abs(zc - a);
          if (hb) return std::abs(b - zc);
          return 0.0f;
        };
        const bool l = x > 0 && z(x - 1, y) > 0, r = x + 1 < w && z(x + 1, y) > 0;
        const bool u = y > 0 && z(x, y - 1) > 0, d = y + 1 < h && z(x, y + 1) > 0;
        const float gx = slope(l ? z(x - 1, y) : 0, r ? z(x + 1, y) : 0, l, r);
        const float gy = slope(u ? z(x, y - 1) : 0, d ? z(x, y + 1) : 0, u, d);
        g.depth_gradient[static_cast<size_t>(y) * w + x] = std::max(gx, gy);
      }
  }
  return g;
}

// The geometric part of the edge-stopping weight between pixels p and q at `offset` pixels,
// w_normal * w_depth * w_albedo = exp(-E), as E (one exp per tap for all the terms, the
// luminance's included); +infinity (weight 0) between a miss and a hit or for normals facing
// apart.
float geometry_exponent(const GuideData& g, const DenoiseOptions& o, size_t p, size_t q, float offset) {
  if (g.hit[p] != g.hit[q] || g.keep[p] || g.keep[q]) return INFINITY;
  float e = 0.0f;
  if (g.has_normal && g.hit[p]) {
    const Rgb a = g.normal[p], b = g.normal[q];
    const float cosine = a.r * b.r + a.g * b.g + a.b * b.b;
    if (!(cosine > 0)) return INFINITY;
    if (cosine < 1.0f) e -= o.sigma_normal * std::log(cosine);  // w_normal = cos^sigma_normal
  }
  if (g.has_depth && g.hit[p]) {
    const float zp = g.depth[p], zq = g.depth[q];
    e += std::abs(zp - zq) / (o.sigma_depth * g.depth_gradient[p] * offset + 1e-3f * zp + 1e-12f);
  }
  if (g.has_albedo) {
    const Rgb d = g.albedo[p] - g.albedo[q];
    e += (d.r * d.r + d.g * d.g + d.b * d.b) / (o.sigma_albedo * o.sigma_albedo);
  }
  return e;
}

float geometry_weight(const GuideData& g, const DenoiseOptions& o, size_t p, size_t q, float offset) {
  return std::exp(-geometry_exponent(g, o, p, q, offset));
}

class AtrousDenoiser final : public Denoiser {
 public:
  explicit AtrousDenoiser(const DenoiseOptions& options) : options_(options) { options_.validate(); }
  std::string name() const override { return "atrous"; }

  DenoiseResult denoise(const DenoiseInput& in) const override {
    const auto start = SteadyClock::now();
    if (!in.color) fail("denoise: no image given");
    const Image& color = *in.color;
    for (auto [image, what] : {std::pair{in.variance, "variance"}, std::pair{in.stream_difference, "stream_difference"},
                               std::pair{in.albedo, "albedo"}, std::pair{in.normal, "normal"},
                               std::pair{in.depth, "depth"}, std::pair{in.emission, "emission"}})
      check_size(image, color, what);
    DenoiseResult result;
    result.method = name();
    result.iterations = options_.iterations;
    if (in.variance) result.guides.push_back("variance");
    if (in.stream_difference && options_.cross_streams) result.guides.push_back("stream_difference");
    if (in.albedo) result.guides.push_back("albedo");
    if (in.normal) result.guides.push_back("normal");
    if (in.depth) result.guides.push_back("depth");
    if (in.emission) result.guides.push_back("emission");
    if (color.pixels.empty()) {
      result.image = color;
      return result;
    }
    const GuideData g = make_guides(in);
    // Demodulated illumination, its variance and stream half-difference.
    const size_t n = color.pixels.size();
    const bool with_diff = in.stream_difference != nullptr && options_.cross_streams;
    std::vector<Rgb> irr(n), var(n), diff(with_diff ? n : 0);
    for (size_t i = 0; i < n; ++i) {
      const Rgb a = g.albedo[i];
      irr[i] = divide(color.pixels[i], a);
      if (in.variance) var[i] = divide(in.variance->pixels[i], a * a);
      if (with_diff) diff[i] = divide(in.stream_difference->pixels[i], a);
    }
    if (!in.variance) {
      var = neighbour_variance(g, irr);
    } else {
      // A pixel of fewer than 2 samples has variance 0 from the film: its neighbours' spread.
      bool unknown = false;
      for (size_t i = 0; i < n && !unknown; ++i) unknown = max_component(var[i]) <= 0 && max_component(irr[i]) > 0;
      if (unknown) {
        const std::vector<Rgb> spread = neighbour_variance(g, irr);
        for (size_t i = 0; i < n; ++i)
          if (max_component(var[i]) <= 0 && max_component(irr[i]) > 0) var[i] = spread[i];
      }
    }
    var = smooth_variance(g, var);
    std::vector<Rgb> out_var;
    if (with_diff) {
      cross_filter(g, irr, var, diff);
      out_var.resize(n);
      for (size_t i = 0; i < n; ++i) out_var[i] = diff[i] * diff[i];
    } else {
      std::vector<Rgb> irr_next(n), var_next(n);
      for (int it = 0; it < options_.iterations; ++it) {
        atrous_pass(g, 1 << it, irr, var, irr, irr_next, &var_next);
        irr.swap(irr_next);
        var.swap(var_next);
      }
    }
    result.image = Image(color.width, color.height);
    if (with_diff) result.variance = Image(color.width, color.height);
    for (size_t i = 0; i < n; ++i) {
      const Rgb a = g.albedo[i];
      result.image.pixels[i] = irr[i] * a;
      if (with_diff) result.variance.pixels[i] = out_var[i] * (a * a);
    }
    result.seconds = seconds_since(start);
    return result;
  }

 private:
  // Without a variance: per pixel the sample variance of its 3x3 neighbours on the same surface
  // (which counts the signal's own variation too, so it stops at edges less than the true one).
  std::vector<Rgb> neighbour_variance(const GuideData& g, const std::vector<Rgb>& irr) const {
    std::vector<Rgb> out(irr.size());
    for_rows(g.height, options_.threads, [&](int y) {
      for (int x = 0; x < g.width; ++x) {
        const size_t p = static_cast<size_t>(y) * g.width + x;
        Rgbd sum, sum2;
        double count = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int qx = x + dx, qy = y + dy;
            if (qx < 0 || qy < 0 || qx >= g.width || qy >= g.height) continue;
            const size_t q = static_cast<size_t>(qy) * g.width + qx;
            if (geometry_weight(g, options_, p, q, 1.0f) < 0.5f && q != p) continue;
            const Rgb v = irr[q];
            sum += v;
            sum2 += v * v;
            count += 1;
          }
        Rgb v{0.0f};
        if (count > 1)
          v = {static_cast<float>((sum2.r - sum.r * sum.r / count) / (count - 1)),
               static_cast<float>((sum2.g - sum.g * sum.g / count) / (count - 1)),
               static_cast<float>((sum2.b - sum.b * sum.b / count) / (count - 1))};
        out[p] = v;
      }
    });
    return out;
  }

  // The per-pixel variance averaged over its 5x5 neighbours, weighted by the B3 kernel and the
  // geometric weights (the same surface): a pixel's own estimate has one degree of freedom.
  std::vector<Rgb> smooth_variance(const GuideData& g, const std::vector<Rgb>& var) const {
    std::vector<Rgb> out(var.size());
    for_rows(g.height, options_.threads, [&](int y) {
      for (int x = 0; x < g.width; ++x) {
        const size_t p = static_cast<size_t>(y) * g.width + x;
        Rgb sum{0.0f};
        float total = 0;
        for (int dy = -2; dy <= 2; ++dy)
          for (int dx = -2; dx <= 2; ++dx) {
            const int qx = x + dx, qy = y + dy;
            if (qx < 0 || qy < 0 || qx >= g.width || qy >= g.height) continue;
            const size_t q = static_cast<size_t>(qy) * g.width + qx;
            const float w = kB3[dx + 2] * kB3[dy + 2] *
                            geometry_weight(g, options_, p, q, std::sqrt(static_cast<float>(dx * dx + dy * dy)));
            sum += var[q] * w;
            total += w;
          }
        out[p] = total > 0 ? sum / total : var[p];
      }
    });
    return out;
  }

  // The two streams cross-filtered (image/denoise.h): on entry irr the pixel mean, var its
  // (smoothed) variance, diff the stream half-difference, all demodulated; on return irr the
  // filtered mean and diff the filtered half-difference.
  void cross_filter(const GuideData& g, std::vector<Rgb>& irr, std::vector<Rgb>& var, std::vector<Rgb>& diff) const {
    const size_t n = irr.size();
    std::vector<Rgb> a(n), b(n), a_next(n), b_next(n), var_stream(n);
    for (size_t i = 0; i < n; ++i) {
      a[i] = irr[i] + diff[i];
      b[i] = irr[i] - diff[i];
      var_stream[i] = var[i] * 2.0f;  // a stream has half the samples
    }
    for (int it = 0; it < options_.iterations; ++it) {
      atrous_pass(g, 1 << it, b, var_stream, a, a_next, nullptr);  // a by b's weights
      atrous_pass(g, 1 << it, a, var_stream, b, b_next, nullptr);  // b by a's weights
      a.swap(a_next);
      b.swap(b_next);
      if (it + 1 < options_.iterations) {
        // Var[a'] = Var[b'] ~ (a' - b')^2 / 2, averaged over the same surface.
        for (size_t i = 0; i < n; ++i) {
          const Rgb d = a[i] - b[i];
          var_stream[i] = d * d * 0.5f;
        }
        var_stream = smooth_variance(g, var_stream);
      }
    }
    for (size_t i = 0; i < n; ++i) {
      irr[i] = (a[i] + b[i]) * 0.5f;
      diff[i] = (a[i] - b[i]) * 0.5f;
    }
  }

  // One à-trous pass with holes of `step` pixels (see image/denoise.h): value filtered into
  // out with the weights of the guides and of the luminance of `lum` (whose variance is var);
  // with var_out, also the propagated sum w^2 var / (sum w)^2.
  void atrous_pass(const GuideData& g, int step, const std::vector<Rgb>& lum, const std::vector<Rgb>& var,
                   const std::vector<Rgb>& value, std::vector<Rgb>& out, std::vector<Rgb>* var_out) const {
    const DenoiseOptions& o = options_;
    for_rows(g.height, o.threads, [&](int y) {
      for (int x = 0; x < g.width; ++x) {
        const size_t p = static_cast<size_t>(y) * g.width + x;
        const float lp = luminance(lum[p]);
        const float inv_l = 1.0f / (o.sigma_luminance * luminance_sd(var[p]) + 1e-10f);
        Rgb sum{0.0f}, sum_var{0.0f};
        float total = 0;
        for (int dy = -2; dy <= 2; ++dy) {
          const int qy = y + dy * step;
          if (qy < 0 || qy >= g.height) continue;
          for (int dx = -2; dx <= 2; ++dx) {
            const int qx = x + dx * step;
            if (qx < 0 || qx >= g.width) continue;
            const size_t q = static_cast<size_t>(qy) * g.width + qx;
            float w = kB3[dx + 2] * kB3[dy + 2];
            if (q != p) {
              const float offset = static_cast<float>(step) * std::sqrt(static_cast<float>(dx * dx + dy * dy));
              const float e = geometry_exponent(g, o, p, q, offset) + std::abs(lp - luminance(lum[q])) * inv_l;
              if (!(e < 80.0f)) continue;  // exp(-80) ~ 1e-35: no weight
              w *= std::exp(-e);
            }
            sum += value[q] * w;
            if (var_out) sum_var += var[q] * (w * w);
            total += w;
          }
        }
        const float inv = 1.0f / total;
        out[p] = sum * inv;
        if (var_out) (*var_out)[p] = sum_var * (inv * inv);
      }
    });
  }

  DenoiseOptions options_;
};

}  // namespace

void DenoiseOptions::validate() const {
  check_bound("denoise.iterations", iterations, kIterationsRange);
  check_bound("denoise.sigma_luminance", sigma_luminance, kSigmaRange);
  check_bound("denoise.sigma_normal", sigma_normal, kSigmaRange);
  check_bound("denoise.sigma_depth", sigma_depth, kSigmaRange);
  check_bound("denoise.sigma_albedo", sigma_albedo, kSigmaRange);
  check_bound("denoise.threads", threads, kThreadsRange);
}

std::unique_ptr<Denoiser> make_denoiser(const std::string& method, const DenoiseOptions& options) {
  if (method == "atrous") return std::make_unique<AtrousDenoiser>(options);
  if (method == "oidn") {
    std::unique_ptr<Denoiser> d = make_oidn_denoiser();
    if (!d)
      fail(
          "denoise: method 'oidn' (Intel Open Image Denoise) is not in this build (it is not packaged in Debian 12; "
          "build with it installed to get it); available: atrous");
    return d;
  }
  fail("denoise: unknown method '{}' (expected atrous{})", method, make_oidn_denoiser() ? " or oidn" : "");
}

std::vector<std::string> available_denoisers() {
  std::vector<std::string> out{"atrous"};
  if (make_oidn_denoiser()) out.push_back("oidn");
  return out;
}

double relative_noise_of(const Image& image, const Image& variance) {
  if (image.pixels.empty() || variance.pixels.size() != image.pixels.size()) return -1;
  double mean = 0;
  for (const Rgb& c : image.pixels) mean += luminance(c);
  mean /= static_cast<double>(image.pixels.size());
  const double floor = 0.1 * mean;
  double sum = 0;
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    const double sd = luminance_sd(variance.pixels[i]);
    const double denom = std::max(0.0, static_cast<double>(luminance(image.pixels[i]))) + floor;
    sum += denom > 0 ? sd * sd / (denom * denom) : 0.0;
  }
  return std::sqrt(sum / static_cast<double>(image.pixels.size()));
}

}  // namespace metrolux
