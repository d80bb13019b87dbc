// Buried regions at contacts (open_area.h).
//
// THE LEAK. A patch is one finite element with one radiance per side (paper §2.4, docs/DESIGN.md
// §3). When an object rests on it — a box on a single-quad floor — part of the patch lies under
// the object. Rays reach only its open part, but the basic method (paper §2.1, docs/DESIGN.md §4)
// divides what arrives by the whole area A_i (the receiver normalisation in I and E, §4), so the
// open part comes out dark by the buried fraction; and as a source the patch shoots its power
// pi A_i (Le + Ld) from uniform points y on the whole triangle, so the rays from the buried part
// go into the object's interior and are lost. The faces around the contact come out 10-20% dark.
//
// THE METHOD. Each side s of a patch is given an open part O_s (a union of sub-cells of the
// patch) and both roles use O_s instead of the triangle:
//   source:   the power in the CDF is pi |O_s| (Le + Ld); y stays uniform on the triangle (density
//             1/A_j) and a y outside O_s contributes nothing, so the estimator is unbiased for the
//             light leaving O_s and every valid sample is what it was (BasicMethod::map);
//   receiver: a hit outside O_s is dropped and the estimate is normalised by |O_s|, so Ld_s is
//             the mean radiance of the open part (what the camera sees there).
// Where nothing is buried O_s is the whole triangle and the solver is the one of §3-5 exactly:
// the same CDF, the same samples, the same estimates (the furnace results do not change).
//
// WHAT IS BURIED. A point p on side s is buried if it lies inside a region that light cannot
// enter. The test does not trust the mesh's winding (users' meshes are inconsistent) and uses
// connectivity, a winding made consistent, and the first hits of a few probe rays:
//   - Components: triangles joined through shared edges (positions welded bit-exactly, as in
//     tessellation), except across an edge where two coplanar triangles fold onto each other or
//     face opposite ways among more than two: those are coincident surfaces of two objects (a
//     box's bottom on the floor), not one surface. Closed: every edge has two of its triangles.
//   - A closed component C bounds a volume. An open component C whose boundary edges all lie in
//     one plane P bounds, for the points on P (a floor under a box without a bottom face, its rim
//     resting on the floor), the volume closed by the cap in P.
//   - Orientation: the winding is propagated through the component's edges (two triangles on an
//     edge, run in opposite directions) and the sign of the enclosed volume (the divergence
//     theorem, about a point of P for the open case so that the cap adds nothing) says which side
//     is outside. A component that cannot be oriented (non-manifold, non-orientable, in pieces)
//     buries nothing.
//   - A component lights its inside if it emits or if an emitter lies within its bounds: a
//     room with its lamp is a closed surface too, and its inside is open. Only unlit ones bury.
//   - The side of a closed unlit component's own triangles that faces into its volume is buried
//     whole, without probes (the inside faces of a closed box).
//   - A probe ray from p proves p buried if its first hit is on the inner side of an unlit
//     component that bounds a volume for p: a ray that first meets a closed surface from inside
//     started inside it. From outside every object this cannot happen, so nothing near an
//     object is buried. p is buried if a quarter of `probes` rays into side s's hemisphere
//     (cosine-distributed, stratified, fixed per cell) prove it and none escapes the scene. A
//     quarter and not all: rays toward a face that coincides with another surface (a box's
//     bottom on the floor, its back against the wall) may be reported on either, and the other
//     one belongs to the room. The test stops at the first escape or when enough have proved
//     it, and only triangles within the bounds of a component that buries are probed at all.
// A thin single-sided panel bounds no volume, so nothing near it is buried and both its sides
// stay lit; a coincident duplicate of the same material is dropped by clean_mesh, a rug lying on
// the floor bounds no volume, so neither buries the other. The floor and the inside of a table
// leg, the wall behind a box, the inside faces of a closed box: buried.
//
// SUB-CELLS. A patch is cut into n x n congruent sub-triangles of its barycentric grid (n from
// its area: one cell for patches below total area / cell_budget, up to max_cells_per_edge per
// edge for a large floor) and each cell is classified at its centroid; |O_s| = open cells / n^2
// of the area. Sides with every cell open keep no mask.
#include "metrolux/world/open_area.h"

#include "metrolux/util/capacity_bytes.h"

#include "metrolux/geometry/position_key.h"
#include "metrolux/math/frame.h"
#include "metrolux/math/sampling.h"
#include "metrolux/util/disjoint_sets.h"
#include "metrolux/util/timer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <array>
#include <numeric>
#include <span>
#include <unordered_map>

