#pragma once
// The sky's portals as the solver shoots through them (docs/DESIGN.md §2.9): each portal's frame
// with its normal turned into the interior (World::build_portals finds which side that is), the
// choice of a portal by area and of a point on it, the directions that enter through it (the
// environment/cosine mixture of §2.6, restricted to the inward hemisphere), and the densities of
// all of that expressed at the sky enclosure, where a portal ray is traced back to start.
#include "metrolux/math/vec.h"
#include "metrolux/scene/environment.h"

#include <cstdint>
#include <vector>

namespace metrolux {

class SkyPortals {
 public:
  struct PortalFrame {
    Vec3 corner, e1, e2;  // the parallelogram corner + a e1 + b e2, a, b in [0,1]
    Vec3 n_in;            // unit normal toward the interior
    Vec3 g1, g2;          // dual vectors: a = dot(q - corner, g1), b = dot(q - corner, g2) in the plane
    float area = 0;
  };
  // One face of the (convex) sky enclosure: dot(n_out, x) = d on it, n_out pointing away from the
  // scene; `patch` its patch id, `side` the side index (world.h side_index) that faces the scene.
  struct Face {
    Vec3 n_out;
    float d = 0;
    uint32_t patch = 0;
    uint32_t side = 0;
  };

  SkyPortals() = default;
  // `portals` (n_in already oriented) and the enclosure's faces.
  SkyPortals(std::vector<PortalFrame> portals, std::vector<Face> faces);
  static PortalFrame frame_of(Vec3 corner, Vec3 e1, Vec3 e2, Vec3 n_in);

  bool empty() const { return portals_.empty(); }
  size_t size() const { return portals_.size(); }
  const PortalFrame& portal(size_t k) const { return portals_[k]; }
  double total_area() const { return total_area_; }

  // The portal u chooses by area, u rescaled to a fresh uniform number in ur.
  size_t pick(double u, double& ur) const;
  // A direction entering through portal k from (u3, u4): u3 < pe takes -d, d ~ env.sample
  // (mirrored through the portal's plane if it would leave), else the cosine about n_in.
  // False if it gives none (a black environment, a direction in the plane).
  bool sample_direction(size_t k, float u3, float u4, float pe, const Environment& env, Vec3& w) const;
  // sample_direction's density per unit solid angle for w (0 if w does not enter):
  // (1 - pe) cos/pi + pe (pdf_env(-w) + pdf_env(mirror(-w))).
  float direction_pdf(size_t k, Vec3 w, float pe, const Environment& env) const;
  // True if the line y + t w, t > 0, crosses portal k entering (dot(w, n_in) > 0).
  bool crosses(size_t k, Vec3 y, Vec3 w) const;
  // True if the segment y + t w, 0 < t < t_max, crosses any portal in either direction.
  bool segment_crosses_any(Vec3 y, Vec3 w, float t_max) const;
  // The density per unit area at y (cos_y = w's cosine there) and unit solid angle with which
  // the portal shots (a portal by area, a uniform point, sample_direction) give the line through
  // y along w: the sum over the portals it crosses entering of
  // (1/A_total) (cos_y / cos_k) direction_pdf(k) (a uniform point on the portal, projected
  // along w onto the enclosure: cos_y / cos_k per unit area there). Portal `known` counts as crossed without the
  // test (the portal a shot was made through: no rounding at its rim).
  double density(Vec3 y, Vec3 w, float cos_y, float pe, const Environment& env, size_t known = SIZE_MAX) const;
  // Where the line from p (inside the enclosure) along dir leaves it: the face and the point y on
  // it. Null if no face is found (dir not finite).
  const Face* enclosure_exit(Vec3 p, Vec3 dir, Vec3& y) const;

 private:
  std::vector<PortalFrame> portals_;
  std::vector<double> cdf_;  // by area, cdf_[k] = sum of the areas before k / total
  std::vector<Face> faces_;
  double total_area_ = 0;
};

}  // namespace metrolux
