// Conforming tessellation by longest-edge bisection (Rivara's LEPP algorithm) and the Morton
// reordering of patches (docs/DESIGN.md §2.1).
//
// A NOTE ON CONFORMITY. Splitting each triangle on its own would leave T-junctions wherever a
// neighbour splits a shared edge that this triangle does not: light would leak through the cracks
// and the neighbours' patches would not tile the surface. Rivara's longest-edge-propagation-path
// (LEPP) bisection avoids this: a triangle t is only ever split on its longest edge e, and all
// triangles that share e are split on e at the same time, at the same midpoint. If a neighbour
// across e has a longer edge of its own, that neighbour is bisected first (recursively); the
// longest edges along that path strictly increase, so the path ends. Every split therefore keeps
// the mesh conforming, and halves exactly the triangles it touches, so areas are preserved.
//
// Edges are identified geometrically: vertices with bit-identical positions get one canonical id,
// so a mesh whose faces carry separate vertex copies (hard normals, OBJ corners) is still treated
// as connected. Copies keep their own shading normals; their midpoints are separate vertices at
// the bit-identical midpoint position.
//
// "Longest" uses a total order on geometric edges (squared length in double, ties broken by the
// canonical key), so the propagation path is well defined even in meshes of equal edges.
#include "metrolux/geometry/tessellate.h"

#include "metrolux/geometry/position_key.h"
#include "metrolux/util/error.h"
#include "metrolux/util/timer.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <numeric>
#include <queue>
#include <unordered_map>

namespace metrolux {
namespace {

constexpr uint32_t kNone = UINT32_MAX;

uint64_t edge_key(uint32_t ca, uint32_t cb) {
  if (ca > cb) std::swap(ca, cb);
  return (static_cast<uint64_t>(ca) << 32) | cb;
}

// The triangles incident to each geometric edge, by edge key: an open-addressing table (linear
// probing, backward-shift deletion) of 16-byte slots, so that a mesh of N triangles costs about
// 1.5 N / 0.8 slots and no allocation per edge (a node-based map cost ~100 bytes a triangle and
// most of the time). The two triangles of a manifold edge sit in its slot; further triangles of a
// non-manifold edge spill into `more_`. collect() lists them in the order they were added (a
// replaced triangle keeps its place), as the bisection's determinism requires.
class EdgeMap {
 public:
  void reserve(size_t edges) {
    if (edges + edges / 4 >= slots_.size()) rehash(edges + edges / 4 + 64);
  }
  void add(uint64_t key, uint32_t t) {
    if (5 * (size_ + 1) > 4 * slots_.size()) rehash(2 * slots_.size() + 64);  // load <= 0.8
    size_t i = home(key);
    while (slots_[i].key != kEmpty && slots_[i].key != key) i = next(i);
    Slot& s = slots_[i];
    if (s.key == kEmpty) {
      s = Slot{key, {kNone, kNone}};
      ++size_;
    }
    if (s.tris[0] == kNone)
      s.tris[0] = t;
    else if (s.tris[1] == kNone)
      s.tris[1] = t;
    else
      more_[key].push_back(t);
  }
  void replace(uint64_t key, uint32_t from, uint32_t to) {
    Slot& s = slots_[find(key)];
    for (auto& x : s.tris)
      if (x == from) {
        x = to;
        return;
      }
    auto it = more_.find(key);
    if (it == more_.end()) return;
    for (auto& x : it->second)
      if (x == from) {
        x = to;
        return;
      }
  }
  void collect(uint64_t key, std::vector<uint32_t>& out) const {
    const Slot& s = slots_[find(key)];
    out.clear();
    for (auto x : s.tris)
      if (x != kNone) out.push_back(x);
    if (more_.empty()) return;
    auto it = more_.find(key);
    if (it != more_.end()) out.insert(out.end(), it->second.begin(), it->second.end());
  }
  // collect(), then removes the edge.
  void extract(uint64_t key, std::vector<uint32_t>& out) {
    collect(key, out);
    erase_slot(find(key));
    if (!more_.empty()) more_.erase(key);
  }

