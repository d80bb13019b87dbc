// Reference caster for tests: every ray against every triangle, Möller–Trumbore (1997) in double
// precision with inclusive edges, so rays through shared edges and vertices are not lost.
#include "metrolux/raycast/ray_check.h"
#include "metrolux/raycast/raycaster.h"

namespace metrolux {
namespace {

struct Dvec {
  double x, y, z;
};
Dvec to_d(Vec3 v) { return {v.x, v.y, v.z}; }
Dvec sub(Dvec a, Dvec b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double ddot(Dvec a, Dvec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Dvec dcross(Dvec a, Dvec b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

class BruteForceCaster final : public RayCaster {
 public:
  explicit BruteForceCaster(const TriangleMesh& mesh) : mesh_(mesh) {}

  bool intersect(const Ray& ray, Hit& hit) const override {
    if (!ray_is_castable(ray)) return false;
    double best_t = ray.tfar;
    uint32_t best = UINT32_MAX;
    double best_u = 0, best_v = 0;
    for (size_t i = 0; i < mesh_.triangle_count(); ++i) {
      double t, u, v;
      if (i != ray.skip && hit_triangle(ray, i, t, u, v) && t < best_t) {
        best_t = t;
        best = static_cast<uint32_t>(i);
        best_u = u;
        best_v = v;
      }
    }
    if (best == UINT32_MAX) return false;
    hit.prim = best;
    hit.t = static_cast<float>(best_t);
    hit.b1 = static_cast<float>(best_u);
    hit.b2 = static_cast<float>(best_v);
    hit.front = dot(ray.dir, mesh_.cross_normal(best)) < 0.0f;
    return true;
  }

  bool occluded(const Ray& ray) const override {
    if (!ray_is_castable(ray)) return false;
    for (size_t i = 0; i < mesh_.triangle_count(); ++i) {
      double t, u, v;
      if (i != ray.skip && hit_triangle(ray, i, t, u, v) && t < ray.tfar) return true;
    }
    return false;
  }

 private:
  // Hit with tnear < t (t < tfar is left to the caller); (u, v) are the weights of vertices 1, 2.
  bool hit_triangle(const Ray& ray, size_t tri, double& t, double& u, double& v) const {
    Dvec p0 = to_d(mesh_.vertex(tri, 0)), p1 = to_d(mesh_.vertex(tri, 1)), p2 = to_d(mesh_.vertex(tri, 2));
    Dvec o = to_d(ray.org), d = to_d(ray.dir);
    Dvec e1 = sub(p1, p0), e2 = sub(p2, p0);
    Dvec pv = dcross(d, e2);
    double det = ddot(e1, pv);
    if (det == 0.0) return false;
    double inv = 1.0 / det;
    Dvec tv = sub(o, p0);
    u = ddot(tv, pv) * inv;
    if (u < 0.0 || u > 1.0) return false;
    Dvec qv = dcross(tv, e1);
    v = ddot(d, qv) * inv;
    if (v < 0.0 || u + v > 1.0) return false;
    t = ddot(e2, qv) * inv;
    return t > ray.tnear;
  }

  const TriangleMesh& mesh_;
};

}  // namespace

std::unique_ptr<RayCaster> make_brute_force_caster(const TriangleMesh& mesh) {
  return std::make_unique<BruteForceCaster>(mesh);
}

}  // namespace metrolux
