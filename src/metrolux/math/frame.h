#pragma once
// Orthonormal frame around a unit normal (Duff et al. 2017, "Building an Orthonormal Basis,
// Revisited"). to_local/to_world convert directions; local z is the normal.
#include "metrolux/math/vec.h"

namespace metrolux {

struct Frame {
  Vec3 s, t, n;
  Frame() : s{1, 0, 0}, t{0, 1, 0}, n{0, 0, 1} {}
  explicit Frame(Vec3 normal) : n(normal) {
    float sign = std::copysign(1.0f, n.z);
    float a = -1.0f / (sign + n.z);
    float b = n.x * n.y * a;
    s = {1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x};
    t = {b, sign + n.y * n.y * a, -n.y};
  }
  Vec3 to_local(Vec3 w) const { return {dot(w, s), dot(w, t), dot(w, n)}; }
  Vec3 to_world(Vec3 w) const { return s * w.x + t * w.y + n * w.z; }
};

}  // namespace metrolux
