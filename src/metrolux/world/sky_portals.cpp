#include "metrolux/world/sky_portals.h"

#include "metrolux/math/frame.h"
#include "metrolux/math/sampling.h"

#include <algorithm>
#include <cmath>

namespace metrolux {

SkyPortals::SkyPortals(std::vector<PortalFrame> portals, std::vector<Face> faces)
    : portals_(std::move(portals)), faces_(std::move(faces)) {
  for (const PortalFrame& f : portals_) {
    cdf_.push_back(total_area_);
    total_area_ += f.area;
  }
  for (double& c : cdf_) c /= total_area_;
}

SkyPortals::PortalFrame SkyPortals::frame_of(Vec3 corner, Vec3 e1, Vec3 e2, Vec3 n_in) {
  PortalFrame f;
  f.corner = corner;
  f.e1 = e1;
  f.e2 = e2;
  const Vec3 n = cross(e1, e2);
  f.area = length(n);
  f.n_in = dot(n, n_in) >= 0 ? n / f.area : -n / f.area;
  // a = dot(q, g1) with g1 perpendicular to e2 in the plane and dot(e1, g1) = 1; the same for b.
  const Vec3 p1 = cross(e2, n), p2 = cross(n, e1);
  f.g1 = p1 / dot(e1, p1);
  f.g2 = p2 / dot(e2, p2);
  return f;
}

size_t SkyPortals::pick(double u, double& ur) const {
  const size_t k = static_cast<size_t>(std::upper_bound(cdf_.begin(), cdf_.end(), u) - cdf_.begin()) - 1;
  const double lo = cdf_[k], hi = k + 1 < cdf_.size() ? cdf_[k + 1] : 1.0;
  ur = std::clamp((u - lo) / (hi - lo), 0.0, std::nextafter(1.0, 0.0));
  return k;
}

namespace {
Vec3 mirror(Vec3 d, Vec3 n) { return d - n * (2.0f * dot(d, n)); }
}  // namespace

bool SkyPortals::sample_direction(size_t k, float u3, float u4, float pe, const Environment& env, Vec3& w) const {
  const Vec3 n = portals_[k].n_in;
  if (u3 < pe) {
    float pdf = 0;
    const Vec3 d = env.sample(u3 / pe, u4, pdf);
    if (!(pdf > 0)) return false;
    w = dot(d, n) < 0 ? -d : -mirror(d, n);  // toward the interior
  } else {
    const float r = (u3 - pe) / (1.0f - pe);
    w = Frame(n).to_world(sample_cosine_hemisphere(std::min(r, 0.99999994f), u4));
  }
  return dot(w, n) > 0 && is_finite(w);
}

float SkyPortals::direction_pdf(size_t k, Vec3 w, float pe, const Environment& env) const {
  const Vec3 n = portals_[k].n_in;
  const float c = dot(w, n);
  if (!(c > 0)) return 0.0f;
  float pdf = (1.0f - pe) * c * kInvPi;
  if (pe > 0) pdf += pe * (env.pdf(-w) + env.pdf(mirror(-w, n)));
  return pdf;
}

bool SkyPortals::crosses(size_t k, Vec3 y, Vec3 w) const {
  const PortalFrame& f = portals_[k];
  const float c = dot(w, f.n_in);
  if (!(c > 0)) return false;
  const float t = dot(f.corner - y, f.n_in) / c;
  if (!(t > 0)) return false;
  const Vec3 q = y + w * t - f.corner;
  const float a = dot(q, f.g1), b = dot(q, f.g2);
  return a >= 0 && a <= 1 && b >= 0 && b <= 1;
}

bool SkyPortals::segment_crosses_any(Vec3 y, Vec3 w, float t_max) const {
  for (const PortalFrame& f : portals_) {
    const float c = dot(w, f.n_in);
    if (c == 0) continue;
    const float t = dot(f.corner - y, f.n_in) / c;
    if (!(t > 0 && t < t_max)) continue;
    const Vec3 q = y + w * t - f.corner;
    const float a = dot(q, f.g1), b = dot(q, f.g2);
    if (a >= 0 && a <= 1 && b >= 0 && b <= 1) return true;
  }
  return false;
}

double SkyPortals::density(Vec3 y, Vec3 w, float cos_y, float pe, const Environment& env, size_t known) const {
  if (portals_.empty() || !(cos_y > 0)) return 0.0;
  double sum = 0;
  for (size_t k = 0; k < portals_.size(); ++k) {
    if (k != known && !crosses(k, y, w)) continue;
    const float c = dot(w, portals_[k].n_in);
    if (!(c > 0)) continue;
    sum += static_cast<double>(cos_y) / c * direction_pdf(k, w, pe, env);
  }
  return sum / total_area_;
}

const SkyPortals::Face* SkyPortals::enclosure_exit(Vec3 p, Vec3 dir, Vec3& y) const {
  // A convex enclosure: the line leaves it through the face it meets first among those it
  // travels out of.
  float best = std::numeric_limits<float>::infinity();
  const Face* hit = nullptr;
  for (const Face& f : faces_) {
    const float c = dot(f.n_out, dir);
    if (!(c > 0)) continue;
    const float t = (f.d - dot(f.n_out, p)) / c;
    if (t < best) {
      best = t;
      hit = &f;
    }
  }
  if (!hit || !(best > 0) || !std::isfinite(best)) return nullptr;
  y = p + dir * best;
  return hit;
}

}  // namespace metrolux
