// Automatic patches: budget, initial split of big faces, pilot solve, contrast refinement
// (auto_patches.h has the rules).
#include "metrolux/solver/auto_patches.h"
#include "metrolux/scene/lights.h"

#include "metrolux/geometry/position_key.h"
#include "metrolux/geometry/tessellate.h"
#include "metrolux/util/cluster.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"
#include "metrolux/util/timer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>
#include <utility>

namespace metrolux {
namespace {

double budget_rays(const SolverOptions& solver, const AutoPatchOptions& o) {
  return solver.time_seconds > 0 ? solver.time_seconds * o.nominal_rays_per_second : double(solver.rays);
}

struct EdgeKey {
  PositionKey a, b;
  bool operator==(const EdgeKey&) const = default;
};
struct EdgeKeyHash {
  size_t operator()(const EdgeKey& k) const { return PositionKeyHash{}(k.a) * 31 + PositionKeyHash{}(k.b); }
};
bool key_less(const PositionKey& p, const PositionKey& q) { return std::tie(p.x, p.y, p.z) < std::tie(q.x, q.y, q.z); }

// A hierarchical hash grid over a mesh's triangles: a triangle is filed at the level whose cell
// edge 2^level is at least its bounding box's largest extent, in the (at most 8) cells of that
// level its box overlaps; a point is looked up in one cell per level present. Cells are 64-bit
// hashes of (level, cell coordinates): a collision only adds candidates, which the caller tests.
class TriangleGrid {
 public:
  explicit TriangleGrid(const TriangleMesh& mesh) {
    entries_.reserve(mesh.triangle_count() * 2);
    for (uint32_t t = 0; t < mesh.triangle_count(); ++t) {
      Bounds b;
      for (int i = 0; i < 3; ++i) b.extend(mesh.vertex(t, i));
      const Vec3 e = b.extent();
      const double extent = std::max({double(e.x), double(e.y), double(e.z)});
      if (!(extent > 0) || !std::isfinite(extent)) continue;
      const int level = std::clamp(static_cast<int>(std::ceil(std::log2(extent))), -100, 100);
      if (std::find(levels_.begin(), levels_.end(), level) == levels_.end()) levels_.push_back(level);
      const double cell = std::ldexp(1.0, level);
      for (long long x = cell_of(b.lo.x, cell); x <= cell_of(b.hi.x, cell); ++x)
        for (long long y = cell_of(b.lo.y, cell); y <= cell_of(b.hi.y, cell); ++y)
          for (long long z = cell_of(b.lo.z, cell); z <= cell_of(b.hi.z, cell); ++z)
            entries_.emplace_back(key(level, x, y, z), t);
    }
    std::sort(entries_.begin(), entries_.end());
    std::sort(levels_.begin(), levels_.end());
  }

  // Calls f(triangle) for every triangle filed in a cell that contains p (a triangle can come
  // more than once), in a fixed order.
  template <typename F>
  void for_candidates(Vec3 p, F&& f) const {
    for (int level : levels_) {
      const double cell = std::ldexp(1.0, level);
      const uint64_t k = key(level, cell_of(p.x, cell), cell_of(p.y, cell), cell_of(p.z, cell));
      auto it = std::lower_bound(entries_.begin(), entries_.end(), std::pair<uint64_t, uint32_t>{k, 0});
      for (; it != entries_.end() && it->first == k; ++it) f(it->second);
    }
  }