 private:
  static constexpr uint64_t kEmpty = UINT64_MAX;  // no edge key: its endpoints would be equal
  struct Slot {
    uint64_t key = kEmpty;
    uint32_t tris[2] = {kNone, kNone};
  };
  size_t home(uint64_t key) const {
    uint64_t h = key * 0x9E3779B97F4A7C15ull;
    return static_cast<size_t>((h ^ (h >> 32)) % slots_.size());
  }
  size_t next(size_t i) const { return i + 1 == slots_.size() ? 0 : i + 1; }
  size_t find(uint64_t key) const {
    if (slots_.empty()) fail("tessellate: internal error: edge {:x} not in the edge map", key);
    for (size_t i = home(key);; i = next(i)) {
      if (slots_[i].key == key) return i;
      if (slots_[i].key == kEmpty) fail("tessellate: internal error: edge {:x} not in the edge map", key);
    }
  }
  // Empties slot `hole` and moves later entries of its probe run back so that every entry stays
  // reachable from its home slot.
  void erase_slot(size_t hole) {
    for (size_t j = next(hole);; j = next(j)) {
      if (slots_[j].key == kEmpty) break;
      const size_t h = home(slots_[j].key);
      // The entry at j may fill the hole unless its home lies cyclically in (hole, j].
      const bool home_after_hole = hole <= j ? (h > hole && h <= j) : (h > hole || h <= j);
      if (home_after_hole) continue;
      slots_[hole] = slots_[j];
      hole = j;
    }
    slots_[hole] = Slot{};
    --size_;
  }
  void rehash(size_t capacity) {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(capacity, Slot{});
    for (const Slot& s : old) {
      if (s.key == kEmpty) continue;
      size_t i = home(s.key);
      while (slots_[i].key != kEmpty) i = next(i);
      slots_[i] = s;
    }
  }

  std::vector<Slot> slots_;
  size_t size_ = 0;
  std::unordered_map<uint64_t, std::vector<uint32_t>> more_;
};

class Bisector {
 public:
  // expected_triangles: the final count if known (sizes the edge map once).
  Bisector(TriangleMesh& mesh, size_t expected_triangles, const std::vector<uint32_t>& unsplit_materials)
      : mesh_(mesh) {
    const size_t nv = mesh.positions.size();
    canon_ = weld_positions(mesh.positions);
    with_normals_ = mesh.normals.size() == nv && nv > 0;
    with_uvs_ = mesh.uvs.size() == nv && nv > 0;
    if (mesh.material_ids.size() != mesh.triangles.size()) mesh.material_ids.resize(mesh.triangles.size(), 0);
    for (uint32_t m : unsplit_materials) {
      if (m >= unsplit_.size()) unsplit_.resize(m + 1, false);
      unsplit_[m] = true;
    }
    const size_t final_triangles = std::max(mesh.triangles.size(), expected_triangles);
    edges_.reserve(final_triangles * 3 / 2 + 16);
    if (expected_triangles > mesh.triangles.size()) {                         // grow the mesh once, not by doubling
      const size_t room = expected_triangles + expected_triangles / 32 + 64;  // LEPP overshoot
      mesh.triangles.reserve(room);
      mesh.material_ids.reserve(room);
      mesh.positions.reserve(mesh.positions.size() + room / 2 + room / 16);
      if (with_normals_) mesh.normals.reserve(mesh.positions.capacity());
      if (with_uvs_) mesh.uvs.reserve(mesh.positions.capacity());
      canon_.reserve(mesh.positions.capacity());
    }
    for (uint32_t t = 0; t < mesh.triangles.size(); ++t) {
      if (!splittable(t)) continue;
      for (int i = 0; i < 3; ++i) edges_.add(key_of(t, i), t);
    }
    generation_.reserve(mesh.triangles.capacity());
    generation_.assign(mesh.triangles.size(), 0);
  }

  // A triangle takes part in bisection if its three vertices are distinct points and its area
  // is finite and positive (clean_mesh guarantees this; others are left alone, never split) and
  // its material is not one of the unsplit materials.
  bool splittable(uint32_t t) const {
    const uint32_t material = mesh_.material_ids[t];
    if (material < unsplit_.size() && unsplit_[material]) return false;
    const auto& tri = mesh_.triangles[t];
    uint32_t a = canon_[tri[0]], b = canon_[tri[1]], c = canon_[tri[2]];
    if (a == b || b == c || a == c) return false;
    float area = mesh_.area(t);
    return std::isfinite(area) && area > 0;
  }