namespace metrolux {
namespace {

struct Component {
  Bounds box;
  bool closed = true;
  bool lit = false;
  bool orientable = true;   // every edge has at most two of its triangles, consistently wound
  bool rim_planar = false;  // open, with every boundary edge in the plane dot(rim_n, x) = rim_d
  Vec3 rim_n{};
  float rim_d = 0;
  bool buries = false;  // unlit, orientable, closed or rim_planar, with a volume
};

// Plane through a point set if all of it lies within eps of one plane.
bool fit_plane(const std::vector<Vec3>& pts, float eps, Vec3& n, float& d) {
  if (pts.size() < 3) return false;
  const Vec3 o = pts[0];
  Vec3 a = o;
  for (const Vec3& q : pts)
    if (dot(q - o, q - o) > dot(a - o, a - o)) a = q;
  Vec3 best{};
  float best_len = 0;
  for (const Vec3& q : pts) {
    const Vec3 c = cross(a - o, q - o);
    if (length(c) > best_len) {
      best_len = length(c);
      best = c;
    }
  }
  if (!(best_len > 0) || !(best_len > eps * length(a - o))) return false;
  n = best / best_len;
  d = dot(n, o);
  for (const Vec3& q : pts)
    if (std::abs(dot(n, q) - d) > eps) return false;
  return true;
}

uint64_t mix(uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ULL;
  x ^= x >> 33;
  return x;
}

int words_for(int n) { return (2 * n * n + 63) / 64; }

bool overlap(const Bounds& a, const Bounds& b) {
  return a.lo.x <= b.hi.x && b.lo.x <= a.hi.x && a.lo.y <= b.hi.y && b.lo.y <= a.hi.y && a.lo.z <= b.hi.z &&
         b.lo.z <= a.hi.z;
}

class Classifier {
 public:
  Classifier(const TriangleMesh& mesh, const RayCaster& caster, const std::vector<bool>& emits, float scale,
             const OpenAreaOptions& options)
      : mesh_(mesh), caster_(caster), scale_(scale), options_(options) {
    plane_eps_ = 1e-4f * scale;
    build_components(emits);
    build_grid();
  }

  size_t component_count() const { return comps_.size(); }
  size_t closed_count() const {
    return static_cast<size_t>(
        std::count_if(comps_.begin(), comps_.end(), [](const Component& c) { return c.closed; }));
  }

  // The side of triangle t that faces into its own component's volume, if that component is
  // closed and buries: that side is wholly buried (no light reaches the inside of a closed
  // unlit surface). -1 if none; else 0 (front) or 1 (back).
  int inner_side(size_t t) const {
    const Component& c = comps_[comp_of_[t]];
    if (!c.buries || !c.closed) return -1;
    return flip_[t] ? 0 : 1;  // the outward normal is the winding normal unless flipped
  }

  // True if some component that buries, other than t's own closed one, overlaps triangle t's
  // bounds: else nothing of t's outer side (or of any side of t) is buried.
  bool may_be_buried(size_t t) const {
    if (grid_n_ == 0) return false;
    Bounds b;
    for (int v = 0; v < 3; ++v) b.extend(mesh_.vertex(t, v));
    const Vec3 pad{plane_eps_, plane_eps_, plane_eps_};
    b.lo = b.lo - pad;
    b.hi = b.hi + pad;
    int lo[3], hi[3];
    grid_range(b, lo, hi);
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) {
          const size_t cell = (static_cast<size_t>(z) * grid_n_ + y) * grid_n_ + x;
          for (uint32_t k = grid_start_[cell]; k < grid_start_[cell + 1]; ++k) {
            const uint32_t id = grid_items_[k];
            const Component& c = comps_[id];
            if (id == comp_of_[t] && c.closed) continue;  // its inner side: inner_side()
            if (overlap(b, c.box) && (c.closed || plane_matches(c, t))) return true;
          }
        }
    return false;
  }

