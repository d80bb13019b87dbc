#pragma once
// Pinhole camera: eye, target, up, vertical field of view in degrees, film resolution.
#include "metrolux/math/vec.h"
#include "metrolux/util/bound.h"

#include <cmath>

namespace metrolux {

// A camera's primary-ray generator with its basis, field-of-view tangent and pixel scale
// computed once (Camera::rays()): direction(px, py) is one multiply-add per axis and a
// normalisation, what every film sample pays.
struct CameraRays {
  Vec3 eye;
  Vec3 forward;  // unit view direction
  Vec3 dx, dy;   // film-plane offset per pixel in x (right) and in y (down), at unit distance
  Vec3 corner;   // forward plus the offset of film position (0, 0), the top-left corner

  // Unit primary ray direction through film position (px, py) in pixels ((0,0) top-left).
  Vec3 direction(float px, float py) const { return normalize(corner + dx * px + dy * py); }
};

struct Camera {
  static constexpr int kMaxImageSize = 16384;
  static constexpr Bound<int> kSizeRange{1, kMaxImageSize};           // width and height, pixels
  static constexpr Bound<float> kFovRange{0.0f, 180.0f, true, true};  // vertical, degrees

  Vec3 eye{0, 0, 5}, target{0, 0, 0}, up{0, 1, 0};
  float fov_y_deg = 40.0f;
  int width = 512, height = 512;

  // The ray generator of this camera (call once per image, not per sample).
  CameraRays rays() const {
    const Vec3 forward = normalize(target - eye);
    const Vec3 right = normalize(cross(forward, up));
    const Vec3 true_up = cross(right, forward);
    const float tan_half = std::tan(0.5f * fov_y_deg * kPi / 180.0f);
    const float aspect = static_cast<float>(width) / static_cast<float>(height);
    // sx = (2 px / width - 1) tan_half aspect, sy = (1 - 2 py / height) tan_half.
    CameraRays r;
    r.eye = eye;
    r.forward = forward;
    r.dx = right * (2.0f * tan_half * aspect / static_cast<float>(width));
    r.dy = true_up * (-2.0f * tan_half / static_cast<float>(height));
    r.corner = forward - right * (tan_half * aspect) + true_up * tan_half;
    return r;
  }

  // Primary ray direction (unit) through film position (px, py) in pixels, (0,0) the top-left
  // corner of the image and (width, height) the bottom-right. Builds the basis each call: for
  // one-off rays; films use rays().
  Vec3 ray_direction(float px, float py) const { return rays().direction(px, py); }
};

}  // namespace metrolux
