#pragma once
// The first wave of the image pass's blocks (docs/DESIGN.md §8.6): the primary rays of a block of
// camera samples, cast together as one coherent stream (neighbouring pixels' rays from one eye
// traverse the same nodes).
#include "metrolux/render/film.h"
#include "metrolux/scene/camera.h"
#include "metrolux/world/world.h"

#include <span>
#include <vector>

namespace metrolux {

// The primary ray through film position (px, py); false if its direction is not finite.
inline bool primary_ray(const CameraRays& camera, float px, float py, Ray& ray) {
  ray.org = camera.eye;
  ray.dir = camera.direction(px, py);
  return is_finite(ray.dir);
}

struct PrimaryWave {
  std::vector<Ray> rays;  // rays[i]: primary_ray of samples[i]
  std::vector<Hit> hits;  // hits[i]: its closest hit (invalid if it missed or was not finite)

  // Casts the samples' primary rays (one intersect_many, coherent; a ray that is not finite is
  // not cast).
  void cast(const World& world, const CameraRays& camera, std::span<const CameraSample> samples);
};

}  // namespace metrolux
