#pragma once
// Built-in scenes generated in code (no file needed): cornell (default), room, furnace, and
// the analytic enclosures the solver tests use. Details in builtin_scenes.h.
//   cornell         Cornell's measured box (mm), open front, light (17,12,4), 32 triangles.
//   room            the paper's §3 test case: closed 10x3x8 m room, 4 columns, glossy floor,
//                   torus-knot statue (albedo 0.8) on a pedestal, light in a corner behind the
//                   camera; 22,328 patches at native tessellation.
//   furnace         closed unit cube, inward, Le = 1, kd = 0.5 everywhere (432 triangles):
//                   radiance Le / (1 - rho) = 2 everywhere.
//   furnace_lshape  closed L-shaped enclosure of three unit cubes, inward, kd = 0.5; Le = 1 on
//                   the floor (3 m^2), Le = 2 on the x = 2 end wall (1 m^2), 0 elsewhere (448
//                   triangles). Emitted power pi * (3 + 2) = 5 pi; absorbed must equal it.
//   furnace_sphere  inward icosphere (r = 1, 1280 triangles), kd = 0.5, Le = 1 on the cap
//                   y > 0.5. For an exact sphere every form factor F_ij = A_j / A, so
//                   L_i = Le_i + rho / (1 - rho) * mean_A(Le) = Le_i + mean_A(Le) (~0.25); the
//                   faceted sphere obeys this only approximately (to a few per cent).
#include "metrolux/scene/scene.h"

#include <string>
#include <vector>

namespace metrolux {

std::vector<std::string> builtin_scene_names();
bool is_builtin_scene(const std::string& name);
// Throws metrolux::Error listing the known names if `name` is not one of them.
Scene make_builtin_scene(const std::string& name);

}  // namespace metrolux