  // True if the point at barycentrics (b1, b2) of triangle t is buried on the side whose normal
  // is n_side; `rays` counts the probes cast. `stream` decorrelates the probe directions.
  bool buried(size_t t, Vec3 n_geom, Vec3 n_side, float b1, float b2, uint64_t stream, long long& rays) const {
    const Vec3 p0 = mesh_.vertex(t, 0);
    const Vec3 p = p0 + (mesh_.vertex(t, 1) - p0) * b1 + (mesh_.vertex(t, 2) - p0) * b2;
    const Vec3 org = offset_origin(p, n_geom, n_side, scale_);
    const Frame frame(n_side);
    const uint64_t h = mix(stream);
    const float r1 = static_cast<float>(h >> 40) * 0x1p-24f, r2 = static_cast<float>((h >> 16) & 0xffffff) * 0x1p-24f;
    const int k_probes = std::max(1, options_.probes);
    const int needed = std::max(1, (k_probes + 3) / 4);
    int proofs = 0;
    for (int k = 0; k < k_probes; ++k) {
      // Stratified in u1, a golden-ratio lattice in u2, rotated per cell.
      const float u1 = std::min((static_cast<float>(k) + r1) / static_cast<float>(k_probes), 0.99999994f);
      float u2 = static_cast<float>(k) * 0.61803398875f + r2;
      u2 -= std::floor(u2);
      const Vec3 dir = frame.to_world(sample_cosine_hemisphere(u1, u2));
      ++rays;
      Hit hit;
      if (!caster_.intersect(Ray{org, dir}, hit)) return false;  // escapes: open
      if (proves_inside(t, hit) && ++proofs >= needed) return true;
      if (proofs + (k_probes - k - 1) < needed) return false;
    }
    return false;
  }

 private:
  // The ray from a point of triangle t arrived at `hit` on the inner side of a component that
  // buries t: the point lies inside it.
  bool proves_inside(size_t t, const Hit& hit) const {
    const Component& c = comps_[comp_of_[hit.prim]];
    if (!c.buries || !(c.closed || plane_matches(c, t))) return false;
    return hit.front == (flip_[hit.prim] != 0);  // arrived against the outward normal
  }

  bool plane_matches(const Component& c, size_t t) const {
    if (!c.rim_planar) return false;
    for (int v = 0; v < 3; ++v)
      if (std::abs(dot(c.rim_n, mesh_.vertex(t, v)) - c.rim_d) > plane_eps_) return false;
    return true;
  }

  // Triangles t1 and t2 share the edge `key` but belong to two coincident surfaces, not to one
  // surface bending at the edge: they are coplanar and either folded onto each other (third
  // vertices on the same side of the edge) or, where more than two triangles meet at the edge,
  // facing opposite ways (a box's bottom lying on the floor, after tessellation gave both a
  // common edge). Such triangles are not joined into one component.
  bool coincident(uint64_t key, uint32_t t1, uint32_t t2, bool crowded, const std::vector<uint32_t>& canon) const {
    const Vec3 a = mesh_.positions[key >> 32], b = mesh_.positions[key & 0xffffffffu];
    auto third = [&](uint32_t t) {
      for (int v = 0; v < 3; ++v) {
        const uint32_t c = canon[mesh_.triangles[t][v]];
        if (c != (key >> 32) && c != (key & 0xffffffffu)) return mesh_.vertex(t, v);
      }
      return a;
    };
    const Vec3 n1 = mesh_.cross_normal(t1), n2 = mesh_.cross_normal(t2);
    const float l1 = length(n1), l2 = length(n2);
    if (!(l1 > 0) || !(l2 > 0) || std::abs(dot(n1, n2)) < 0.9999f * l1 * l2) return false;
    if (crowded && dot(n1, n2) < 0) return true;
    const Vec3 e = b - a;
    const Vec3 d1 = third(t1) - a, d2 = third(t2) - a;
    const float ee = dot(e, e);
    if (!(ee > 0)) return false;
    const Vec3 p1 = d1 - e * (dot(d1, e) / ee), p2 = d2 - e * (dot(d2, e) / ee);
    return dot(p1, p2) > 0;
  }

  // +1 if triangle t runs along its edge from canonical vertex ca to cb, -1 if from cb to ca.
  int direction(uint32_t t, uint32_t ca, uint32_t cb, const std::vector<uint32_t>& canon) const {
    for (int e = 0; e < 3; ++e) {
      const uint32_t from = canon[mesh_.triangles[t][e]], to = canon[mesh_.triangles[t][(e + 1) % 3]];
      if (from == ca && to == cb) return 1;
      if (from == cb && to == ca) return -1;
    }
    return 0;
  }

