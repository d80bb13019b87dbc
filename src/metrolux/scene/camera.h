#pragma once
// Pinhole camera: eye, target, up, vertical field of view in degrees, film resolution.
#include "metrolux/math/vec.h"
#include "metrolux/util/bound.h"

namespace metrolux {

struct Camera {
  static constexpr int kMaxImageSize = 16384;
  static constexpr Bound<int> kSizeRange{1, kMaxImageSize};            // width and height, pixels
  static constexpr Bound<float> kFovRange{0.0f, 180.0f, true, true};  // vertical, degrees

  Vec3 eye{0, 0, 5}, target{0, 0, 0}, up{0, 1, 0};
  float fov_y_deg = 40.0f;
  int width = 512, height = 512;

  // Primary ray direction (unit) through film position (px, py) in pixels, (0,0) the top-left
  // corner of the image and (width, height) the bottom-right.
  Vec3 ray_direction(float px, float py) const {
    Vec3 forward = normalize(target - eye);
    Vec3 right = normalize(cross(forward, up));
    Vec3 true_up = cross(right, forward);
    float tan_half = std::tan(0.5f * fov_y_deg * kPi / 180.0f);
    float aspect = static_cast<float>(width) / static_cast<float>(height);
    float sx = (2.0f * px / static_cast<float>(width) - 1.0f) * tan_half * aspect;
    float sy = (1.0f - 2.0f * py / static_cast<float>(height)) * tan_half;
    return normalize(forward + right * sx + true_up * sy);
  }
};

}  // namespace metrolux
