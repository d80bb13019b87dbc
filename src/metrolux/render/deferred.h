#pragma once
// Sums of radiance terms whose shadow rays are cast later, many at once (the image pass's waves,
// docs/DESIGN.md §8.6). An estimator that would cast a shadow ray and add its contribution
// instead appends the ray to a ShadowWave and the contribution, as it would have added it, to a
// list of DeferredTerms (PathWave, DirectWave, GatherWave); after one ShadowWave::cast the terms
// are summed in their order, each one whose shadow ray is blocked left out: the same float
// operations in the same order as the estimator casting ray by ray (a blocked contribution is 0
// there, and x + 0 = x for the sums' non-negative x), so the same bits.
#include "metrolux/math/vec.h"
#include "metrolux/raycast/raycaster.h"

#include <cstdint>
#include <vector>

namespace metrolux {

// Camera samples per block of the image pass's waves (render_film's block_samples): big enough
// for coherent primary streams and long shadow streams, small enough to stay in cache.
inline constexpr size_t kWaveSamples = 256;

// One term of a deferred sum: `value`, counted if shadow < 0 or shadow ray `shadow` is free.
// `direct` marks the terms that also belong to the sum's direct part (light straight from an
// emitter, the direct AOV).
struct DeferredTerm {
  Rgb value;
  int32_t shadow = -1;
  bool direct = false;
};

class ShadowWave {
 public:
  void clear() {
    rays_.clear();
    blocked_.clear();
  }
  // Queues a shadow ray; returns its index for DeferredTerm::shadow.
  int32_t add(const Ray& ray) {
    rays_.push_back(ray);
    return static_cast<int32_t>(rays_.size() - 1);
  }
  size_t size() const { return rays_.size(); }
  // Casts every ray queued so far (one RayCaster::occluded_many).
  void cast(const RayCaster& caster) {
    blocked_.resize(rays_.size());
    caster.occluded_many(rays_, blocked_);
  }
  // Whether term `shadow` counts: no shadow ray (< 0), or its ray is not blocked (after cast).
  bool free(int32_t shadow) const { return shadow < 0 || !blocked_[static_cast<size_t>(shadow)]; }

 private:
  std::vector<Ray> rays_;
  std::vector<uint8_t> blocked_;
};

}  // namespace metrolux
