#include "metrolux/render/primary_wave.h"

namespace metrolux {

void PrimaryWave::cast(const World& world, const CameraRays& camera, std::span<const CameraSample> samples) {
  const size_t m = samples.size();
  rays.resize(m);
  hits.resize(m);
  bool all = true;
  for (size_t i = 0; i < m; ++i) all = primary_ray(camera, samples[i].px, samples[i].py, rays[i]) && all;
  if (all) {
    world.caster().intersect_many(rays, hits, RayCoherence::coherent);
    return;
  }
  std::vector<Ray> finite;  // rare: only the castable rays, then their hits put back
  std::vector<size_t> index;
  for (size_t i = 0; i < m; ++i) {
    hits[i] = Hit{};
    if (!is_finite(rays[i].dir)) continue;
    finite.push_back(rays[i]);
    index.push_back(i);
  }
  std::vector<Hit> found(finite.size());
  world.caster().intersect_many(finite, found, RayCoherence::coherent);
  for (size_t k = 0; k < index.size(); ++k) hits[index[k]] = found[k];
}

}  // namespace metrolux