  // Bisects t (after bisecting the neighbours along its longest-edge propagation path). Every
  // triangle created or changed is appended to `touched`.
  void bisect(uint32_t t, std::vector<uint32_t>& touched) {
    if (!splittable(t)) return;
    stack_.clear();
    stack_.push_back(t);
    // Each step either pushes a triangle with a strictly longer longest edge or performs a
    // split; the bound only guards against a logic error turning into a hang.
    size_t guard = 0;
    const size_t guard_limit = 64 * (mesh_.triangles.size() + 16);
    while (!stack_.empty()) {
      if (++guard > guard_limit) fail("tessellate: longest-edge bisection did not terminate");
      uint32_t s = stack_.back();
      int corner = longest_corner(s);
      uint64_t key = key_of(s, corner);
      edges_.collect(key, sharers_);
      uint32_t blocker = kNone;
      for (uint32_t n : sharers_)
        if (n != s && key_of(n, longest_corner(n)) != key) {
          blocker = n;
          break;
        }
      if (blocker != kNone) {
        stack_.push_back(blocker);
        continue;
      }
      split_edge(key, touched);
      stack_.pop_back();
    }
  }

  uint32_t generation(uint32_t t) const { return generation_[t]; }

 private:
  uint64_t key_of(uint32_t t, int corner) const {
    const auto& tri = mesh_.triangles[t];
    return edge_key(canon_[tri[corner]], canon_[tri[(corner + 1) % 3]]);
  }
  double length2(uint32_t t, int corner) const {
    const auto& tri = mesh_.triangles[t];
    // Ordered by canonical id so that both sides of a shared edge compute the same bits.
    Vec3 a = mesh_.positions[canon_[tri[corner]]], b = mesh_.positions[canon_[tri[(corner + 1) % 3]]];
    if (canon_[tri[corner]] > canon_[tri[(corner + 1) % 3]]) std::swap(a, b);
    double dx = double(b.x) - a.x, dy = double(b.y) - a.y, dz = double(b.z) - a.z;
    return dx * dx + dy * dy + dz * dz;
  }
  // The corner i whose edge (i, i+1) is the longest in the total edge order.
  int longest_corner(uint32_t t) const {
    int best = 0;
    double best_len = length2(t, 0);
    uint64_t best_key = key_of(t, 0);
    for (int i = 1; i < 3; ++i) {
      double len = length2(t, i);
      uint64_t key = key_of(t, i);
      if (len > best_len || (len == best_len && key > best_key)) {
        best = i;
        best_len = len;
        best_key = key;
      }
    }
    return best;
  }

  uint32_t add_vertex(Vec3 p, Vec3 n, Vec2 uv, uint32_t canon) {
    auto id = static_cast<uint32_t>(mesh_.positions.size());
    mesh_.positions.push_back(p);
    if (with_normals_) mesh_.normals.push_back(n);
    if (with_uvs_) mesh_.uvs.push_back(uv);
    canon_.push_back(canon == kNone ? id : canon);
    return id;
  }

  // Splits every triangle sharing the geometric edge `key` at its midpoint.
  void split_edge(uint64_t key, std::vector<uint32_t>& touched) {
    edges_.extract(key, sharers_);
    // Midpoint vertices per actual (index) endpoint pair: copies of the edge with the same
    // vertex indices share one midpoint; all midpoints share one canonical id.
    mids_.clear();
    uint32_t canon_mid = kNone;
    for (uint32_t s : sharers_) {
      auto tri = mesh_.triangles[s];
      int i = 0;
      while (key_of(s, i) != key) ++i;
      uint32_t va = tri[i], vb = tri[(i + 1) % 3], vc = tri[(i + 2) % 3];
      uint32_t lo = std::min(va, vb), hi = std::max(va, vb);
      uint32_t m = kNone;
      for (const auto& mid : mids_)
        if (mid.lo == lo && mid.hi == hi) m = mid.vertex;
      if (m == kNone) {
        // Canonical endpoints in a fixed order give the same midpoint bits for every copy.
        Vec3 pa = mesh_.positions[canon_[lo]], pb = mesh_.positions[canon_[hi]];
        if (canon_[lo] > canon_[hi]) std::swap(pa, pb);
        Vec3 p = (pa + pb) * 0.5f;
        Vec3 n{};
        if (with_normals_) n = interpolate_normal(mesh_.normals[lo], mesh_.normals[hi], s);
        // Texture coordinates of the copy's own endpoints (a UV seam keeps both sides' UVs).
        Vec2 uv{};
        if (with_uvs_) uv = (mesh_.uvs[lo] + mesh_.uvs[hi]) * 0.5f;
        m = add_vertex(p, n, uv, canon_mid);
        if (canon_mid == kNone) canon_mid = m;
        mids_.push_back({lo, hi, m});
      }
      // s -> (va, m, vc), new s2 -> (m, vb, vc): same orientation, half the area each.
      auto s2 = static_cast<uint32_t>(mesh_.triangles.size());
      mesh_.triangles.push_back({m, vb, vc});
      mesh_.material_ids.push_back(mesh_.material_ids[s]);
      generation_.push_back(0);
      mesh_.triangles[s] = {va, m, vc};
      ++generation_[s];
      uint32_t cm = canon_[m], ca = canon_[va], cb = canon_[vb], cc = canon_[vc];
      edges_.add(edge_key(ca, cm), s);
      edges_.add(edge_key(cm, cb), s2);
      edges_.add(edge_key(cm, cc), s);
      edges_.add(edge_key(cm, cc), s2);
      edges_.replace(edge_key(cb, cc), s, s2);
      touched.push_back(s);
      touched.push_back(s2);
    }
  }

