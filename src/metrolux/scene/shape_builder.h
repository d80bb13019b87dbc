#pragma once
// Procedural geometry for the built-in scenes: oriented quads, watertight voxel-boundary boxes
// (rooms, enclosures, pedestals), cylinders, a torus-knot tube and an icosphere. Every shape is
// appended to one TriangleMesh; with `with_normals` every vertex gets a unit shading normal
// (flat for planar faces, smooth for curved ones).
#include "metrolux/geometry/mesh.h"

#include <functional>
#include <map>
#include <tuple>
#include <vector>

namespace metrolux::shapes {

inline constexpr uint32_t kSkipFace = UINT32_MAX;

class MeshBuilder {
 public:
  explicit MeshBuilder(bool with_normals) : with_normals_(with_normals) {}

  uint32_t vertex(Vec3 p, Vec3 n = {});
  void triangle(uint32_t a, uint32_t b, uint32_t c, uint32_t material);
  // Quad p0 p1 p2 p3 (in order around its rim) as two triangles whose winding normal has a
  // positive dot product with `facing` (the corners are reversed if needed). Flat normals.
  void quad(Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3, uint32_t material, Vec3 facing);

  // The boundary of a union of grid cells. The grid has lattice coordinates xs, ys, zs (cell
  // (i,j,k) spans [xs[i], xs[i+1]] x ...); `inside(i,j,k)` says which cells are solid. Every
  // cell face between an inside cell and an outside cell (or the grid border) is emitted,
  // subdivided into sub x sub quads (2 triangles each), with its winding normal pointing into
  // the inside cell if `inward`, else out of it. Lattice points on shared edges are computed by
  // one function of their integer coordinates, so faces meet bit-exactly (watertight).
  // `material(center, normal)` picks the material of each sub-quad from its centre and unit
  // winding normal; kSkipFace leaves that sub-quad out.
  void voxel_boundary(const std::vector<float>& xs, const std::vector<float>& ys, const std::vector<float>& zs,
                      const std::function<bool(int, int, int)>& inside, int sub, bool inward,
                      const std::function<uint32_t(Vec3, Vec3)>& material);

  // Open cylinder (no caps) around the vertical axis through (cx, cz), y in [y0, y1], outward
  // winding, smooth radial normals; sides x rings quads.
  void cylinder(float cx, float cz, float radius, float y0, float y1, int sides, int rings, uint32_t material);

  // Closed tube of radius `tube` around the (p, q) torus knot
  //   c(t) = scale * ((2 + cos(q t)) cos(p t), (2 + cos(q t)) sin(p t), -sin(q t)) + center,
  // `along` x `around` quads, outward winding, smooth normals. Returns the lowest y of the tube.
  float torus_knot(Vec3 center, float scale, float tube, int p, int q, int along, int around, uint32_t material);

  // Icosphere: the icosahedron with each face split into 4 `levels` times (20 * 4^levels
  // triangles), vertices projected onto the sphere, winding inward or outward. The material of
  // each triangle is material(centroid) and normals are radial (pointing the winding way).
  void icosphere(Vec3 center, float radius, int levels, bool inward, const std::function<uint32_t(Vec3)>& material);

  TriangleMesh& mesh() { return mesh_; }
  TriangleMesh take() { return std::move(mesh_); }

 private:
  bool with_normals_;
  TriangleMesh mesh_;
};

}  // namespace metrolux::shapes