  void build_components(const std::vector<bool>& emits) {
    const size_t nt = mesh_.triangle_count();
    const std::vector<uint32_t> canon = weld_positions(mesh_.positions);
    // (edge, triangle) pairs grouped by edge (canonical endpoints, smaller first).
    // 12 bytes a use (a pair of a 64-bit key and an index would take 16).
    struct EdgeUse {
      uint32_t a, b, t;
      uint64_t key() const { return (static_cast<uint64_t>(a) << 32) | b; }
      bool operator<(const EdgeUse& o) const { return key() < o.key() || (key() == o.key() && t < o.t); }
    };
    std::vector<EdgeUse> uses;
    uses.reserve(3 * nt);
    for (size_t t = 0; t < nt; ++t)
      for (int e = 0; e < 3; ++e) {
        uint32_t a = canon[mesh_.triangles[t][e]], b = canon[mesh_.triangles[t][(e + 1) % 3]];
        if (a == b) continue;
        if (a > b) std::swap(a, b);
        uses.push_back({a, b, static_cast<uint32_t>(t)});
      }
    std::sort(uses.begin(), uses.end());
    DisjointSets sets(static_cast<uint32_t>(nt));
    for (size_t i = 0; i < uses.size();) {
      size_t j = i;
      while (j < uses.size() && uses[j].key() == uses[i].key()) ++j;
      for (size_t x = i; x < j; ++x)
        for (size_t y = x + 1; y < j; ++y) {
          if (coincident(uses[i].key(), uses[x].t, uses[y].t, j - i > 2, canon)) continue;
          sets.unite(uses[x].t, uses[y].t);
        }
      i = j;
    }
    // Compact ids in triangle order (deterministic).
    comp_of_.assign(nt, 0);
    std::vector<uint32_t> id_of_root(nt, UINT32_MAX);
    for (size_t t = 0; t < nt; ++t) {
      const uint32_t r = sets.find(static_cast<uint32_t>(t));
      if (id_of_root[r] == UINT32_MAX) {
        id_of_root[r] = static_cast<uint32_t>(comps_.size());
        comps_.emplace_back();
      }
      comp_of_[t] = id_of_root[r];
      Component& c = comps_[comp_of_[t]];
      for (int v = 0; v < 3; ++v) c.box.extend(mesh_.vertex(t, v));
      if (emits[t]) c.lit = true;
    }
    // Per edge and component: one triangle = a boundary edge (the component is open; its rim
    // points are kept), two = an adjacency (same winding iff they run along it oppositely),
    // more = not orientable.
    std::vector<std::pair<uint32_t, uint32_t>> rim;      // (component, canonical vertex)
    std::vector<std::array<uint32_t, 3>> rim_edges;      // (component, canonical a, canonical b)
    std::vector<std::array<uint32_t, 3>> links;          // (t1, t2, same orientation)
    std::vector<std::pair<uint32_t, uint32_t>> on_edge;  // (component, triangle)
    for (size_t i = 0; i < uses.size();) {
      size_t j = i;
      on_edge.clear();
      while (j < uses.size() && uses[j].key() == uses[i].key()) {
        on_edge.emplace_back(comp_of_[uses[j].t], uses[j].t);
        ++j;
      }
      std::sort(on_edge.begin(), on_edge.end());
      const auto ca = static_cast<uint32_t>(uses[i].key() >> 32),
                 cb = static_cast<uint32_t>(uses[i].key() & 0xffffffffu);
      for (size_t x = 0; x < on_edge.size();) {
        size_t y = x;
        while (y < on_edge.size() && on_edge[y].first == on_edge[x].first) ++y;
        Component& c = comps_[on_edge[x].first];
        if (y - x == 1) {
          c.closed = false;
          rim.emplace_back(on_edge[x].first, ca);
          rim.emplace_back(on_edge[x].first, cb);
          rim_edges.push_back({on_edge[x].first, ca, cb});
        } else if (y - x == 2) {
          const uint32_t t1 = on_edge[x].second, t2 = on_edge[x + 1].second;
          links.push_back({t1, t2, direction(t1, ca, cb, canon) != direction(t2, ca, cb, canon) ? 1u : 0u});
        } else {
          c.orientable = false;
        }
        x = y;
      }
      i = j;
    }
    std::sort(rim.begin(), rim.end());
    rim.erase(std::unique(rim.begin(), rim.end()), rim.end());
    std::vector<Vec3> pts;
    for (size_t i = 0; i < rim.size();) {
      size_t j = i;
      pts.clear();
      while (j < rim.size() && rim[j].first == rim[i].first) pts.push_back(mesh_.positions[rim[j++].second]);
      Component& c = comps_[rim[i].first];
      c.rim_planar = fit_plane(pts, plane_eps_, c.rim_n, c.rim_d);
      i = j;
    }
    orient(links);
    unseal_open_caps(rim_edges);
    // A component with an emitter within its bounds lights its own inside.
    std::vector<Vec3> lights;
    for (size_t t = 0; t < nt; ++t)
      if (emits[t]) lights.push_back(mesh_.centroid(t));
    const Vec3 pad{plane_eps_, plane_eps_, plane_eps_};
    for (Component& c : comps_) {
      if (c.lit) continue;
      const Vec3 lo = c.box.lo - pad, hi = c.box.hi + pad;
      for (const Vec3& q : lights)
        if (q.x >= lo.x && q.y >= lo.y && q.z >= lo.z && q.x <= hi.x && q.y <= hi.y && q.z <= hi.z) {
          c.lit = true;
          break;
        }
    }
    for (Component& c : comps_) c.buries = c.buries && !c.lit;
  }

