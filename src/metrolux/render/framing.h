#pragma once
// Where the camera goes when neither the scene nor the command line gives one, and why an image
// came out black.
//
// frame_scene_camera tries candidate cameras in this order and keeps the first one that sees
// mostly FRONT sides (of the 16 x 16 primary rays that hit something, at least half arrive on
// the side a surface's winding normal faces; the sides a loader's normals face are the ones meant
// to be seen, e.g. the inside of a room's walls, the outside of an object):
//   1-4. outside, framing the bounding sphere (frame_camera, fov 40) from +z, -z, +x, -x,
//        looking at the centre c (so an open box is seen through its open side);
//   5-6. inside: on the line through c along z, 90% of the way from c to the +z (then -z) face
//        of the bounds, looking along -z (+z), fov 60 (a closed room).
// If none qualifies, candidate 1 (frame_camera's default view). Uses a temporary Embree BVH.
#include "metrolux/geometry/mesh.h"
#include "metrolux/scene/camera.h"

#include <string>

namespace metrolux {

class World;

struct Framing {
  Camera camera;
  bool interior = false;         // the camera was placed inside the scene (candidates 5-6)
  int candidate = 0;             // 0-based index in the order above
  int hits = 0, front_hits = 0;  // of the chosen camera's test rays
};

Framing frame_scene_camera(const TriangleMesh& mesh, int width, int height);

// For an image that is black everywhere: a sentence saying what the camera sees (32 x 32
// primary rays through `world`): no geometry at all, or only surface sides with no outgoing
// radiance (e.g. the outside of a closed box), with what to try.
std::string diagnose_black_image(const World& world, const Camera& camera);

}  // namespace metrolux
