#pragma once
// The patch-solution preview: what the radiance state alone looks like from the camera. One
// primary ray per sample through the pixel (the centre for spp = 1, jittered uniformly inside
// the pixel for spp > 1); a hit on a patch side shows that side's direction-independent radiance
// Le + Ld (RadianceState::main_radiance) interpolated smoothly over the mesh
// (render/vertex_radiance.h); a miss is black. No per-pixel direct light and no glossy term:
// this is not the image pass of docs/DESIGN.md §8, it is an honest picture of the patch solution.
#include "metrolux/image/image.h"
#include "metrolux/render/vertex_radiance.h"
#include "metrolux/scene/camera.h"
#include "metrolux/solver/radiance_state.h"

#include <atomic>
#include <cstdint>
#include <functional>

namespace metrolux {

struct PatchViewOptions {
  int spp = 1;                                // samples per pixel, >= 1
  uint64_t seed = 1;                          // jitter of pixel (x, y) comes from Rng(seed, y * width + x)
  int threads = 0;                            // 0: all hardware threads
  bool smooth = true;                         // false: flat per-patch values (no interpolation)
  const std::atomic<bool>* cancel = nullptr;  // set -> stop after the current rows
  std::function<void(double)> on_progress;    // fraction of rows done, from the calling thread
};

struct PatchViewStats {
  long long rays = 0;
  double seconds = 0;
  bool interrupted = false;  // rows not rendered are black
};

// Smooth radiance Le + Ld of both sides of every patch of the state's world.
VertexRadiance vertex_radiance_of(const RadianceState& state, float crease_angle_deg = kDefaultCreaseAngleDeg);

// Renders camera.width x camera.height pixels (mean over spp samples of the radiance seen).
// Throws metrolux::Error if spp < 1 or the camera size is not positive.
Image render_patch_view(const World& world, const Camera& camera, const RadianceState& state,
                        const VertexRadiance& radiance, const PatchViewOptions& options,
                        PatchViewStats* stats = nullptr);

}  // namespace metrolux
