#include "metrolux/scene/ply_loader.h"

#include "metrolux/scene/affine.h"
#include "metrolux/scene/loader_util.h"
#include "metrolux/scene/ply_check.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

namespace metrolux {
namespace {

Affine to_affine(const aiMatrix4x4& a) {
  Affine m;
  const ai_real* rows[3] = {a[0], a[1], a[2]};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m.m[r][c] = rows[r][c];
  return m;
}

void collect(const aiScene* ai, const aiNode* node, const Affine& parent, TriangleMesh& out,
             size_t& skipped_primitives) {
  Affine world = parent * to_affine(node->mTransformation);
  for (unsigned k = 0; k < node->mNumMeshes; ++k) {
    const aiMesh* m = ai->mMeshes[node->mMeshes[k]];
    TriangleMesh part;
    part.positions.reserve(m->mNumVertices);
    for (unsigned i = 0; i < m->mNumVertices; ++i)
      part.positions.push_back({m->mVertices[i].x, m->mVertices[i].y, m->mVertices[i].z});
    if (m->HasNormals())
      for (unsigned i = 0; i < m->mNumVertices; ++i)
        part.normals.push_back({m->mNormals[i].x, m->mNormals[i].y, m->mNormals[i].z});
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices != 3) {
        ++skipped_primitives;
        continue;
      }
      part.triangles.push_back({face.mIndices[0], face.mIndices[1], face.mIndices[2]});
    }
    part.material_ids.assign(part.triangles.size(), 0);
    transform_mesh(part, world);
    out.append(part, 0);
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) collect(ai, node->mChildren[c], world, out, skipped_primitives);
}

}  // namespace

Scene load_ply(const std::string& path) {
  require_readable_file(path, "PLY file");
  check_ply(path, read_file_bytes(path));  // assimp crashes or hangs on malformed PLY
  Assimp::Importer importer;
  const aiScene* ai = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (!ai || !ai->mRootNode || (ai->mFlags & AI_SCENE_FLAGS_INCOMPLETE))
    fail("{}: cannot read PLY (malformed or truncated file): {}", path, importer.GetErrorString());
  Scene scene;
  scene.name = path;
  size_t skipped = 0;
  collect(ai, ai->mRootNode, Affine{}, scene.mesh, skipped);
  if (skipped > 0) log::warn("{}: ignored {} point/line primitives (only triangles are rendered)", path, skipped);
  if (scene.mesh.triangles.empty()) fail("{}: PLY has no triangles (empty mesh)", path);
  scene.materials.push_back(default_material());
  return scene;
}

}  // namespace metrolux