  // Consistent winding per component (flip_), chosen so that the normals point out of the
  // enclosed volume (closed: the signed volume; open with a planar rim: the signed volume of
  // the surface and the cap in the rim plane). Components it cannot orient never bury.
  void orient(const std::vector<std::array<uint32_t, 3>>& links) {
    const size_t nt = mesh_.triangle_count();
    std::vector<uint32_t> start(nt + 1, 0), adj(2 * links.size()), same(2 * links.size());
    for (const auto& l : links) {
      ++start[l[0] + 1];
      ++start[l[1] + 1];
    }
    for (size_t t = 0; t < nt; ++t) start[t + 1] += start[t];
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (const auto& l : links) {
      adj[fill[l[0]]] = l[1];
      same[fill[l[0]]++] = l[2];
      adj[fill[l[1]]] = l[0];
      same[fill[l[1]]++] = l[2];
    }
    flip_.assign(nt, 0);
    std::vector<uint8_t> seen(nt, 0);
    std::vector<uint8_t> rooted(comps_.size(), 0);
    std::vector<uint32_t> queue;
    for (size_t r = 0; r < nt; ++r) {
      if (seen[r]) continue;
      Component& c = comps_[comp_of_[r]];
      if (rooted[comp_of_[r]]) c.orientable = false;  // not connected through manifold edges
      rooted[comp_of_[r]] = 1;
      seen[r] = 1;
      queue.assign(1, static_cast<uint32_t>(r));
      while (!queue.empty()) {
        const uint32_t t = queue.back();
        queue.pop_back();
        for (uint32_t k = start[t]; k < start[t + 1]; ++k) {
          const uint32_t u = adj[k];
          const uint8_t want = same[k] ? flip_[t] : static_cast<uint8_t>(1 - flip_[t]);
          if (!seen[u]) {
            seen[u] = 1;
            flip_[u] = want;
            queue.push_back(u);
          } else if (flip_[u] != want) {
            c.orientable = false;
          }
        }
      }
    }
    // Signed volumes about a point of the rim plane (the cap adds nothing) or the box centre.
    std::vector<double> volume(comps_.size(), 0.0);
    for (size_t t = 0; t < nt; ++t) {
      const Component& c = comps_[comp_of_[t]];
      const Vec3 o = c.closed ? c.box.center() : c.rim_n * c.rim_d;
      const Vec3 a = mesh_.vertex(t, 0) - o, b = mesh_.vertex(t, 1) - o, d = mesh_.vertex(t, 2) - o;
      const double v = dot(a, cross(b, d));
      volume[comp_of_[t]] += flip_[t] ? -v : v;
    }
    for (size_t k = 0; k < comps_.size(); ++k) {
      Component& c = comps_[k];
      const Vec3 e = c.box.extent();
      const double box_volume = 6.0 * static_cast<double>(e.x) * e.y * e.z;
      c.buries = c.orientable && (c.closed || c.rim_planar) && std::abs(volume[k]) > 1e-6 * box_volume &&
                 std::abs(volume[k]) > 0;
      if (volume[k] < 0) volume[k] = -1;  // mark: invert
    }
    for (size_t t = 0; t < nt; ++t)
      if (volume[comp_of_[t]] == -1) flip_[t] = static_cast<uint8_t>(1 - flip_[t]);
  }

