#pragma once
// The generators behind make_builtin_scene (scene/builtin.h), one per built-in scene. Each
// returns a complete scene (mesh, materials, camera) that passes clean_mesh with no drops.
#include "metrolux/scene/scene.h"

namespace metrolux::builtin {

// The Cornell box from Cornell's published measurements (mm), open at the front (z = 0).
Scene cornell();
// The paper's test case (§3): a 10 x 3 x 8 m closed room with four columns, a glossy floor, a
// torus-knot "statue" of small high-albedo patches on a pedestal, and a ceiling light in a
// corner behind the camera. ~22k patches at native tessellation.
Scene room();
// Closed unit cube, inward faces, every triangle Le = 1 and kd = 0.5: radiance 2 everywhere.
Scene furnace();
// Closed L-shaped enclosure (three unit cubes), inward faces, kd = 0.5 everywhere, emission only
// on the floor (Le = 1) and on the x = 2 end wall (Le = 2).
Scene furnace_lshape();
// Inward icosphere (radius 1, 1280 triangles), kd = 0.5, Le = 1 on the cap y > 0.5, else 0.
Scene furnace_sphere();

// A 4 x 2.8 x 5 m room lit only by a uniform sky (Rgb 1) through a window opening in the wall
// z = 0, behind the camera (builtin_window_room.cpp). Defaults: the opening is 17% of that wall
// (1.6 x 1.2 m), the wall a ring joined to the room's edges, a box and a cabinet on the floor.
struct WindowRoomOptions {
  float opening_fraction = 0.17f;  // opening area / window wall area, in [1e-4, 0.8]
  bool t_junctions = false;        // the window wall as four rectangles ending on other edges
  bool resting_objects = true;     // a closed box on the floor, a bottomless cabinet at a wall
  bool portal = false;             // a sky portal over the opening (scene/portal.h): "window_room_portal"
};
// The opening's rectangle in the wall z = 0: [x0, x0 + width] x [y0, y0 + height].
struct WindowOpening {
  float x0 = 0, y0 = 0, width = 0, height = 0;
};
WindowOpening window_opening(float fraction);
Scene window_room(const WindowRoomOptions& options);
Scene window_room();  // the defaults

}  // namespace metrolux::builtin
