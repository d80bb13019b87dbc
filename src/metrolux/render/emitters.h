#pragma once
// Sampling points on the emitting patch sides (direct illumination, docs/DESIGN.md §8.1). An emitting
// side is (patch, side) with material.emits_from(side) and area > 0; it is chosen with
// probability proportional to its power pi * A * Lum(Le) (Distribution1D), then a point uniformly
// on the triangle, so the area density of a point y on side s is pdf_a = pmf(s) / A.
// The sky enclosure's sides are not among them: the sky is one item of the distribution, of
// weight pi * A_sky * Lum(mean radiance) (the sum its sides had as a uniform sky), sampled by
// direction from the environment's own distribution (docs/DESIGN.md §2.6): a sample at infinity
// with a solid-angle density. Each point or spot light (scene/point_light.h) is one item too, of
// weight Lum(its power), sampled as its position (a delta light: pdf = pmf, no MIS).
#include <cmath>  // before distribution.h, which uses std::nextafter without including it

#include "metrolux/math/distribution.h"
#include "metrolux/math/vec.h"
#include "metrolux/world/world.h"

#include <cstdint>
#include <vector>

namespace metrolux {

struct EmitterSample {
  // A sample of the environment (the sky): a direction with a solid-angle density; `point`,
  // `normal`, `pdf_a`, `patch` and `front` are then unspecified.
  bool environment = false;
  // A sample of a point or spot light: this light (point = its position; Le, normal, pdf_a
  // unspecified), chosen with probability pdf_w (= pmf). nullptr otherwise.
  const PointLight* light = nullptr;
  Vec3 direction;   // environment: unit, from the scene toward the sky
  float pdf_w = 0;  // environment: pmf(sky) * Environment::pdf(direction)
  Vec3 point;       // on the triangle
  Vec3 normal;      // unit normal of the emitting side (light leaves into this hemisphere)
  Rgb Le;           // emitted radiance at `point` (diffuse, the same in every direction;
                    // the material's Le times its emission texture's tint there)
  float pdf_a = 0;  // area density of `point` over all emitting sides: pmf(side) / A
  uint32_t patch = 0;
  bool front = true;  // emitting side: true = the winding-normal side
};

class EmitterSampler {
 public:
  // Keeps references to the world's point lights, environment and textures (not to the world).
  explicit EmitterSampler(const World& world);

  // True if the scene has no emitting side of positive area and luminance (then sample() must
  // not be called and every pdf_a is 0).
  bool empty() const { return sides_.empty(); }
  size_t side_count() const { return sides_.size(); }
  // Sum over emitting sides of pi * A * Lum(Le) (the weights of the distribution; Le over the patch).
  double total_power() const { return distribution_.total(); }

  // Emitting side from u_select, uniform point on it from (u1, u2), all in [0,1).
  EmitterSample sample(double u_select, float u1, float u2) const;

  // Area density with which sample() produces a point on side (patch, front): pmf / A, or 0 if
  // that side does not emit (the MIS weight of a BRDF-sampled hit on it is then 1).
  // For a side of the sky enclosure it is 0: see environment_pdf_w.
  float pdf_a(size_t patch, bool front) const { return pdf_a_of_side_[side_index(patch, front)]; }
  // Solid-angle density with which sample() produces the sky direction d (unit): pmf(sky) *
  // Environment::pdf(d); 0 without a sky.
  float environment_pdf_w(Vec3 d) const { return env_ ? env_pmf_ * env_->pdf(d) : 0.0f; }

 private:
  // What sample() needs of an emitting side, in one place (no lookups through the mesh).
  struct SideData {
    Vec3 p0, e1, e2;  // the patch's vertex 0 and edges (PatchGeometry)
    Vec3 normal;      // of the emitting side
    Rgb Le;           // the material's (an emission texture's mean)
    float pdf_a = 0;
  };
  const SurfaceTextures* emission_textures_ = nullptr;  // the world's, if some emission is textured
  std::vector<uint32_t> sides_;                         // side indices of the emitting sides, Morton order kept
  std::vector<SideData> side_data_;                     // parallel to sides_
  Distribution1D distribution_;                         // over sides_
  std::vector<float> pdf_a_of_side_;                    // indexed by side_index, 0 for non-emitting sides
  const Environment* env_ = nullptr;                    // the sky (owned by the scene), if it has power
  const std::vector<PointLight>* lights_ = nullptr;     // the world's
  size_t lights_begin_ = SIZE_MAX;                      // their items: lights_begin_ + light index (sides_: UINT32_MAX)
  size_t env_item_ = SIZE_MAX;                          // its item in distribution_ (sides_ holds UINT32_MAX there)
  float env_pmf_ = 0;
};

}  // namespace metrolux