  // An open component with a planar rim encloses a volume only together with its cap: the
  // region of the rim plane P inside the rim. That volume is sealed only if other geometry
  // covers the whole cap (a floor under a box without a bottom). Where part of the cap is not
  // covered, light enters through it (a window opening whose rim is the room's only boundary;
  // a wall cut into pieces around a window, whose T-junctions leave the room's boundary in the
  // wall's plane), and the component buries nothing (docs/DESIGN.md §4.1). The test: points of
  // a grid over the cap (inside the rim by the even-odd rule) must each lie on a triangle of
  // another component in P, found by a short ray across P.
  void unseal_open_caps(const std::vector<std::array<uint32_t, 3>>& rim_edges) {
    std::vector<std::array<uint32_t, 3>> edges(rim_edges);
    std::sort(edges.begin(), edges.end());
    std::vector<size_t> starts;
    for (size_t i = 0; i < edges.size(); ++i)
      if (i == 0 || edges[i][0] != edges[i - 1][0]) starts.push_back(i);
    starts.push_back(edges.size());
    tbb::parallel_for(size_t{0}, starts.size() - 1, [&](size_t k) {
      Component& c = comps_[edges[starts[k]][0]];
      if (!c.buries || c.closed || !c.rim_planar) return;
      if (!cap_covered(c, edges[starts[k]][0], std::span(edges).subspan(starts[k], starts[k + 1] - starts[k])))
        c.buries = false;
    });
  }

  bool cap_covered(const Component& c, uint32_t id, std::span<const std::array<uint32_t, 3>> rim) const {
    const Frame frame(c.rim_n);
    const Vec3 origin = c.rim_n * c.rim_d;
    struct Seg {
      float ax, ay, bx, by;
    };
    std::vector<Seg> segs;
    segs.reserve(rim.size());
    float lo_x = INFINITY, lo_y = INFINITY, hi_x = -INFINITY, hi_y = -INFINITY;
    for (const auto& e : rim) {
      const Vec3 a = frame.to_local(mesh_.positions[e[1]] - origin), b = frame.to_local(mesh_.positions[e[2]] - origin);
      segs.push_back({a.x, a.y, b.x, b.y});
      lo_x = std::min({lo_x, a.x, b.x});
      hi_x = std::max({hi_x, a.x, b.x});
      lo_y = std::min({lo_y, a.y, b.y});
      hi_y = std::max({hi_y, a.y, b.y});
    }
    const auto inside = [&](float x, float y) {
      bool in = false;
      for (const Seg& s : segs)
        if ((s.ay > y) != (s.by > y)) {
          const float xc = s.ax + (y - s.ay) * (s.bx - s.ax) / (s.by - s.ay);
          if (xc > x) in = !in;
        }
      return in;
    };
    const float reach = 8.0f * plane_eps_;
    const auto covered = [&](Vec3 p) {
      for (float side : {1.0f, -1.0f}) {
        Hit hit;
        const Ray ray{p + c.rim_n * (side * reach), c.rim_n * -side, 0.0f, 2.0f * reach};
        if (caster_.intersect(ray, hit) && comp_of_[hit.prim] != id && plane_matches(c, hit.prim)) return true;
      }
      return false;
    };
    // Cell centres of a kCapGrid x kCapGrid grid over the rim's bounds, nudged off the lattice
    // the scene's own edges tend to lie on.
    constexpr int kCapGrid = 48;
    const float dx = (hi_x - lo_x) / kCapGrid, dy = (hi_y - lo_y) / kCapGrid;
    if (!(dx > 0) || !(dy > 0)) return true;
    for (int j = 0; j < kCapGrid; ++j)
      for (int i = 0; i < kCapGrid; ++i) {
        const float x = lo_x + (static_cast<float>(i) + 0.4871f) * dx,
                    y = lo_y + (static_cast<float>(j) + 0.5133f) * dy;
        if (!inside(x, y)) continue;
        if (!covered(origin + frame.s * x + frame.t * y)) return false;
      }
    return true;
  }

  void grid_range(const Bounds& b, int lo[3], int hi[3]) const {
    const Vec3 e = grid_box_.extent();
    const float bl[3] = {b.lo.x, b.lo.y, b.lo.z}, bh[3] = {b.hi.x, b.hi.y, b.hi.z};
    const float gl[3] = {grid_box_.lo.x, grid_box_.lo.y, grid_box_.lo.z}, ge[3] = {e.x, e.y, e.z};
    for (int k = 0; k < 3; ++k) {
      const float scale = ge[k] > 0 ? static_cast<float>(grid_n_) / ge[k] : 0.0f;
      lo[k] = std::clamp(static_cast<int>((bl[k] - gl[k]) * scale), 0, grid_n_ - 1);
      hi[k] = std::clamp(static_cast<int>((bh[k] - gl[k]) * scale), 0, grid_n_ - 1);
    }
  }

