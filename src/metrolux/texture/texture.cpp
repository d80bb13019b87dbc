#include "metrolux/texture/texture.h"

#include "metrolux/util/error.h"

#include <algorithm>
#include <cmath>

namespace metrolux {

UvTransform UvTransform::khr(Vec2 offset, float rotation, Vec2 scale) {
  // KHR_texture_transform: T * R * S with R = [cos sin; -sin cos].
  const float c = std::cos(rotation), s = std::sin(rotation);
  UvTransform t;
  t.m[0][0] = c * scale.x;
  t.m[0][1] = s * scale.y;
  t.m[0][2] = offset.x;
  t.m[1][0] = -s * scale.x;
  t.m[1][1] = c * scale.y;
  t.m[1][2] = offset.y;
  return t;
}

Texture::Texture(std::string name, int width, int height, int channels, std::vector<float> texels)
    : name_(std::move(name)), channels_(channels) {
  if (channels != 3 && channels != 4) fail("{}: texture has {} channels (3 or 4 expected)", name_, channels);
  if (width <= 0 || height <= 0 || width > kMaxSide || height > kMaxSide ||
      uint64_t(width) * uint64_t(height) > kMaxPixels)
    fail("{}: texture of {} x {} pixels is outside the limits (1 to {} per side, {} pixels)", name_, width, height,
         kMaxSide, kMaxPixels);
  if (texels.size() != size_t(width) * size_t(height) * size_t(channels))
    fail("{}: texture data has {} values for {} x {} x {}", name_, texels.size(), width, height, channels);
  for (float& v : texels)
    if (!std::isfinite(v) || v < 0) v = 0;  // a texel is a reflectance or a radiance: never negative or NaN
  levels_.push_back({width, height, std::move(texels)});
  // The pyramid: 2x2 box filter (an odd last row or column reuses the edge texel).
  while (levels_.back().width > 1 || levels_.back().height > 1) {
    const Level& src = levels_.back();
    Level dst{std::max(1, (src.width + 1) / 2), std::max(1, (src.height + 1) / 2), {}};
    dst.texels.resize(size_t(dst.width) * size_t(dst.height) * size_t(channels_));
    for (int y = 0; y < dst.height; ++y)
      for (int x = 0; x < dst.width; ++x) {
        const int x0 = std::min(2 * x, src.width - 1), x1 = std::min(2 * x + 1, src.width - 1);
        const int y0 = std::min(2 * y, src.height - 1), y1 = std::min(2 * y + 1, src.height - 1);
        for (int c = 0; c < channels_; ++c) {
          auto at = [&](int xx, int yy) {
            return src.texels[(size_t(yy) * size_t(src.width) + size_t(xx)) * size_t(channels_) + size_t(c)];
          };
          dst.texels[(size_t(y) * size_t(dst.width) + size_t(x)) * size_t(channels_) + size_t(c)] =
              0.25f * (at(x0, y0) + at(x1, y0) + at(x0, y1) + at(x1, y1));
        }
      }
    levels_.push_back(std::move(dst));
  }
  double sum[4] = {0, 0, 0, 0};
  const Level& l0 = levels_[0];
  const size_t n = size_t(l0.width) * size_t(l0.height);
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < channels_; ++c) sum[c] += l0.texels[i * size_t(channels_) + size_t(c)];
  mean_.rgb = Rgb{float(sum[0] / double(n)), float(sum[1] / double(n)), float(sum[2] / double(n))};
  mean_.a = channels_ == 4 ? float(sum[3] / double(n)) : 1.0f;
}

namespace {
int wrap_index(int i, int n, Wrap mode) {
  switch (mode) {
    case Wrap::clamp:
      return std::clamp(i, 0, n - 1);
    case Wrap::mirror: {
      const int period = 2 * n;
      int m = i % period;
      if (m < 0) m += period;
      return m < n ? m : period - 1 - m;
    }
    case Wrap::repeat:
    default: {
      int m = i % n;
      return m < 0 ? m + n : m;
    }
  }
}
// A coordinate far outside [0, 1) loses its fraction in float; keep it near the origin first.
float reduce(float u, Wrap mode) {
  if (!std::isfinite(u)) return 0;
  if (mode == Wrap::clamp) return std::clamp(u, -1.0f, 2.0f);
  const float period = mode == Wrap::mirror ? 2.0f : 1.0f;
  return u - period * std::floor(u / period);
}
}  // namespace

Rgba Texture::fetch(const Level& level, int x, int y) const {
  const float* t = &level.texels[(size_t(y) * size_t(level.width) + size_t(x)) * size_t(channels_)];
  return {Rgb{t[0], t[1], t[2]}, channels_ == 4 ? t[3] : 1.0f};
}

