#pragma once
// Auxiliary images (AOVs) for denoisers such as Intel Open Image Denoise, which take the noisy
// beauty image plus the first-hit albedo and normal (`metrolux render --aov albedo,normal`):
//   albedo  kd + ks with the texel there (kd ⊙ tint.kd + ks ⊙ tint.ks, world/surface_texture.h;
//           clamped to [0, 1] per channel) of the first surface the camera ray hits;
//           0 where the ray misses; an emitter's own reflectance (its kd + ks) as well;
//   normal  the world-space unit shading normal at that point, on the side facing the camera
//           (components in [-1, 1]); 0 where the ray misses;
//   depth   the distance from the eye to that point, in scene units, in all three channels; 0
//           where the ray misses (a guide of the denoiser, image/denoise.h);
//   emission  the emitted radiance Le of that point toward the camera (0 off emitters): where it
//           is > 0 the denoiser leaves the pixel as it is (image/denoise.h DenoiseInput::emission).
// Both are pixel means over `spp` camera samples with the same film and pixel filter as the
// beauty image (render/film.h), so edges are antialiased alike. Deterministic in the seed.
// The direct and indirect AOVs are parts of the image pass (ImagePass::direct_image and the rest
// of compose()) and are made by the render command.
#include "metrolux/image/image.h"
#include "metrolux/render/film.h"
#include "metrolux/scene/camera.h"
#include "metrolux/world/world.h"

namespace metrolux {

enum class FirstHitAov { albedo, normal, depth, emission };

// film.spp samples per pixel (film.passes and time budget are ignored: one pass).
Image render_first_hit_aov(const World& world, const Camera& camera, FirstHitAov aov, FilmOptions film);

// All four (the denoiser's guides), from two films of film.spp samples per pixel instead of four:
// albedo and normal share one film's camera rays, depth and emission the other's; each image is
// exactly render_first_hit_aov's of its kind.
struct FirstHitGuides {
  Image albedo, normal, depth, emission;
};
FirstHitGuides render_first_hit_guides(const World& world, const Camera& camera, FilmOptions film);

}  // namespace metrolux
