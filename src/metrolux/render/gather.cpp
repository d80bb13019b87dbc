#include "metrolux/render/gather.h"

#include <algorithm>
#include <cmath>

namespace metrolux {

SolutionGather::SolutionGather(const World& world, const RadianceState& state, const SmoothVertices& smooth,
                               float short_factor)
    : world_(&world) {
  const size_t n = world.patch_count();
  std::vector<Rgb> front(n), back(n);
  min_distance_.resize(n);
  diffuse_.resize(n);
  for (size_t p = 0; p < n; ++p) {
    front[p] = state.side(side_index(p, true)).Ld;
    back[p] = state.side(side_index(p, false)).Ld;
    min_distance_[p] = short_factor * std::sqrt(world.patch(p).area);
    diffuse_[p] = world.material(p).is_glossy() ? 0 : 1;
  }
  reflected_.smooth = smooth;
  reflected_.front = average_to_vertices(world.mesh(), smooth, front, world.open_areas(true));
  reflected_.back = average_to_vertices(world.mesh(), smooth, back, world.open_areas(false));
}

bool SolutionGather::trusted(size_t patch, float distance) const {
  return diffuse_[patch] != 0 && distance >= min_distance_[patch];
}

bool SolutionGather::stop(const SurfacePoint& y, Vec3 /*wo*/, float distance, Rgb& reflected) const {
  if (!trusted(y.patch, distance)) return false;
  const Rgb v = reflected_.at(y.patch, y.front, y.b1, y.b2);
  // Non-negative already (see the header); the max only guards against a state built by hand.
  reflected = Rgb{std::max(0.0f, v.r), std::max(0.0f, v.g), std::max(0.0f, v.b)};
  if (!is_finite(reflected)) reflected = Rgb{0.0f};
  return true;
}

}  // namespace metrolux