  // Unit shading normal at an edge midpoint: the normalised mean of the endpoint normals, or
  // (if they cancel) the first one, or the geometric normal of triangle t; zero ("unknown",
  // geometry/mesh.h) if either endpoint's is unknown, so that world/world.h smooths it.
  Vec3 interpolate_normal(Vec3 a, Vec3 b, uint32_t t) const {
    const float la = length(a), lb = length(b);
    if (!(la > 0.5f && std::isfinite(la)) || !(lb > 0.5f && std::isfinite(lb))) return Vec3{};
    Vec3 sum = a + b;
    float len = length(sum);
    if (len > 1e-6f && std::isfinite(len)) return sum / len;
    if (la > 0 && std::isfinite(la)) return a / la;
    return normalize(mesh_.cross_normal(t));
  }

  TriangleMesh& mesh_;
  std::vector<bool> unsplit_;  // by material id
  std::vector<uint32_t> canon_;
  bool with_normals_ = false;
  bool with_uvs_ = false;
  EdgeMap edges_;
  std::vector<uint32_t> generation_;
  std::vector<uint32_t> stack_, sharers_;
  struct MidEntry {
    uint32_t lo, hi, vertex;
  };
  std::vector<MidEntry> mids_;
};

float max_triangle_area(const TriangleMesh& mesh) {
  float m = 0;
  for (size_t i = 0; i < mesh.triangle_count(); ++i) {
    float a = mesh.area(i);
    if (std::isfinite(a)) m = std::max(m, a);
  }
  return m;
}

}  // namespace

TessellationStats tessellate(TriangleMesh& mesh, const TessellationOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  TessellationStats stats;
  stats.input_triangles = mesh.triangle_count();
  if (options.max_area < 0 || !std::isfinite(options.max_area))
    fail("tessellate: max_area must be a finite number >= 0 (got {})", options.max_area);
  check_bound("tessellation.patches", options.target_patches, TessellationOptions::kPatchesRange);

  const auto max_area = static_cast<float>(options.max_area);
  bool need_area = options.max_area > 0 && max_triangle_area(mesh) > max_area;
  bool need_count = options.target_patches > static_cast<long long>(mesh.triangle_count());
  if (need_area || need_count) {
    Bisector bisector(mesh, need_count ? static_cast<size_t>(options.target_patches) : 0, options.unsplit_materials);
    std::vector<uint32_t> touched;
    // §1: every patch at most max_area. New triangles are appended and visited by the same loop.
    if (need_area) {
      for (uint32_t t = 0; t < mesh.triangles.size(); ++t)
        while (bisector.splittable(t) && mesh.area(t) > max_area) {
          touched.clear();
          bisector.bisect(t, touched);
        }
    }
    // §2: the patch count: always split the largest patch (its LEPP may split a few more), so
    // the result is as uniform in area as bisection allows and ends at most a few patches
    // above the target.
    if (options.target_patches > static_cast<long long>(mesh.triangle_count())) {
      struct Entry {
        float area;
        uint32_t tri, generation;
        bool operator<(const Entry& o) const { return area < o.area || (area == o.area && tri > o.tri); }
      };
      std::vector<Entry> heap;
      heap.reserve(mesh.triangle_count());
      for (uint32_t t = 0; t < mesh.triangles.size(); ++t)
        if (bisector.splittable(t)) heap.push_back({mesh.area(t), t, bisector.generation(t)});
      std::priority_queue<Entry> queue(std::less<Entry>{}, std::move(heap));
      const auto target = static_cast<size_t>(options.target_patches);
      while (mesh.triangle_count() < target && !queue.empty()) {
        Entry e = queue.top();
        queue.pop();
        if (e.generation != bisector.generation(e.tri)) continue;  // stale: the triangle was split
        touched.clear();
        bisector.bisect(e.tri, touched);
        for (uint32_t t : touched)
          if (bisector.splittable(t)) queue.push({mesh.area(t), t, bisector.generation(t)});
      }
    }
  }
  stats.patches = mesh.triangle_count();
  stats.max_area_used = max_triangle_area(mesh);
  if (options.morton_order) morton_reorder(mesh);
  stats.seconds = seconds_since(t0);
  return stats;
}

size_t refine_triangles(TriangleMesh& mesh, const std::vector<uint32_t>& marked, double area_fraction,
                        const std::vector<uint32_t>& unsplit_materials) {
  if (!(area_fraction > 0 && area_fraction < 1))
    fail("refine_triangles: area_fraction must be in (0, 1) (got {})", area_fraction);
  const size_t before = mesh.triangle_count();
  if (marked.empty()) return 0;
  // Per triangle, the area its pieces must reach (infinite: not marked). A split halves a
  // triangle s into s and a new one; the new one inherits s's limit.
  std::vector<float> limit(before, INFINITY);
  for (uint32_t t : marked) {
    if (t >= before) fail("refine_triangles: triangle {} out of range ({} triangles)", t, before);
    limit[t] = static_cast<float>(mesh.area(t) * area_fraction);
  }
  Bisector bisector(mesh, before + 4 * marked.size(), unsplit_materials);
  std::vector<uint32_t> touched;
  for (uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    while (t < limit.size() && bisector.splittable(t) && mesh.area(t) > limit[t]) {
      touched.clear();
      bisector.bisect(t, touched);
      // touched holds (s, new s2) pairs in order.
      for (size_t i = 0; i + 1 < touched.size(); i += 2) {
        uint32_t s = touched[i], s2 = touched[i + 1];
        if (limit.size() <= s2) limit.resize(size_t(s2) + 1, INFINITY);
        limit[s2] = limit[s];
      }
    }
  }
  return mesh.triangle_count() - before;
}

namespace {
// Spreads the low 10 bits of v so that there are two zero bits between each.
uint32_t spread_bits_10(uint32_t v) {
  v &= 0x3FFu;
  v = (v | (v << 16)) & 0x030000FFu;
  v = (v | (v << 8)) & 0x0300F00Fu;
  v = (v | (v << 4)) & 0x030C30C3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}
}  // namespace

void morton_reorder(TriangleMesh& mesh) {
  const size_t n = mesh.triangle_count();
  if (n < 2) return;
  if (mesh.material_ids.size() != n) mesh.material_ids.resize(n, 0);
  std::vector<Vec3> centroids(n);
  Bounds b;
  for (size_t i = 0; i < n; ++i) {
    centroids[i] = mesh.centroid(i);
    if (is_finite(centroids[i])) b.extend(centroids[i]);
  }
  Vec3 ext = b.extent();
  std::vector<uint32_t> codes(n, 0);
  for (size_t i = 0; i < n; ++i) {
    if (!is_finite(centroids[i])) continue;  // non-finite centroids sort first, in input order
    uint32_t q[3];
    for (int a = 0; a < 3; ++a) {
      float u = ext[a] > 0 ? (centroids[i][a] - b.lo[a]) / ext[a] : 0.0f;
      q[a] = static_cast<uint32_t>(std::clamp(u * 1024.0f, 0.0f, 1023.0f));
    }
    codes[i] = (spread_bits_10(q[0]) << 2) | (spread_bits_10(q[1]) << 1) | spread_bits_10(q[2]);
  }
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t c) { return codes[a] < codes[c]; });
  std::vector<std::array<uint32_t, 3>> tris(n);
  std::vector<uint32_t> mats(n);
  for (size_t i = 0; i < n; ++i) {
    tris[i] = mesh.triangles[order[i]];
    mats[i] = mesh.material_ids[order[i]];
  }
  mesh.triangles = std::move(tris);
  mesh.material_ids = std::move(mats);
}

}  // namespace metrolux
