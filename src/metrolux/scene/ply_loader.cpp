#include "metrolux/scene/ply_loader.h"

#include "metrolux/scene/affine.h"
#include "metrolux/scene/loader_util.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <sstream>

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

size_t ply_type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

// assimp 5.2 reads past the end of a truncated binary PLY (and crashes), so before handing it
// over, walk the element records of a binary body (sizes only, list lengths included) and throw
// if the file ends early. Header problems are left to assimp's own error messages.
void check_binary_ply_length(const std::string& path, const std::string& bytes) {
  size_t header_end = bytes.find("end_header");
  if (bytes.rfind("ply", 0) != 0 || header_end == std::string::npos) return;
  size_t body = bytes.find('\n', header_end);
  if (body == std::string::npos) fail("{}: truncated PLY: nothing after end_header", path);
  ++body;
  struct Property { size_t size = 0, count_size = 0; };  // count_size > 0: a list
  struct Element { std::string name; size_t count = 0; std::vector<Property> props; };
  std::vector<Element> elements;
  std::istringstream header(bytes.substr(0, header_end));
  std::string line, format;
  while (std::getline(header, line)) {
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "format") {
      ls >> format;
    } else if (key == "element") {
      Element e;
      ls >> e.name >> e.count;
      elements.push_back(e);
    } else if (key == "property" && !elements.empty()) {
      std::string type;
      ls >> type;
      Property p;
      if (type == "list") {
        std::string ctype, itype;
        ls >> ctype >> itype;
        p.count_size = ply_type_size(ctype);
        p.size = ply_type_size(itype);
        if (p.count_size == 0 || p.size == 0) return;
      } else {
        p.size = ply_type_size(type);
        if (p.size == 0) return;
      }
      elements.back().props.push_back(p);
    }
  }
  bool little = format == "binary_little_endian", big = format == "binary_big_endian";
  if (!little && !big) return;
  size_t pos = body;
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  for (const auto& e : elements)
    for (size_t i = 0; i < e.count; ++i)
      for (const auto& p : e.props) {
        if (p.count_size == 0) {
          pos += p.size;
        } else {
          if (pos + p.count_size > bytes.size()) pos = bytes.size() + 1;
          else {
            uint64_t n = 0;
            for (size_t b = 0; b < p.count_size; ++b)
              n |= uint64_t(data[pos + (little ? b : p.count_size - 1 - b)]) << (8 * b);
            if (p.count_size == 4 && n > 0xFFFFFFFFull) n = 0;
            pos += p.count_size + size_t(n) * p.size;
          }
        }
        if (pos > bytes.size())
          fail("{}: truncated binary PLY: element '{}' {} of {} ends past the end of the file ({} bytes)", path, e.name,
               i + 1, e.count, bytes.size());
      }
}

}  // namespace

Scene load_ply(const std::string& path) {
  require_readable_file(path, "PLY file");
  check_binary_ply_length(path, read_file_bytes(path));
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