Rgba Texture::texel(int level, int x, int y, Wrap wrap_u, Wrap wrap_v) const {
  const Level& l = levels_[size_t(std::clamp(level, 0, levels() - 1))];
  return fetch(l, wrap_index(x, l.width, wrap_u), wrap_index(y, l.height, wrap_v));
}

Rgba Texture::bilinear(const Level& l, Vec2 uv, Wrap wrap_u, Wrap wrap_v) const {
  const float x = reduce(uv.x, wrap_u) * float(l.width) - 0.5f, y = reduce(uv.y, wrap_v) * float(l.height) - 0.5f;
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  const float fx = x - fx0, fy = y - fy0;
  const int x0 = int(fx0), y0 = int(fy0);
  const int xa = wrap_index(x0, l.width, wrap_u), xb = wrap_index(x0 + 1, l.width, wrap_u);
  const int ya = wrap_index(y0, l.height, wrap_v), yb = wrap_index(y0 + 1, l.height, wrap_v);
  const Rgba a = fetch(l, xa, ya), b = fetch(l, xb, ya), c = fetch(l, xa, yb), d = fetch(l, xb, yb);
  const float wa = (1 - fx) * (1 - fy), wb = fx * (1 - fy), wc = (1 - fx) * fy, wd = fx * fy;
  return {a.rgb * wa + b.rgb * wb + c.rgb * wc + d.rgb * wd, a.a * wa + b.a * wb + c.a * wc + d.a * wd};
}

Rgba Texture::sample(Vec2 uv, float lod, Wrap wrap_u, Wrap wrap_v) const {
  if (levels_.empty()) return {};
  const float top = float(levels() - 1);
  lod = std::isfinite(lod) ? std::clamp(lod, 0.0f, top) : 0.0f;
  const int l0 = int(lod);
  const float f = lod - float(l0);
  const Rgba a = bilinear(levels_[size_t(l0)], uv, wrap_u, wrap_v);
  if (f <= 0 || l0 + 1 >= levels()) return a;
  const Rgba b = bilinear(levels_[size_t(l0) + 1], uv, wrap_u, wrap_v);
  return {a.rgb * (1 - f) + b.rgb * f, a.a * (1 - f) + b.a * f};
}

Rgba Texture::triangle_mean(Vec2 a, Vec2 b, Vec2 c, Wrap wrap_u, Wrap wrap_v) const {
  if (levels_.empty()) return {};
  const Vec2 e1 = b - a, e2 = c - a;
  const double texels = 0.5 * std::abs(double(e1.x) * e2.y - double(e1.y) * e2.x) * width() * height();
  if (!std::isfinite(texels)) return mean_;
  // The level where the triangle covers about 8 x 8 texels; samples 1/8 of its side apart.
  constexpr int kGrid = 8;  // kGrid^2 samples
  const float lod = texels > kGrid * kGrid ? 0.5f * float(std::log2(texels / (kGrid * kGrid))) : 0.0f;
  if (lod >= float(levels() - 1)) return mean_;
  // Stratified barycentric points: the kGrid^2 sub-triangles of the uniform subdivision, each
  // sampled at its centroid (an exact quadrature of a linear function over each).
  double sum[4] = {0, 0, 0, 0};
  int n = 0;
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid - i; ++j) {
      for (int up = 0; up < (j < kGrid - i - 1 ? 2 : 1); ++up) {
        const float s = up == 0 ? (float(i) + 1.0f / 3) / kGrid : (float(i) + 2.0f / 3) / kGrid;
        const float t = up == 0 ? (float(j) + 1.0f / 3) / kGrid : (float(j) + 2.0f / 3) / kGrid;
        const Rgba v = sample(a + e1 * s + e2 * t, lod, wrap_u, wrap_v);
        sum[0] += v.rgb.r;
        sum[1] += v.rgb.g;
        sum[2] += v.rgb.b;
        sum[3] += v.a;
        ++n;
      }
    }
  const double inv = 1.0 / n;
  return {Rgb{float(sum[0] * inv), float(sum[1] * inv), float(sum[2] * inv)}, float(sum[3] * inv)};
}

size_t Texture::memory_bytes() const {
  size_t bytes = sizeof(*this);
  for (const Level& l : levels_) bytes += l.texels.capacity() * sizeof(float);
  return bytes;
}

int32_t TextureSet::append(const TextureSet& other) {
  const auto offset = static_cast<int32_t>(textures_.size());
  textures_.insert(textures_.end(), other.textures_.begin(), other.textures_.end());
  for (const auto& [key, id] : other.ids_) ids_.emplace(key, id + offset);
  return offset;
}

size_t TextureSet::memory_bytes() const {
  size_t bytes = 0;
  for (const auto& t : textures_) bytes += t->memory_bytes();
  return bytes;
}

}  // namespace metrolux
