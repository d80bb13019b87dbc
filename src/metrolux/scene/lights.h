#pragma once
// Light sources a user adds to a scene that has none of its own (`--sky`, `--light`, the JSON
// scene's "sky" and "emitters"), and the checks that explain a scene that cannot be lit.
//
// Both sources are ordinary emitting geometry, so the solver, the image pass and the path tracer
// all see exactly the same light (docs/DESIGN.md §2.5: diffuse emission Le from the front side):
//   quad light     two triangles corner, corner+e1, corner+e1+e2, corner+e2; emits from the side
//                  cross(e1, e2) points to (both sides if two_sided); kd as given (default 0).
//   sky            an environment (scene/environment.h; uniform radiance L, an HDR image, a sun):
//                  an icosphere (320 triangles) enclosing
//                  the scene (and a given camera position), winding inward, emitting L inward,
//                  reflecting nothing (kd = ks = 0). Every ray that leaves the scene hits it and
//                  finds the environment's radiance of its direction (L for a uniform sky, so a
//                  convex diffuse object alone under it has outgoing radiance kd * L exactly). Its triangles are never
//                  subdivided (Scene::unsplit_materials), so it does not take patches from the scene.
#include "metrolux/scene/scene.h"

#include <string>
#include <vector>

namespace metrolux {

inline constexpr const char* kSkyMaterialName = "sky";

// Appends a quad emitter with its own material `name`; returns that material's id. Throws
// Error naming `name` if the quad is degenerate (e1 x e2 == 0) or Le is negative or not finite
// (zero is allowed: a light switched off).
uint32_t add_quad_light(Scene& scene, Vec3 corner, Vec3 e1, Vec3 e2, Rgb Le, const std::string& name,
                        bool two_sided = false, Rgb kd = Rgb(0.0f));

// The Environment of the scene's sky (scene.sky, sky_image, sky_rotate_deg, sky_scale, sun;
// scene/environment.h). Throws Error naming the scene (or the image file) if it is black or a
// part of it is invalid.
std::shared_ptr<const Environment> make_environment(const Scene& scene);

// Turns the scene's sky (if it has one, Scene::has_sky, and it is not yet added) into the
// enclosure described above, around the bounds of the scene's other geometry and `also_enclose`
// (e.g. the camera eye), and sets scene.environment, sky_material, sky_center and
// sky_clear_radius. The enclosure emits the environment's radiance by direction: a ray that
// meets it along d finds environment.radiance(d) (docs/DESIGN.md §2.6); its material's Le is the
// environment's mean radiance (what reports show). Does nothing if the scene has no sky or the
// enclosure exists. Returns true if it added it.
bool add_sky_enclosure(Scene& scene, const std::vector<Vec3>& also_enclose = {});

// The names of the emitting materials none of whose emitting sides has any scene geometry in
// front of it (every vertex lies on or behind the plane of each emitting triangle of that
// material, on its emitting side): their light can reach nothing.
std::vector<std::string> emitters_facing_away(const Scene& scene);

// True if some material with emission is used by a triangle.
bool has_emitter(const Scene& scene);

// The sentence that says how to light a scene without emitters (names --sky and --light).
std::string how_to_add_light();

// Throws Error naming the scene if it has neither an emitter nor a sky (with how_to_add_light()),
// or if every emitter faces away from the rest of the scene and there is no sky; otherwise logs a
// warning naming the emitters that face away.
void check_scene_lighting(const Scene& scene);

}  // namespace metrolux
