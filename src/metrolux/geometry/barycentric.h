#pragma once
// Barycentric coordinates kept off a triangle's edges, for points that rays are spawned from
// (the render layer's surface points and emitter samples, the reference solver's sample points).
#include <algorithm>

namespace metrolux {

// Moves barycentrics (b1, b2) that lie within kInsetBarycentric of an edge of the triangle onto
// that distance (b1, b2 and 1 - b1 - b2 all >= the inset; points further inside unchanged).
// A point exactly on an edge lies in the plane of the neighbouring patch too, and a ray leaving
// it (even from offset_origin, which pushes only along its own normal) can find that neighbour
// at t = 0 from behind, or slip through the corner. Moving such points inside by 1e-4 of the
// triangle's size keeps them a distance of the order of offset_origin's offset from every
// neighbouring plane; the bias (a band of relative area ~6e-4 mapped onto its inner edge) is far
// below any statistical tolerance here.
inline constexpr float kInsetBarycentric = 1e-4f;
inline void inset_barycentrics(float& b1, float& b2) {
  constexpr float d = kInsetBarycentric;
  b1 = std::max(b1, d);
  b2 = std::max(b2, d);
  const float sum = b1 + b2;
  if (sum > 1 - d) {
    b1 *= (1 - d) / sum;
    b2 *= (1 - d) / sum;
  }
}

}  // namespace metrolux