  // Uniform grid over the bounds of the components that bury, for may_be_buried.
  void build_grid() {
    std::vector<uint32_t> burying;
    for (size_t k = 0; k < comps_.size(); ++k)
      if (comps_[k].buries) {
        burying.push_back(static_cast<uint32_t>(k));
        grid_box_.extend(comps_[k].box.lo);
        grid_box_.extend(comps_[k].box.hi);
      }
    if (burying.empty()) return;
    grid_n_ = 32;
    const size_t cells = static_cast<size_t>(grid_n_) * grid_n_ * grid_n_;
    std::vector<std::pair<uint32_t, uint32_t>> items;  // (cell, component)
    for (uint32_t k : burying) {
      int lo[3], hi[3];
      grid_range(comps_[k].box, lo, hi);
      for (int z = lo[2]; z <= hi[2]; ++z)
        for (int y = lo[1]; y <= hi[1]; ++y)
          for (int x = lo[0]; x <= hi[0]; ++x)
            items.emplace_back(static_cast<uint32_t>((static_cast<size_t>(z) * grid_n_ + y) * grid_n_ + x), k);
    }
    std::sort(items.begin(), items.end());
    grid_start_.assign(cells + 1, 0);
    grid_items_.resize(items.size());
    for (size_t i = 0; i < items.size(); ++i) {
      ++grid_start_[items[i].first + 1];
      grid_items_[i] = items[i].second;
    }
    for (size_t c = 0; c < cells; ++c) grid_start_[c + 1] += grid_start_[c];
  }

  const TriangleMesh& mesh_;
  const RayCaster& caster_;
  float scale_, plane_eps_ = 0;
  OpenAreaOptions options_;
  std::vector<Component> comps_;
  std::vector<uint32_t> comp_of_;
  std::vector<uint8_t> flip_;  // 1: the triangle's winding is reversed in its component's orientation
  Bounds grid_box_;
  int grid_n_ = 0;
  std::vector<uint32_t> grid_start_, grid_items_;
};

}  // namespace

OpenArea::OpenArea(size_t patch_count) : fraction_(2 * patch_count, 1.0f) {}

uint32_t OpenArea::cell_of(int n, float b1, float b2) {
  const float x = b1 * static_cast<float>(n), y = b2 * static_cast<float>(n);
  int i = std::clamp(static_cast<int>(x), 0, n - 1), j = std::clamp(static_cast<int>(y), 0, n - 1);
  if (i + j > n - 1) j = std::max(0, n - 1 - i);  // rounding outside the triangle
  const bool upper = i + j <= n - 2 && (x - static_cast<float>(i)) + (y - static_cast<float>(j)) > 1.0f;
  return static_cast<uint32_t>((j * n + i) * 2 + (upper ? 1 : 0));
}

std::pair<float, float> OpenArea::cell_centroid(int n, uint32_t index) {
  const bool upper = index & 1;
  const int cell = static_cast<int>(index >> 1), i = cell % n, j = cell / n;
  const float off = upper ? 2.0f / 3.0f : 1.0f / 3.0f;
  return {(static_cast<float>(i) + off) / static_cast<float>(n), (static_cast<float>(j) + off) / static_cast<float>(n)};
}

bool OpenArea::open(size_t side, float b1, float b2) const {
  const float f = fraction_[side];
  if (f >= 1.0f) return true;
  if (f <= 0.0f) return false;
  const long long m = multi_index(side / 2);
  if (m < 0) return true;  // one cell, partly open: cannot happen (its fraction is 0 or 1)
  const int n = multi_cells_per_edge_[static_cast<size_t>(m)];
  const uint32_t idx = cell_of(n, b1, b2);
  const size_t word =
      multi_mask_offset_[static_cast<size_t>(m)] + ((side & 1) ? static_cast<size_t>(words_for(n)) : 0) + idx / 64;
  return (mask_words_[word] >> (idx % 64)) & 1u;
}

long long OpenArea::multi_index(size_t patch) const {
  auto it = std::lower_bound(multi_patches_.begin(), multi_patches_.end(), static_cast<uint32_t>(patch));
  return it != multi_patches_.end() && *it == patch ? it - multi_patches_.begin() : -1;
}

int OpenArea::cells_per_edge(size_t patch) const {
  const long long m = multi_index(patch);
  return m < 0 ? 1 : multi_cells_per_edge_[static_cast<size_t>(m)];
}

