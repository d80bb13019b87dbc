#pragma once
// 3x4 affine transform (row-major, last column the translation) used by the loaders to place
// meshes in world space: points, directions and normals (inverse transpose), and composition.
#include "metrolux/geometry/mesh.h"
#include "metrolux/math/vec.h"

#include <array>
#include <utility>

namespace metrolux {

struct Affine {
  // m[r][c], rows 0..2, columns 0..3 (column 3 = translation).
  std::array<std::array<double, 4>, 3> m{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}};

  static Affine translate(Vec3 t) {
    Affine a;
    a.m[0][3] = t.x;
    a.m[1][3] = t.y;
    a.m[2][3] = t.z;
    return a;
  }
  static Affine scale(Vec3 s) {
    Affine a;
    a.m[0][0] = s.x;
    a.m[1][1] = s.y;
    a.m[2][2] = s.z;
    return a;
  }
  // Rotation by angle_deg (right-handed, counter-clockwise looking down the axis) about a
  // (non-zero) axis through the origin (Rodrigues' formula).
  static Affine rotate_deg(Vec3 axis, double angle_deg) {
    double len = std::sqrt(double(axis.x) * axis.x + double(axis.y) * axis.y + double(axis.z) * axis.z);
    double x = axis.x / len, y = axis.y / len, z = axis.z / len;
    double t = angle_deg * std::numbers::pi / 180.0, c = std::cos(t), s = std::sin(t), k = 1 - c;
    Affine a;
    a.m[0] = {c + x * x * k, x * y * k - z * s, x * z * k + y * s, 0};
    a.m[1] = {y * x * k + z * s, c + y * y * k, y * z * k - x * s, 0};
    a.m[2] = {z * x * k - y * s, z * y * k + x * s, c + z * z * k, 0};
    return a;
  }
  // Rotation by a unit quaternion (x, y, z, w), as glTF stores it.
  static Affine quaternion(double x, double y, double z, double w) {
    Affine a;
    a.m[0] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w), 0};
    a.m[1] = {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w), 0};
    a.m[2] = {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y), 0};
    return a;
  }

  // this * o (apply o first).
  Affine operator*(const Affine& o) const {
    Affine r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) {
        double v = (j == 3 ? m[i][3] : 0.0);
        for (int k = 0; k < 3; ++k) v += m[i][k] * o.m[k][j];
        r.m[i][j] = v;
      }
    return r;
  }

  Vec3 point(Vec3 p) const {
    return {float(m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3]),
            float(m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3]),
            float(m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3])};
  }
  Vec3 vector(Vec3 v) const {
    return {float(m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z), float(m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z),
            float(m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z)};
  }
  double determinant() const {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  }
  // Normal transform: the cofactor matrix (inverse transpose times the determinant), so it also
  // works for singular transforms; the result is not normalised.
  Vec3 normal(Vec3 n) const {
    auto c = [&](int r0, int c0, int r1, int c1) { return m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]; };
    double cof[3][3] = {{c(1, 1, 2, 2), -c(1, 0, 2, 2), c(1, 0, 2, 1)},
                        {-c(0, 1, 2, 2), c(0, 0, 2, 2), -c(0, 0, 2, 1)},
                        {c(0, 1, 1, 2), -c(0, 0, 1, 2), c(0, 0, 1, 1)}};
    return {float(cof[0][0] * n.x + cof[0][1] * n.y + cof[0][2] * n.z),
            float(cof[1][0] * n.x + cof[1][1] * n.y + cof[1][2] * n.z),
            float(cof[2][0] * n.x + cof[2][1] * n.y + cof[2][2] * n.z)};
  }
  bool is_identity() const {
    Affine id;
    return m == id.m;
  }
};

// Transforms the mesh in place: positions as points, normals with the cofactor matrix
// (renormalised). A mirroring transform (negative determinant) also swaps two corners of every
// triangle so that the winding (and with it the emitting side) stays the transformed front side.
inline void transform_mesh(TriangleMesh& mesh, const Affine& xf) {
  if (xf.is_identity()) return;
  for (auto& p : mesh.positions) p = xf.point(p);
  for (auto& n : mesh.normals) {
    Vec3 t = xf.normal(n);
    float len = length(t);
    n = len > 0 ? t / len : t;
  }
  if (xf.determinant() < 0)
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
}

}  // namespace metrolux