 private:
  static long long cell_of(float v, double cell) { return static_cast<long long>(std::floor(double(v) / cell)); }
  static uint64_t mix(uint64_t h) {  // splitmix64's finaliser
    h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ULL;
    h = (h ^ (h >> 27)) * 0x94d049bb133111ebULL;
    return h ^ (h >> 31);
  }
  static uint64_t key(int level, long long x, long long y, long long z) {
    uint64_t h = mix(static_cast<uint64_t>(level + 1000));
    h = mix(h ^ static_cast<uint64_t>(x));
    h = mix(h ^ static_cast<uint64_t>(y));
    return mix(h ^ static_cast<uint64_t>(z));
  }
  std::vector<std::pair<uint64_t, uint32_t>> entries_;
  std::vector<int> levels_;
};

}  // namespace

std::vector<uint32_t> parent_triangles(const TriangleMesh& coarse, const TriangleMesh& fine) {
  const TriangleGrid grid(coarse);
  std::vector<uint32_t> parent(fine.triangle_count(), UINT32_MAX);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, fine.triangle_count()), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t f = r.begin(); f != r.end(); ++f) {
      const Vec3 c = fine.centroid(f), nf = fine.cross_normal(f);
      const float nf_len = length(nf);
      if (!(nf_len > 0)) continue;
      const uint32_t material = fine.material_ids[f];
      double best = INFINITY;
      grid.for_candidates(c, [&](uint32_t t) {
        if (coarse.material_ids[t] != material) return;
        const Vec3 v0 = coarse.vertex(t, 0), e1 = coarse.vertex(t, 1) - v0, e2 = coarse.vertex(t, 2) - v0;
        const Vec3 n = cross(e1, e2);
        const double len2 = double(dot(n, n)), len = std::sqrt(len2);
        if (!(len > 0) || dot(n, nf) < 0.99 * len * nf_len) return;  // another facing
        const Vec3 w = c - v0;
        const double height = std::abs(double(dot(w, n))) / len;
        if (height > 1e-3 * std::sqrt(0.5 * len) || height >= best) return;  // off its plane
        const double b1 = double(dot(cross(w, e2), n)) / len2, b2 = double(dot(cross(e1, w), n)) / len2;
        constexpr double kSlack = 1e-4;
        if (b1 < -kSlack || b2 < -kSlack || b1 + b2 > 1 + kSlack) return;
        best = height;
        parent[f] = t;
      });
    }
  });
  return parent;
}

long long auto_patch_budget(const SolverOptions& solver, const AutoPatchOptions& o) {
  double n = budget_rays(solver, o) / o.rays_per_patch;
  return std::clamp(static_cast<long long>(n), o.min_patches, o.max_patches);
}

std::vector<uint32_t> patches_to_refine(const RadianceState& state, long long pilot_rays, double min_area,
                                        const AutoPatchOptions& o, size_t max_marked) {
  const World& world = state.world();
  const TriangleMesh& mesh = world.mesh();
  const size_t n = world.patch_count();
  if (pilot_rays <= 0) return {};
  // Neighbours across geometric edges (bit-identical endpoints).
  std::unordered_map<EdgeKey, std::array<uint32_t, 2>, EdgeKeyHash> edges;
  edges.reserve(n * 3 / 2 + 16);
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  for (uint32_t t = 0; t < n; ++t)
    for (int i = 0; i < 3; ++i) {
      PositionKey a = position_key(mesh.vertex(t, i)), b = position_key(mesh.vertex(t, (i + 1) % 3));
      if (key_less(b, a)) std::swap(a, b);
      auto [it, fresh] = edges.try_emplace(EdgeKey{a, b}, std::array<uint32_t, 2>{t, UINT32_MAX});
      if (!fresh && it->second[1] == UINT32_MAX) {
        it->second[1] = t;
        pairs.emplace_back(it->second[0], t);
      }
    }
  edges.clear();
  auto lum = [&](size_t side) { return double(luminance(state.side(side).Ld)); };
  // Shooting puts hits where the power lands: hits_i ~ rays * A_i L_i / sum_j A_j L_j, so the
  // relative variance of L_i is 1 / hits_i.
  double power = 0;
  for (size_t s = 0; s < 2 * n; ++s) power += world.patch(s / 2).area * lum(s);
  if (!(power > 0)) return {};
  auto sigma2 = [&](size_t p, double l) {
    double hits = std::max(1.0, double(pilot_rays) * world.patch(p).area * l / power);
    return l * l / hits;
  };
  std::vector<float> score(n, 0);
  for (auto [i, j] : pairs) {
    if (dot(world.patch(i).normal, world.patch(j).normal) < 0.7f) continue;  // a crease, not a gradient
    for (bool front : {true, false}) {
      double li = lum(side_index(i, front)), lj = lum(side_index(j, front));
      double mean = 0.5 * (li + lj);
      if (!(mean > 0)) continue;
      double diff = std::abs(li - lj);
      if (diff < o.contrast * mean || diff * diff < o.k_sigma * o.k_sigma * (sigma2(i, li) + sigma2(j, lj))) continue;
      auto s = static_cast<float>(diff / mean);
      for (uint32_t p : {i, j})
        if (world.patch(p).area > min_area) score[p] = std::max(score[p], s);
    }
  }
  std::vector<uint32_t> marked;
  for (uint32_t p = 0; p < n; ++p)
    if (score[p] > 0) marked.push_back(p);
  if (marked.size() > max_marked) {
    std::stable_sort(marked.begin(), marked.end(), [&](uint32_t a, uint32_t b) { return score[a] > score[b]; });
    marked.resize(max_marked);
  }
  std::sort(marked.begin(), marked.end());
  return marked;
}