OpenArea::OpenArea(const TriangleMesh& mesh, const RayCaster& caster, const std::vector<bool>& emits, float scene_scale,
                   const OpenAreaOptions& options)
    : OpenArea(mesh.triangle_count()) {
  if (!options.enabled || mesh.triangle_count() == 0) return;
  const auto t0 = std::chrono::steady_clock::now();
  const size_t nt = mesh.triangle_count();
  Classifier classifier(mesh, caster, emits, scene_scale, options);
  stats_.components = classifier.component_count();
  stats_.closed_components = classifier.closed_count();

  // Cells per edge from the area; mask storage for every patch with more than one cell.
  const double cell_area = total_area(mesh) / static_cast<double>(std::max(1LL, options.cell_budget));
  const int n_max = std::clamp(options.max_cells_per_edge, 1, 64);
  std::vector<uint8_t> cells(nt);  // dense while classifying; kept for multi-cell patches
  std::vector<uint32_t> mask_offset(nt, 0);
  size_t words = 0;
  for (size_t t = 0; t < nt; ++t) {
    const double ratio = cell_area > 0 ? mesh.area(t) / cell_area : 1.0;
    const int n = std::clamp(static_cast<int>(std::ceil(std::sqrt(std::max(ratio, 1.0)) - 1e-9)), 1, n_max);
    cells[t] = static_cast<uint8_t>(n);
    mask_offset[t] = static_cast<uint32_t>(words);
    if (n > 1) words += 2 * static_cast<size_t>(words_for(n));
  }
  mask_words_.assign(words, 0);

  std::vector<long long> rays_of(nt, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nt, 64), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t t = range.begin(); t < range.end(); ++t) {
      const Vec3 c = mesh.cross_normal(t);
      const float len = length(c);
      if (!(len > 0)) continue;
      const Vec3 ng = c / len;
      const int n = cells[t];
      const int inner = classifier.inner_side(t);
      const bool probe = classifier.may_be_buried(t);
      for (int back = 0; back < 2; ++back) {
        const Vec3 n_side = back ? -ng : ng;
        if (back == inner) {  // mask bits stay 0
          fraction_[2 * t + back] = 0.0f;
          continue;
        }
        if (!probe) {
          if (n > 1) std::fill_n(mask_words_.begin() + mask_offset[t] + (back ? words_for(n) : 0), words_for(n), ~0ull);
          continue;
        }
        int open_cells = 0;
        for (int j = 0; j < n; ++j)
          for (int i = 0; i + j < n; ++i)
            for (int upper = 0; upper < (i + j <= n - 2 ? 2 : 1); ++upper) {
              const auto idx = static_cast<uint32_t>((j * n + i) * 2 + upper);
              const auto [b1, b2] = cell_centroid(n, idx);
              const uint64_t stream = (static_cast<uint64_t>(2 * t + back) << 12) ^ idx;
              if (classifier.buried(t, ng, n_side, b1, b2, stream, rays_of[t])) continue;
              ++open_cells;
              if (n > 1) mask_words_[mask_offset[t] + (back ? words_for(n) : 0) + idx / 64] |= 1ull << (idx % 64);
            }
        fraction_[2 * t + back] = static_cast<float>(open_cells) / static_cast<float>(n * n);
      }
    }
  });
  for (size_t t = 0; t < nt; ++t) {
    stats_.probe_rays += rays_of[t];
    stats_.cells += 2LL * cells[t] * cells[t];
    for (int back = 0; back < 2; ++back) {
      const float f = fraction_[2 * t + back];
      if (f <= 0.0f)
        ++stats_.buried_sides;
      else if (f < 1.0f)
        ++stats_.partial_sides;
      stats_.buried_area += (1.0 - f) * mesh.area(t);
    }
  }
  for (size_t t = 0; t < nt; ++t) {
    if (cells[t] == 1) continue;
    multi_patches_.push_back(static_cast<uint32_t>(t));
    multi_cells_per_edge_.push_back(cells[t]);
    multi_mask_offset_.push_back(mask_offset[t]);
  }
  stats_.seconds = seconds_since(t0);
}

size_t OpenArea::memory_bytes() const {
  return capacity_bytes(fraction_) + capacity_bytes(multi_patches_) + capacity_bytes(multi_cells_per_edge_) +
         capacity_bytes(multi_mask_offset_) + capacity_bytes(mask_words_);
}

}  // namespace metrolux
