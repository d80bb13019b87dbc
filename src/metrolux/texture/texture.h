#pragma once
// Textures (docs/DESIGN.md §2.8): images decoded once into linear float texels with a mip
// pyramid, shared between materials (TextureSet), looked up with a wrap mode, bilinear
// filtering and a mip level chosen from the ray's footprint; and the reference a material holds
// to one (TextureRef, with its UV transform). Texture coordinates follow glTF: (0, 0) is the
// top-left corner of the image, u to the right, v down.
#include "metrolux/math/vec.h"

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace metrolux {

enum class Wrap : uint8_t { repeat, clamp, mirror };

struct Rgba {
  Rgb rgb;
  float a = 1;
};

// uv' = (m00 u + m01 v + m02, m10 u + m11 v + m12): glTF's KHR_texture_transform
// (offset * rotation * scale), or the identity.
struct UvTransform {
  float m[2][3] = {{1, 0, 0}, {0, 1, 0}};
  Vec2 apply(Vec2 uv) const {
    return {m[0][0] * uv.x + m[0][1] * uv.y + m[0][2], m[1][0] * uv.x + m[1][1] * uv.y + m[1][2]};
  }
  // The linear part's determinant: how the transform scales UV areas.
  float area_scale() const { return std::abs(m[0][0] * m[1][1] - m[0][1] * m[1][0]); }
  // KHR_texture_transform: offset, rotation (radians, counter-clockwise in UV), scale.
  static UvTransform khr(Vec2 offset, float rotation, Vec2 scale);
};

// A decoded image: linear float texels, RGB (alpha 1) or RGBA, row 0 at the top, and its mip
// pyramid (level k+1 is level k halved in each dimension, rounded up, by 2x2 box filtering;
// down to 1 x 1).
class Texture {
 public:
  // The largest texture accepted, in pixels (and per side): 8192 x 8192, 1 GiB of RGBA floats
  // for the pyramid. Larger images are refused by the readers with the file's name.
  static constexpr int kMaxSide = 16384;
  static constexpr uint64_t kMaxPixels = uint64_t{8192} * 8192;

  Texture() = default;
  // texels: width * height * channels linear floats, channels 3 or 4. Throws metrolux::Error
  // (naming `name`) for another channel count, a size that does not match or exceeds the limits.
  Texture(std::string name, int width, int height, int channels, std::vector<float> texels);

  const std::string& name() const { return name_; }
  int width() const { return levels_.empty() ? 0 : levels_[0].width; }
  int height() const { return levels_.empty() ? 0 : levels_[0].height; }
  int levels() const { return static_cast<int>(levels_.size()); }
  bool has_alpha() const { return channels_ == 4; }
  // Mean over the texels of level 0.
  Rgba mean() const { return mean_; }

  // Bilinear lookup at uv on mip level `lod` (fractional: linear between the two levels; clamped
  // to [0, levels() - 1]), with the wrap modes for u and v.
  Rgba sample(Vec2 uv, float lod, Wrap wrap_u, Wrap wrap_v) const;
  // The texel (x, y) of a level, the coordinates wrapped.
  Rgba texel(int level, int x, int y, Wrap wrap_u, Wrap wrap_v) const;
  // The mip level at which one texel spans `texels` texels of level 0 (log2, >= 0).
  static float lod_of_footprint(float texels) { return texels > 1 ? std::log2(texels) : 0.0f; }

  // Mean of the texture over the triangle (a, b, c) of UV space (after wrapping): stratified
  // bilinear samples (64) on the level where the triangle spans about 8 x 8 texels (so that every
  // texel it covers is weighed), the exact mean texel when it covers the whole pyramid's top.
  Rgba triangle_mean(Vec2 a, Vec2 b, Vec2 c, Wrap wrap_u, Wrap wrap_v) const;

  size_t memory_bytes() const;

 private:
  struct Level {
    int width = 0, height = 0;
    std::vector<float> texels;  // width * height * channels_
  };
  Rgba bilinear(const Level& level, Vec2 uv, Wrap wrap_u, Wrap wrap_v) const;
  Rgba fetch(const Level& level, int x, int y) const;
  std::string name_;
  int channels_ = 3;
  std::vector<Level> levels_;
  Rgba mean_;
};

// A material parameter's texture: an index into the scene's TextureSet (-1: none), how its
// coordinates wrap and the transform applied to the mesh's UVs before the lookup.
struct TextureRef {
  int32_t id = -1;
  Wrap wrap_u = Wrap::repeat, wrap_v = Wrap::repeat;
  UvTransform transform;
  bool valid() const { return id >= 0; }
};

// The decoded textures of a scene, each stored once however many materials use it.
class TextureSet {
 public:
  // The id of the texture stored under `key` (a file path, or a path plus the loader's
  // per-texel mapping); made by make() the first time. make may throw.
  template <class Make>
  int32_t get_or_add(const std::string& key, Make&& make) {
    auto it = ids_.find(key);
    if (it != ids_.end()) return it->second;
    textures_.push_back(std::make_shared<const Texture>(make()));
    const auto id = static_cast<int32_t>(textures_.size() - 1);
    ids_.emplace(key, id);
    return id;
  }
  const Texture& operator[](int32_t id) const { return *textures_[static_cast<size_t>(id)]; }
  size_t size() const { return textures_.size(); }
  bool empty() const { return textures_.empty(); }
  // Appends another set's textures; returns the offset to add to its ids.
  int32_t append(const TextureSet& other);
  // Bytes of every texture's pyramid.
  size_t memory_bytes() const;

 private:
  std::vector<std::shared_ptr<const Texture>> textures_;
  std::map<std::string, int32_t> ids_;
};

// Looks a reference up at the mesh UV `uv` (the transform applied) with a footprint of
// `texels` level-0 texels.
inline Rgba lookup(const TextureSet& set, const TextureRef& ref, Vec2 uv, float texels) {
  const Texture& t = set[ref.id];
  return t.sample(ref.transform.apply(uv), Texture::lod_of_footprint(texels), ref.wrap_u, ref.wrap_v);
}

}  // namespace metrolux
