#pragma once
// PLY loading (ASCII and binary) via assimp with aiProcess_Triangulate |
// aiProcess_JoinIdenticalVertices. PLY carries no materials: every triangle gets
// default_material() (diffuse grey kd 0.75, no emission). Per-vertex normals are kept if the
// file has them. Node transforms of the imported assimp scene graph are applied.
#include "metrolux/scene/scene.h"

#include <string>

namespace metrolux {

// Throws Error naming the file if it is missing, unreadable, malformed/truncated (assimp's
// message is included) or has no triangles. The mesh is not yet cleaned.
Scene load_ply(const std::string& path);

}  // namespace metrolux