std::unique_ptr<World> build_auto_patch_world(Scene scene, const SolverOptions& solver, const AutoPatchOptions& o,
                                              AutoPatchStats* stats_out, const std::atomic<bool>* cancel,
                                              const WorldOptions& world_options, std::optional<RadianceState>* start) {
  if (start) start->reset();
  WorldOptions wo = world_options;
  wo.tessellation = TessellationOptions{};  // Morton order only: the patches are made here
  const auto t0 = std::chrono::steady_clock::now();
  add_sky_enclosure(scene);  // if not made yet: its triangles are never split (lights.h)
  AutoPatchStats st;
  st.input_triangles = scene.mesh.triangle_count();
  st.budget_patches = auto_patch_budget(solver, o);
  const double area_total = total_area(scene.mesh);
  st.max_area = area_total / double(st.budget_patches);
  // Coarse patches for the pilot: the largest triangles split first (small ones stay), to
  // N / coarse_factor patches, and none above max_face_factor times the final mean size.
  TessellationOptions tess;
  tess.max_area = o.max_face_factor * st.max_area;
  tess.target_patches = std::max<long long>(1, st.budget_patches / o.coarse_factor);
  tess.morton_order = false;
  tess.unsplit_materials = scene.unsplit_materials;
  tessellate(scene.mesh, tess);
  st.initial_patches = scene.mesh.triangle_count();

  // A mesh already finer than the budget resolves (a 250k-triangle interior at 1M rays) has
  // nothing a pilot could see at this budget: it only gets its big faces split.
  const bool pilot_useful = static_cast<long long>(st.initial_patches) * 2 < st.budget_patches;
  // What the final solve starts from: the pilot's patches and their sides' state.
  TriangleMesh pilot_mesh;
  std::vector<SideState> pilot_sides;
  std::vector<GlossySide> pilot_glossy;  // by pilot side (all zero on diffuse ones)
  if (pilot_useful) {
    // Pilot: plain shooting on the initial patches, same seed and chains. Its world is freed
    // before the final one is built.
    World pilot_world(scene, wo);
    SolverOptions pilot = solver;
    pilot.method = SolverMethod::shooting;
    // By rays (deterministic), or for a time budget by time: its measured rate then sets N.
    pilot.time_seconds = solver.time_seconds > 0 ? o.pilot_fraction * solver.time_seconds : 0;
    pilot.rays = std::max<long long>(10000, static_cast<long long>(o.pilot_fraction * budget_rays(solver, o)));
    pilot.burn_in = BurnIn{};  // automatic
    SolverCallbacks callbacks;
    callbacks.cancel = cancel;
    SolverStats pilot_stats;
    const auto tp = std::chrono::steady_clock::now();
    RadianceState state = solve(pilot_world, pilot, &pilot_stats, callbacks);
    // In a job of several processes rank 0's clock and any rank's interrupt decide for all, so that
    // every rank builds the same world (docs/DESIGN.md §13).
    st.pilot_seconds = cluster::from_root(seconds_since(tp));
    st.pilot_rays = pilot_stats.steps;
    st.interrupted = cluster::max_over_ranks(pilot_stats.interrupted || (cancel && cancel->load())) != 0;
    if (solver.time_seconds > 0 && st.pilot_seconds > 0) {
      // The final solve gets the rest of the time (the pilot's rays are its start, step 6).
      const double rate = o.time_rate_factor * double(st.pilot_rays) / st.pilot_seconds;
      const double final_seconds = (1 - o.pilot_fraction) * solver.time_seconds;
      st.budget_patches =
          std::clamp(static_cast<long long>(rate * final_seconds / o.rays_per_patch), o.min_patches, o.max_patches);
      st.max_area = area_total / double(st.budget_patches);
    }
    // Refinement, on the pilot world's patch ids (its mesh is the initial one, Morton-ordered).
    const auto max_marked = static_cast<size_t>(
        std::min(o.refine_fraction * double(st.initial_patches), double(st.budget_patches / o.refine_per_budget)));
    std::vector<uint32_t> marked =
        patches_to_refine(state, st.pilot_rays, o.min_area_fraction * st.max_area, o, max_marked);
    if (st.interrupted) marked.clear();  // a cut-short pilot: no refinement from its noise
    st.marked = marked.size();
    scene.mesh = pilot_world.mesh();
    if (start && !st.interrupted) {
      pilot_mesh = scene.mesh;
      pilot_sides.resize(state.side_count());
      pilot_glossy.resize(state.side_count());
      for (size_t s = 0; s < pilot_sides.size(); ++s) {
        pilot_sides[s] = state.side(s);
        pilot_glossy[s] = std::as_const(state).glossy(s);
      }
    }
    refine_triangles(scene.mesh, marked, o.refine_area_fraction, scene.unsplit_materials);
  }
  // Then the rest to the budget, largest first (the refined patches are already small).
  TessellationOptions fill;
  fill.target_patches = st.budget_patches;
  fill.morton_order = false;
  fill.unsplit_materials = scene.unsplit_materials;
  tessellate(scene.mesh, fill);
  st.final_patches = scene.mesh.triangle_count();
  auto world = std::make_unique<World>(std::move(scene), wo);
  if (!pilot_sides.empty()) {
    // Carry-over: every patch starts with the state of the pilot patch it was split from.
    const std::vector<uint32_t> parent = parent_triangles(pilot_mesh, world->mesh());
    start->emplace(*world);
    for (size_t p = 0; p < parent.size(); ++p) {
      if (parent[p] == UINT32_MAX) continue;
      ++st.carried_patches;
      for (bool front : {true, false}) {
        const size_t s = side_index(p, front), from = side_index(parent[p], front);
        (*start)->set_side(s, pilot_sides[from]);
        // A split patch keeps its material: glossy exactly where its pilot parent was.
        if ((*start)->has_glossy(s)) (*start)->glossy(s) = pilot_glossy[from];
      }
    }
  }
  st.seconds = seconds_since(t0);
  log::info(
      "auto patches: {} input triangles, budget {} patches (max area {:.3g}), {} after splitting big faces, "
      "pilot {} rays in {:.2f} s, {} refined, {} patches, {} starting from the pilot's state ({:.2f} s)",
      st.input_triangles, st.budget_patches, st.max_area, st.initial_patches, st.pilot_rays, st.pilot_seconds,
      st.marked, st.final_patches, st.carried_patches, st.seconds);
  if (stats_out) *stats_out = st;
  return world;
}

}  // namespace metrolux
